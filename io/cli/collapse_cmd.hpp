#pragma once
/// `hexcollapse collapse`: read → build → quantize (or import a .hexq) → collapse every zero element
/// (engine/collapse) → check; prints the row of the paper's Tables 1-3 and writes the complex before and
/// after as .vtu and a stats JSON on request, all atomically.
#include <ostream>
#include <span>
#include <string>
#include <string_view>

namespace hexc::cli {

/// Pre: args excludes "collapse". Returns an exit code of cli.hpp (1: the collapse stopped with zero
/// elements left, or a check failed — the element or violation is printed); throws UsageError for bad
/// usage, std::exception for invalid input.
int run_collapse_command(std::span<const std::string_view> args, std::ostream& out);
[[nodiscard]] std::string collapse_usage();

}  // namespace hexc::cli
