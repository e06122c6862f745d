#pragma once
/// TextOut: buffered text output with locale-independent number formatting (std::to_chars), shared by
/// the writers (.vtu, .hexex). Integers exactly; doubles and floats in the shortest form that reads
/// back to the same value.
/// NB: no flush in the destructor: during unwinding a stream with exceptions() enabled would terminate.
#include <charconv>
#include <ostream>
#include <string>
#include <string_view>
#include <type_traits>

namespace hexc::io {

class TextOut {
public:
    explicit TextOut(std::ostream& os) : os_(os) { buf_.reserve(1 << 16); }
    TextOut(const TextOut&) = delete;
    TextOut& operator=(const TextOut&) = delete;

    TextOut& operator<<(std::string_view s) {
        buf_.append(s);
        if (buf_.size() >= (1 << 16)) flush();
        return *this;
    }
    TextOut& operator<<(char c) { return *this << std::string_view(&c, 1); }
    template <class N>
        requires(std::is_arithmetic_v<N> && !std::is_same_v<N, char> && !std::is_same_v<N, bool>)
    TextOut& operator<<(N x) {
        char tmp[32];
        const auto r = std::to_chars(tmp, tmp + sizeof tmp, x);
        return *this << std::string_view(tmp, static_cast<std::size_t>(r.ptr - tmp));
    }
    /// x with 17 significant digits, like printf("%.17g").
    TextOut& digits17(double x) {
        char tmp[32];
        const auto r = std::to_chars(tmp, tmp + sizeof tmp, x, std::chars_format::general, 17);
        return *this << std::string_view(tmp, static_cast<std::size_t>(r.ptr - tmp));
    }
    void flush() {
        os_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
        buf_.clear();
    }

private:
    std::ostream& os_;
    std::string buf_;
};

}  // namespace hexc::io
