#pragma once
/// The XML pieces both .vtu writers share (io/vtu.cpp, io/vtu_complex.cpp).
#include <string>
#include <string_view>

#include "io/text_out.hpp"

namespace hexc::io::vtu_xml {

/// The name as an XML attribute value.
inline std::string xml_escape(std::string_view s) {
    std::string out;
    for (const char ch : s) {
        switch (ch) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&apos;"; break;
            default: out += ch;
        }
    }
    return out;
}

/// Opens an ASCII DataArray (a Name attribute only when `name` is not empty).
inline void open_array(TextOut& out, std::string_view type, std::string_view name, int components = 1) {
    out << "        <DataArray type=\"" << type << "\"";
    if (!name.empty()) out << " Name=\"" << xml_escape(name) << "\"";
    if (components != 1) out << " NumberOfComponents=\"" << components << "\"";
    out << " format=\"ascii\">\n";
}

inline void close_array(TextOut& out) { out << "        </DataArray>\n"; }

}  // namespace hexc::io::vtu_xml
