#pragma once
/// `hexcollapse collapse`: read → build → quantize (or import a .hexq) → collapse every zero element
/// (engine/collapse) → check; prints the row of the paper's Tables 1-3 and writes the complex before and
/// after as .vtu and a stats JSON on request, all atomically.
#include <cstdint>
#include <ostream>
#include <span>
#include <string>
#include <string_view>

#include "collapse/collapse.hpp"
#include "complex/model.hpp"
#include "quantize/check_quantization.hpp"

namespace hexc::cli {

/// Live cells of a complex (dead tombstones not counted).
struct Counts {
    std::uint32_t blocks = 0, patches = 0, arcs = 0, nodes = 0;
};

/// One row of the paper's Tables 1-3 for one collapse run.
struct CollapseReport {
    std::string input;
    std::uint64_t walls = 0;
    std::uint32_t verts = 0, tets = 0, tets_after = 0;
    Counts before, after;
    ZeroCounts zero;               ///< zero elements of the input quantization
    std::uint64_t zero_left = 0;   ///< zero elements remaining after the run
    collapse::CollapseStats st;
    collapse::CollapseResult result;
    collapse::CheckMode check = collapse::CheckMode::end;
    bool dry_run = false;
    double seconds_collapse = 0;
};

/// Collapses the zero elements of m (quantized, valid) and reports; writes the complex before the run to
/// `before_vtu` when not empty (atomically).
[[nodiscard]] CollapseReport collapse_model(Model& m, const std::string& input, const collapse::CollapseOptions& opt,
                                            bool dry_run, const std::string& before_vtu);
/// The report's lines (input, complex before, zero, operations, complex after, refinement, tets, checks).
void print_collapse_report(const CollapseReport& r, std::ostream& out);
/// The report as the stats JSON of `hexcollapse collapse --stats` (keys of issue 5).
[[nodiscard]] std::string collapse_report_json(const CollapseReport& r, double read_s, double build_s, double quantize_s,
                                               double total_s);

/// The collapse demo (`hexcollapse demo`): a conforming T-mesh of `blocks` blocks and about `tets` tets
/// (engine/synth, seed `seed`) under a random valid quantization with zero steps of probability `zeros`,
/// collapsed with check_embedding + check_tmesh after every operator when `check_every`; writes
/// `<prefix>_before.vtu` and `<prefix>_after.vtu` and prints the table row. Returns an exit code.
int run_collapse_demo(std::uint32_t blocks, std::uint32_t tets, std::uint64_t seed, double zeros, bool check_every,
                      const std::string& prefix, std::ostream& out);

/// Pre: args excludes "collapse". Returns an exit code of cli.hpp (1: the collapse stopped with zero
/// elements left, or a check failed — the element or violation is printed); throws UsageError for bad
/// usage, std::exception for invalid input.
int run_collapse_command(std::span<const std::string_view> args, std::ostream& out);
[[nodiscard]] std::string collapse_usage();

}  // namespace hexc::cli
