#pragma once
/// The seeded drivers' command line: `--key value` options with unsigned integer values, and bare flags.
/// One parser so every driver reports a bad command line the same way (the reason, then its usage line,
/// on stderr; exit code 2).
#include <iostream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hexc::fuzz {

/// Parses argv[1..]. `flag(key)` takes a bare flag and returns whether it knows it; `value(key, v)` takes
/// an option's value and returns whether it knows the key. Returns 0 when every argument was taken, else
/// prints "<name>: <why>" and `usage` to stderr and returns 2.
template <class Flag, class Value>
int parse_driver_args(int argc, char** argv, std::string_view name, std::string_view usage, Flag flag, Value value) {
    auto fail = [&](const std::string& why) {
        std::cerr << name << ": " << why << "\nusage: " << usage << "\n";
        return 2;
    };
    for (int i = 1; i < argc; ++i) {
        const std::string_view k = argv[i];
        if (flag(k)) continue;
        if (i + 1 >= argc) return fail(std::string("missing value for ") + argv[i]);
        const std::string v = argv[++i];
        unsigned long long n = 0;
        try {
            n = std::stoull(v);
        } catch (const std::logic_error&) {
            return fail("bad value " + v + " for " + std::string(k));
        }
        if (!value(k, n)) return fail("unknown option " + std::string(k));
    }
    return 0;
}

}  // namespace hexc::fuzz
