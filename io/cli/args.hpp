#pragma once
/// Option parsing shared by the hexcollapse subcommands: "--name value", "--name=value", "-o value".
#include <charconv>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include "core/str.hpp"

namespace hexc::cli {

/// A command-line mistake: reported with a hint to the relevant --help, exit code 2.
struct UsageError : std::runtime_error {
    UsageError(std::string msg, std::string cmd) : std::runtime_error(std::move(msg)), command(std::move(cmd)) {}
    std::string command;  ///< "" for the top level, else the subcommand whose --help to suggest
};

/// Walks the arguments of one command: "--name value", "--name=value" and "-o value".
class ArgReader {
public:
    ArgReader(std::span<const std::string_view> args, std::string_view command) : args_(args), command_(command) {}

    [[nodiscard]] bool done() const { return i_ >= args_.size(); }

    /// The next option's name; its "=value" part, if any, is kept for value().
    /// Throws UsageError for an argument that is not an option.
    std::string_view next_option() {
        std::string_view a = args_[i_++];
        inline_value_.reset();
        if (a.size() < 2 || a[0] != '-') fail(str("unexpected argument '", a, "'"));
        if (a.starts_with("--")) {
            if (const auto eq = a.find('='); eq != std::string_view::npos) {
                inline_value_ = a.substr(eq + 1);
                a = a.substr(0, eq);
            }
        }
        return a;
    }

    /// Like next_option, but an argument that does not start with '-' is returned as it is (a positional
    /// argument, e.g. an input file).
    std::string_view next_option_or_positional() {
        if (!done() && !args_[i_].starts_with("-")) {
            inline_value_.reset();
            return args_[i_++];
        }
        return next_option();
    }

    /// The value of option `name`. Throws UsageError when there is none.
    std::string_view value(std::string_view name) {
        if (inline_value_) return *inline_value_;
        if (done()) fail(str("option '", name, "' needs a value"));
        return args_[i_++];
    }

    /// Throws UsageError for an option that takes no value but was given one ("--help=x").
    void no_value(std::string_view name) const {
        if (inline_value_) fail(str("option '", name, "' takes no value"));
    }

    [[noreturn]] void fail(const std::string& msg) const { throw UsageError(msg, std::string(command_)); }

private:
    std::span<const std::string_view> args_;
    std::string_view command_;
    std::size_t i_ = 0;
    std::optional<std::string_view> inline_value_;
};

/// `text` as an integer in [lo, hi], the whole text and nothing else (no sign, no spaces, no suffix).
template <class T>
T parse_int(const ArgReader& r, std::string_view name, std::string_view text, T lo, T hi) {
    T x{};
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
    if (ec != std::errc{} || end != text.data() + text.size() || x < lo || x > hi)
        r.fail(str("invalid value '", text, "' for ", name, ": expected an integer in [", lo, ", ", hi, "]"));
    return x;
}


}  // namespace hexc::cli
