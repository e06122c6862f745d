#pragma once
/// `hexcollapse mesh`: hex mesh of a .hexex model under a quantization without zero elements (collapse,
/// which removes zero elements, is not available yet): build, blockwise integer-grid map, extraction,
/// quality; the mesh as .mesh / .vtu / .ovm and the stage timings and quality as JSON.
#include <ostream>
#include <span>
#include <string>
#include <string_view>

namespace hexc::cli {

/// Pre: args excludes "mesh". Returns exit_ok when the hex mesh is valid (conforming, no inverted hex),
/// exit_violation otherwise (the files are still written); throws UsageError for bad usage and
/// std::exception (exit 3) for unreadable or invalid input, zero elements, or unwritable outputs.
int run_mesh_command(std::span<const std::string_view> args, std::ostream& out);
[[nodiscard]] std::string mesh_usage();

}  // namespace hexc::cli
