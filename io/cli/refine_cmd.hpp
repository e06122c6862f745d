#pragma once
/// `hexcollapse refine`: uniform 1:8 refinement of a .hexex model K times (io/refine.hpp), written
/// atomically — the way to reach the paper's input sizes (millions of tets) from the shared samples.
#include <ostream>
#include <span>
#include <string>
#include <string_view>

namespace hexc::cli {

/// Pre: args excludes "refine". Returns an exit code of cli.hpp; throws UsageError for bad usage and
/// std::exception (exit 3 in run_cli) for an unreadable or invalid input, a refinement beyond the 32-bit
/// ids, or an output that cannot be written.
int run_refine_command(std::span<const std::string_view> args, std::ostream& out);
[[nodiscard]] std::string refine_usage();

}  // namespace hexc::cli
