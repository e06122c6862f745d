#pragma once
/// str(a, b, ...): concatenate streamable values into a message (GCC 12 has no std::format).
#include <sstream>
#include <string>

namespace hexc {

template <class... A>
[[nodiscard]] std::string str(const A&... a) {
    std::ostringstream os;
    (os << ... << a);
    return os.str();
}

}  // namespace hexc
