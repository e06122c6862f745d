#pragma once
/// The pipeline's steps, each timed: read the .hexex and build the complex from its walls (read_model),
/// quantize or import a quantization (quantize_or_import), collapse the zero elements (collapse_model),
/// or all three plus the block-structured re-quantization (prepare_model); then map blockwise
/// (engine/igm) and extract the hex mesh (engine/hex: mesh_model). The one implementation of the
/// pipeline: `hexcollapse collapse` / `mesh`, the public API (io/api/hexcollapse.hpp), bench and tests
/// call these.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "collapse/collapse.hpp"
#include "remesh/remesh.hpp"
#include "complex/model.hpp"
#include "hex/hex_mesh.hpp"
#include "igm/igm.hpp"
#include "igm/optimize.hpp"
#include "quantize/check_quantization.hpp"
#include "quantize/quantize.hpp"

namespace hexc::io {

/// read_hexex + build_complex (exact charts moved in); seconds spent in each go to *read_s / *build_s.
/// Throws io::ParseError / BuildError.
[[nodiscard]] std::unique_ptr<Model> read_model(const std::string& path, double* read_s = nullptr,
                                                double* build_s = nullptr);

/// Where a quantization comes from: an imported .hexq, or quantize() with q.
struct QuantizationSource {
    std::string hexq;   ///< empty: quantize with q
    QuantizeOptions q;  ///< coarsest unless --hexes N
    bool given = false;  ///< the command line named one (usage checks)
};

/// Imports src.hexq into m (when given) or quantizes m.cx with src.q, then validates (check_quantization).
/// Returns the seconds spent importing or quantizing. Throws std::runtime_error for an invalid
/// quantization, io::ParseError / QuantizeError from the import or the quantizer.
double quantize_or_import(Model& m, const QuantizationSource& src);

/// Live cells of a complex (dead tombstones not counted).
struct Counts {
    std::uint32_t blocks = 0, patches = 0, arcs = 0, nodes = 0;
};
[[nodiscard]] Counts live_counts(const Complex& cx);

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

/// The report's counts of m before a collapse (input, complex, zero elements); nothing runs.
[[nodiscard]] CollapseReport model_report(const Model& m, const std::string& input);

/// Collapses the zero elements of m (quantized, valid) and reports; writes the complex before the run to
/// `before_vtu` when not empty (atomically). A stopped collapse is reported in result (not thrown).
[[nodiscard]] CollapseReport collapse_model(Model& m, const std::string& input, const collapse::CollapseOptions& opt,
                                            bool dry_run, const std::string& before_vtu);

/// When prepare_model remeshes the background mesh (engine/remesh, paper App. A.3) before the map.
enum class RemeshWhen {
    after_collapse,  ///< when a collapse ran (its refinement is what leaves tiny angles)
    always,          ///< also for zero-free quantizations (the tracing's refinement)
    never,           ///< the default: remeshing has not yet paid in the map (README, Remeshing)
};

/// The collapse options the meshing pipeline starts from (hexcollapse mesh, the demo, the API's defaults,
/// which a test keeps equal): CollapseOptions' defaults with the geometry pass on (it lowers the inverted
/// tets of the block maps; README, Geometry pass), patch and arc merges off (the block maps came out
/// bijective less often after them; README, Collapse: patch merges, and Hex meshes).
[[nodiscard]] inline collapse::CollapseOptions pipeline_collapse_options() {
    collapse::CollapseOptions o;
    o.relax = true;
    o.patch_merge = false;
    o.arc_merge = false;
    return o;
}

/// Rounds of hex::smooth_hexes the meshing pipeline runs by default (hexcollapse mesh --smooth, the
/// demo, the API's MapSettings::smooth, kept equal by a test), boundary and feature vertices sliding on
/// their cells (mesh_model passes the map): at --hexes 10000 on the 13 samples the inverted hexes go from
/// 347 to 0 (README, Hex meshes); a move never adds an inverted hex to its vertex's hexes.
inline constexpr std::uint32_t kPipelineSmoothRounds = 10;

/// The default layout resolution of block-structured mode for N hexes: N / 64 (at least 1), so that a
/// layout hex becomes about 4 x 4 x 4 hexes. "Moderately coarse" (paper Sec. 8.5): the coarsest layout
/// ("maximal coarseness can imply excessive distortion", Fig. 21) left 163 inverted hexes on
/// n04c_transition_prism at N = 10000 (README, Hex meshes).
[[nodiscard]] std::uint64_t default_layout_hexes(std::uint64_t hexes);

/// The block layout's quantization for the final quantization `target`: `layout` itself, except that
/// hexes mode with hexes 0 (the default) becomes default_layout_hexes(target.hexes). The one place that
/// reads the default (prepare_model collapses under it, the CLI reports it).
[[nodiscard]] QuantizeOptions layout_quantization(const QuantizeOptions& layout, const QuantizeOptions& target);

/// Whether the meshing pipeline runs igm::optimize_distortion after the blockwise maps by default (hexcollapse
/// mesh --optimize-map / --no-optimize-map, the demo, the API's MapSettings::optimize_map, kept equal by a
/// test): measured on the 13 samples (README, Hex meshes) it removed the last 2 inverted hexes of the
/// block-structured meshes and raised the least scaled Jacobian at --hexes 10000 (cylinder 0.003 -> 0.550)
/// for at most 6.7 s of optimisation per run.
inline constexpr bool kPipelineOptimizeMap = true;

/// What prepare_model does after reading.
struct PrepareOptions {
    QuantizationSource quant;
    collapse::CollapseOptions collapse;  ///< for quantizations with zero elements
    /// Sec. 8.5: collapse under a moderately coarse quantization (layout), then re-quantize the
    /// collapsed complex with every arc >= 1 by quant.q (pre: quant.q is hexes mode and quant.hexq empty).
    bool block_structured = false;
    /// The block layout's quantization in block-structured mode, resolved by layout_quantization (hexes
    /// 0: N / 64). Mode::coarsest collapses as much as the constraints allow.
    QuantizeOptions layout{QuantizeOptions::Mode::hexes};
    std::int32_t scale = 1;  ///< multiplies every arc length at the end (pre: >= 1)
    RemeshWhen remesh = RemeshWhen::never;
    remesh::RemeshOptions remesh_opt;
};
/// Seconds of the stages before the map, and what the remeshing did (when it ran).
struct PrepSeconds {
    double quantize = 0, collapse = 0, requantize = 0, remesh = 0;
    std::optional<remesh::RemeshStats> remeshed;
};
/// Quantizes m as asked, collapses its zero elements (when there are any), remeshes as opt.remesh says
/// and, in block-structured mode, re-quantizes; then scales. Returns the collapse's report when a collapse ran: when it stopped
/// (result.ok false) m still has zero elements and must not be mapped. Throws as quantize_or_import.
std::optional<CollapseReport> prepare_model(Model& m, const std::string& input, const PrepareOptions& opt,
                                            PrepSeconds& prep);

struct HexRun {
    std::unique_ptr<Model> model;
    igm::IntegerGridMap map;
    hex::HexMesh hexes;
    hex::Quality quality;
    hex::Conformity conformity;
    struct Seconds {
        double read = 0, build = 0, igm = 0, extract = 0, total = 0;
    } seconds;
    std::optional<igm::DistortionStats> distortion;  ///< when mesh_model optimised the map (its seconds are in igm)
};

/// Reads and builds the model with its quantization applied. Throws io::ParseError / BuildError for bad
/// input and std::runtime_error "FILE: zero elements present: collapse is needed first ..." when an arc
/// has length 0 (io/cli/mesh_cmd collapses them before mapping).
/// `scale` multiplies every arc length (a uniformly refined quantization: still valid, scale^3 times the
/// hexes). Pre: scale >= 1.
[[nodiscard]] std::unique_ptr<Model> read_quantized_model(const std::filesystem::path& hexex,
                                                          const std::filesystem::path& hexq, std::int32_t scale = 1,
                                                          double* read_seconds = nullptr,
                                                          double* build_seconds = nullptr);

/// Multiplies every arc length of cx by `scale` (a uniformly refined quantization: still valid, scale^3
/// times the hexes). Pre: scale >= 1 (std::invalid_argument otherwise). Throws std::runtime_error naming
/// `source` when a length would overflow.
void scale_lengths(Complex& cx, std::int32_t scale, const std::string& source);

/// The whole pipeline; quality and conformity are measured on the result.
[[nodiscard]] HexRun run_hex_pipeline(const std::filesystem::path& hexex, const std::filesystem::path& hexq,
                                      std::int32_t scale = 1, const igm::IgmOptions& opt = {},
                                      std::uint32_t smooth = 0);

/// What mesh_model runs after the blockwise map (the defaults: the map and the extraction alone).
struct MeshStages {
    igm::IgmOptions igm;
    bool optimize = false;    ///< igm::optimize_distortion between the map and the extraction (--optimize-map)
    std::uint32_t smooth = 0; ///< rounds of hex::smooth_hexes after the extraction
    /// Called between the map and the extraction when set (progress reports).
    std::function<void(const igm::IntegerGridMap&)> after_map = {};
};

/// The map, extraction and measurements on a model already quantized (generated inputs).
void mesh_model(HexRun& run, const MeshStages& stages = {});

}  // namespace hexc::io
