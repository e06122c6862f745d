#pragma once
/// `hexcollapse mesh`: the whole pipeline on a .hexex model: build, quantize (coarsest, --hexes N or an
/// imported .hexq), collapse the zero elements when there are any (collapse_cmd.hpp: collapse_model),
/// optionally re-quantize the collapsed complex strictly positively (--block-structured, Sec. 8.5),
/// blockwise integer-grid map, extraction, quality; the mesh as .mesh / .vtu / .ovm and the stage timings,
/// collapse counts and quality as JSON.
#include <ostream>
#include <span>
#include <string>
#include <string_view>

#include "io/hexmesh_pipeline.hpp"

namespace hexc::cli {

/// The hex lines of a run: complex counts, bijective blocks (and each non-bijective one), hexes against
/// the quantization's count, scaled Jacobian, inverted hexes, conformity. Shared with the demo.
void print_hex_report(const io::HexRun& run, std::ostream& out);

/// Pre: args excludes "mesh". Returns exit_ok when the hex mesh is valid (conforming, no inverted hex),
/// exit_violation otherwise (the files are still written) or when the collapse stopped (no mesh; the
/// stats are written); throws UsageError for bad usage and std::exception (exit 3) for unreadable or
/// invalid input, a failed quantization, or unwritable outputs.
int run_mesh_command(std::span<const std::string_view> args, std::ostream& out);
[[nodiscard]] std::string mesh_usage();

}  // namespace hexc::cli
