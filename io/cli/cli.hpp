#pragma once
/// The `hexcollapse` command line: subcommand dispatch, option parsing, usage texts and exit codes.
/// main() only forwards argv here, so tests run the whole program in-process.
///
/// Exit codes: 0 success; 1 a checker found a violation; 2 usage error (unknown subcommand or
/// option, missing or invalid value); 3 invalid input or runtime error (a malformed or inconsistent input
/// file, TetGen failed, the output could not be written).
#include <ostream>
#include <span>
#include <string_view>

namespace hexc::cli {

inline constexpr int exit_ok = 0;
inline constexpr int exit_violation = 1;
inline constexpr int exit_usage = 2;
inline constexpr int exit_runtime = 3;

/// Runs `hexcollapse args...` (args without the program name). Usage and results go to `out`, errors
/// and usage hints to `err`. Returns the exit code.
[[nodiscard]] int run_cli(std::span<const std::string_view> args, std::ostream& out, std::ostream& err);

}  // namespace hexc::cli
