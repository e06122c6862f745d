#pragma once
/// `hexcollapse collapse`: read → build → quantize (or import a .hexq) → collapse every zero element
/// (engine/collapse) → check; prints the row of the paper's Tables 1-3 and writes the complex before and
/// after as .vtu and a stats JSON on request, all atomically.
#include <cstdint>
#include <ostream>
#include <span>
#include <string>
#include <string_view>

#include "cli/args.hpp"
#include "collapse/collapse.hpp"
#include "complex/model.hpp"
#include "io/hexmesh_pipeline.hpp"
#include "quantize/check_quantization.hpp"
#include "quantize/quantize.hpp"

namespace hexc::cli {

// The pipeline's steps live in io/hexmesh_pipeline.hpp (shared with the public API); the commands'
// names for them:
using io::collapse_model;
using io::CollapseReport;
using io::Counts;
using io::QuantizationSource;
using io::quantize_or_import;

/// Parses --quantization/-q Q.hexq, --coarsest or --hexes N into src (a second one is a usage error);
/// returns false, consuming nothing, for any other option. Shared by `collapse` and `mesh`.
bool parse_quantization_option(ArgReader& r, std::string_view name, QuantizationSource& src);
/// Parses the collapse's --order, --seed and --check into c; returns false, consuming nothing, for any
/// other option. Shared by `collapse` and `mesh`.
bool parse_collapse_option(ArgReader& r, std::string_view name, collapse::CollapseOptions& c);

/// Parses --remesh (when = always), --no-remesh (never) and --remesh-target DEG (integer degrees in
/// [1, 60]) into when / o; returns false, consuming nothing, for any other option. Shared by `collapse`
/// (where only "never" and "always" matter) and `mesh`.
bool parse_remesh_option(ArgReader& r, std::string_view name, io::RemeshWhen& when, remesh::RemeshOptions& o);
/// The remeshing's report lines: min / avg dihedral and min face angle before -> after, tets, operations, time.
void print_remesh_report(const remesh::RemeshStats& st, std::ostream& out);
/// The remeshing's stats JSON member ("remesh": {...}), indented by two spaces, followed by a comma.
[[nodiscard]] std::string remesh_json_member(const remesh::RemeshStats& st);

/// The report's lines (input, complex before, zero, operations, complex after, refinement, tets, checks).
void print_collapse_report(const CollapseReport& r, std::ostream& out);
/// The collapse's members of a stats JSON object, one per line, each indented by two spaces and followed
/// by a comma: zero, ops, complex_after, refinement, tets_after, zero_remaining, checks_run. Shared by
/// `collapse --stats` and `mesh --stats`.
[[nodiscard]] std::string collapse_json_members(const CollapseReport& r);
/// The report as the stats JSON of `hexcollapse collapse --stats` (keys of issue 5).
[[nodiscard]] std::string collapse_report_json(const CollapseReport& r, double read_s, double build_s, double quantize_s,
                                               double total_s);

/// The pipeline demo (`hexcollapse demo`): a conforming T-mesh of `blocks` blocks and about `tets` tets
/// (engine/synth, seed `seed`) under a random valid quantization with zero steps of probability `zeros`,
/// collapsed with check_embedding + check_tmesh after every operator when `check_every`, then mapped and
/// meshed (io::mesh_model); writes `<prefix>_before.vtu`, `<prefix>_after.vtu` and the hex mesh
/// `<prefix>_hex.vtu` and prints the table row and the hex row. Returns exit_ok when every zero collapsed
/// and the hex mesh is valid (no inverted hex, conforming, the quantization's hex count), else
/// exit_violation.
int run_collapse_demo(std::uint32_t blocks, std::uint32_t tets, std::uint64_t seed, double zeros, bool check_every,
                      const std::string& prefix, std::ostream& out);

/// Pre: args excludes "collapse". Returns an exit code of cli.hpp (1: the collapse stopped with zero
/// elements left, or a check failed — the element or violation is printed); throws UsageError for bad
/// usage, std::exception for invalid input.
int run_collapse_command(std::span<const std::string_view> args, std::ostream& out);
[[nodiscard]] std::string collapse_usage();

}  // namespace hexc::cli
