#pragma once
/// The corpus side of the seeded drivers: every regular file of a directory, sorted by name, as bytes.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

namespace hexc::fuzz {

struct CorpusFile {
    std::filesystem::path path;
    std::string bytes;
};

/// Pre: none. Returns false (with `error` set) when the directory cannot be read. Sorted, so the order
/// of a replay is the same everywhere.
inline bool read_corpus(const std::string& dir, std::vector<CorpusFile>& out, std::string& error) {
    namespace fs = std::filesystem;
    std::vector<fs::path> files;
    std::error_code ec;
    for (const auto& de : fs::directory_iterator(dir, ec))
        if (de.is_regular_file()) files.push_back(de.path());
    if (ec) {
        error = "cannot read corpus " + dir + ": " + ec.message();
        return false;
    }
    std::sort(files.begin(), files.end());
    out.clear();
    for (const auto& f : files) {
        std::ifstream is(f, std::ios::binary);
        out.push_back({f, std::string{std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()}});
    }
    return true;
}

}  // namespace hexc::fuzz
