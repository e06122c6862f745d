/// The whole pipeline on complexes with zero elements (issue 8): quantize → collapse (engine/collapse) →
/// integer-grid map → hex extraction, in process (cli::collapse_model + io::mesh_model) and through
/// `hexcollapse mesh`. Every produced mesh is checked: the quantization's hex count, no inverted hex,
/// conforming (counted here from the hexes' faces, independently of hex::check_conforming).
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <string>

#include "cli/collapse_cmd.hpp"
#include "cli/quantize_cmd.hpp"
#include "cli_run.hpp"
#include "core/str.hpp"
#include "io/api/hexcollapse.hpp"
#include "io/hexmesh_pipeline.hpp"
#include "quantize/check_quantization.hpp"
#include "synth/tmesh_gen.hpp"
#include "test_files.hpp"

using namespace hexc;
using namespace hexc::test_files;
namespace fs = std::filesystem;

namespace {

/// A conforming grid of `blocks` blocks of the unit box (~800 tets).
synth::GeneratedTMesh conforming_grid(std::uint32_t blocks, std::uint64_t seed) {
    synth::TMeshOptions o;
    o.blocks = blocks;
    o.target_tets = 800;
    o.seed = seed;
    o.conforming = true;
    return synth::generate_tmesh(o);
}

/// The demo's untangling budget (collapse_cmd.cpp): around a collapse the untangler leaves blocks inverted
/// whatever the budget, so the full one only costs time; the hex mesh must be valid with this one.
igm::IgmOptions small_budget() {
    igm::IgmOptions o;
    o.max_refinements = 0;
    o.max_rounds = 10;
    o.max_lbfgs = 300;
    return o;
}

/// Every face of every hex by its sorted vertex ids: interior faces must be in exactly two hexes, the
/// others in one, and those must be exactly the boundary patches' unit squares.
void check_hex_faces(const io::HexRun& run) {
    static constexpr int quad[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    std::map<std::array<std::uint32_t, 4>, int> uses;
    for (const auto& h : run.hexes.hexes)
        for (const auto& q : quad) {
            std::array<std::uint32_t, 4> f{h[q[0]], h[q[1]], h[q[2]], h[q[3]]};
            std::sort(f.begin(), f.end());
            REQUIRE(std::adjacent_find(f.begin(), f.end()) == f.end());  // no repeated vertex
            ++uses[f];
        }
    std::uint64_t once = 0;
    for (const auto& [f, n] : uses) {
        CHECK(n <= 2);
        once += n == 1;
    }
    const Complex& cx = run.model->cx;
    std::uint64_t boundary_squares = 0;
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        if (cx.patch_flags[p] & flag_boundary)
            boundary_squares += std::uint64_t(cx.patch_side_length(Patch{p}, 0) * cx.patch_side_length(Patch{p}, 1));
    CHECK(once == boundary_squares);
}

/// The checks every mesh of this suite must pass; `hexes` is the count the quantization predicts.
void check_mesh(const io::HexRun& run, std::uint64_t hexes) {
    CHECK(run.hexes.n_hexes() == hexes);
    CHECK(hex::expected_hexes(run.map) == hexes);
    CHECK(run.quality.inverted == 0);
    CHECK(run.quality.min_scaled_jacobian > 0);
    CHECK(run.conformity.ok());
    check_hex_faces(run);
    MESSAGE("hexes ", run.hexes.n_hexes(), ", bijective blocks ", run.map.bijective_blocks(), "/",
            run.map.blocks.size(), ", min/avg scaled Jacobian ", run.quality.min_scaled_jacobian, "/",
            run.quality.avg_scaled_jacobian);
}

}  // namespace

TEST_CASE("pipeline/a generated grid with a zero slab: collapsed, mapped, the quantization's hex count, valid") {
    // a conforming 3x3x3 grid whose middle layer along U has length 0: 16 zero arcs, 9 zero blocks
    synth::GeneratedTMesh g = conforming_grid(27, 7);
    for (int k = 0; k < 3; ++k) REQUIRE(g.info.coords[k].size() == 4);
    using V = std::vector<std::int32_t>;
    synth::quantization_from_maps(g.info, g.model->cx, {V{0, 1, 1, 2}, V{0, 1, 2, 3}, V{0, 1, 2, 3}});
    io::HexRun run;
    run.model = std::move(g.model);
    Model& m = *run.model;
    REQUIRE(check_quantization(m.cx).empty());
    const ZeroCounts z = zero_counts(m.cx);
    REQUIRE(z.arcs > 0);
    REQUIRE(z.blocks > 0);
    const std::uint64_t hexes = hex_count(m.cx);  // zero blocks hold no hexes: the collapse keeps the count
    CHECK(hexes == 2 * 3 * 3);
    collapse::CollapseOptions opt;
    const cli::CollapseReport rep = cli::collapse_model(m, "grid", opt, false, "");
    REQUIRE_MESSAGE(rep.result.ok, rep.result.error);
    CHECK(rep.zero_left == 0);
    CHECK(rep.st.block_collapses >= 9);
    io::mesh_model(run, {.igm = small_budget()});
    check_mesh(run, hexes);
}

TEST_CASE("cli/mesh: zero elements are collapsed first; stats with the collapse's keys; block-structured mode") {
    TempDir d;
    std::string out, err;
    const std::string model = (d.path / "m.hexex").string(), hexq = (d.path / "m.hexq").string(),
                      stats = (d.path / "s.json").string(), mesh = (d.path / "h.vtu").string();
    REQUIRE(run({"generate", "--conforming", "--blocks", "8", "--tets", "800", "--seed", "4", "--zeros", "0.5", "-o",
                 model},
                out, err) == 0);
    const auto md = cli::read_model(model);
    cli::QuantizationSource src;
    src.hexq = hexq;
    (void)cli::quantize_or_import(*md, src);
    const ZeroCounts z = zero_counts(md->cx);
    REQUIRE(z.arcs > 0);
    const std::uint64_t hexes = hex_count(md->cx);
    const int rc = run({"mesh", model, "-q", hexq, "--check", "every", "-o", mesh, "--stats", stats}, out, err);
    CHECK_MESSAGE(rc == 0, out, err);
    CHECK(out.find(str("hexes          ", hexes, " (quantization: ", hexes, ")")) != std::string::npos);
    CHECK(out.find("zero left      0") != std::string::npos);
    CHECK(fs::exists(mesh));
    const std::string js = slurp(stats);
    for (const char* key : {"\"zero\"", "\"ops\"", "\"arc_collapses\"", "\"block_collapses\"", "\"complex_after\"",
                            "\"collapse\"", "\"quantize\"", "\"igm\"", "\"extract\"", "\"hexes\"", "\"optimize_map\"",
                            "\"min_scaled_jacobian\"", "\"inverted\": 0", "\"conforming\": true",
                            "\"bijective_blocks_percent\""})
        CHECK_MESSAGE(js.find(key) != std::string::npos, key);
    CHECK(out.find("optimize map   symmetric Dirichlet") != std::string::npos);
    CHECK(run({"mesh", model, "-q", hexq, "--no-optimize-map", "--stats", stats}, out, err) == 0);
    CHECK(slurp(stats).find("\"optimize_map\"") == std::string::npos);
    CHECK(out.find("optimize map") == std::string::npos);
    // block-structured: collapse under the layout's quantization (default N/64 hexes, or the coarsest), then
    // every arc of the reduced complex >= 1
    const int rc2 = run({"mesh", model, "--block-structured", "--hexes", "640", "--stats", stats}, out, err);
    CHECK_MESSAGE(rc2 == 0, out, err);
    CHECK(out.find("requantize") != std::string::npos);
    CHECK(out.find("layout         hexes 10\n") != std::string::npos);
    CHECK(slurp(stats).find("\"block_structured\": true") != std::string::npos);
    CHECK(slurp(stats).find("\"layout\": \"hexes 10\"") != std::string::npos);
    const int rc3 = run({"mesh", model, "--block-structured", "--hexes", "60", "--layout", "coarsest", "--stats", stats},
                        out, err);
    CHECK_MESSAGE(rc3 == 0, out, err);
    CHECK(slurp(stats).find("\"layout\": \"coarsest\"") != std::string::npos);
    // the collapse ran under the layout's quantization: its zero counts are those of quantizing the model so
    auto zeros_of = [&](const QuantizeOptions& q) {
        const auto m2 = cli::read_model(model);
        (void)quantize(m2->cx, q);
        const ZeroCounts zc = zero_counts(m2->cx);
        return str("\"zero\": {\"blocks\": ", zc.blocks, ", \"patches\": ", zc.patches, ", \"arcs\": ", zc.arcs, "}");
    };
    CHECK_MESSAGE(slurp(stats).find(zeros_of(QuantizeOptions{})) != std::string::npos, zeros_of(QuantizeOptions{}));
    QuantizeOptions ten{QuantizeOptions::Mode::hexes};
    ten.hexes = 10;
    REQUIRE(zeros_of(ten) != zeros_of(QuantizeOptions{}));  // else the two runs would not tell the layouts apart
    CHECK(run({"mesh", model, "--block-structured", "--hexes", "640", "--stats", stats}, out, err) == 0);
    CHECK_MESSAGE(slurp(stats).find(zeros_of(ten)) != std::string::npos, zeros_of(ten));
    CHECK(io::default_layout_hexes(10000) == 156);
    CHECK(io::default_layout_hexes(10) == 1);
    QuantizeOptions target{QuantizeOptions::Mode::hexes};
    target.hexes = 640;
    CHECK(io::layout_quantization(QuantizeOptions{QuantizeOptions::Mode::hexes}, target).hexes == 10);
    CHECK(io::layout_quantization(ten, target).hexes == 10);
    CHECK(io::layout_quantization(QuantizeOptions{QuantizeOptions::Mode::coarsest}, target).mode ==
          QuantizeOptions::Mode::coarsest);
    CHECK(run({"mesh", model, "--hexes", "60", "--layout", "coarsest"}, out, err) == cli::exit_usage);
    CHECK(err.find("--layout needs --block-structured") != std::string::npos);
    CHECK(run({"mesh", model, "--block-structured", "--hexes", "60", "--layout", "0"}, out, err) == cli::exit_usage);
    // usage
    CHECK(run({"mesh", model}, out, err) == cli::exit_usage);
    CHECK(err.find("a quantization is required") != std::string::npos);
    CHECK(run({"mesh", model, "--block-structured", "--coarsest"}, out, err) == cli::exit_usage);
    CHECK(err.find("--block-structured needs --hexes N") != std::string::npos);
    CHECK(run({"mesh", model, "--coarsest", "--hexes", "5"}, out, err) == cli::exit_usage);
    CHECK(run({"mesh", model, "--coarsest", "--order", "sideways"}, out, err) == cli::exit_usage);
}

TEST_CASE("quantize/min_arc_length: a strictly positive quantization of a model with zeros") {
    synth::GeneratedTMesh g = conforming_grid(8, 4);
    Complex& cx = g.model->cx;
    QuantizeOptions q;
    (void)quantize(cx, q);
    CHECK(zero_counts(cx).arcs > 0);  // the coarsest quantization of a grid has zero arcs
    q.min_arc_length = 1;
    (void)quantize(cx, q);
    CHECK(check_quantization(cx).empty());
    for (const std::int32_t l : cx.arc_length) CHECK(l >= 1);
    q.min_arc_length = -1;
    CHECK_THROWS_AS((void)quantize(cx, q), QuantizeError);
}

TEST_CASE("pipeline/s07c_notch coarsest end to end (shared data)") {
    const fs::path file = data_root() / "mc3d-samples" / "hex-me" / "s07c_notch_MC.hexex";
    if (!fs::exists(file)) {
        MESSAGE(str("no shared data at ", file.string(), " (set HEXCOLLAPSE_DATA); skipping"));
        return;
    }
    io::HexRun run;
    run.model = cli::read_model(file.string());
    Model& m = *run.model;
    cli::QuantizationSource src;  // coarsest
    (void)cli::quantize_or_import(m, src);
    const ZeroCounts z = zero_counts(m.cx);
    CHECK(z.arcs == 2);
    CHECK(z.patches == 1);
    const std::uint64_t hexes = hex_count(m.cx);
    const cli::CollapseReport rep = cli::collapse_model(m, file.string(), collapse::CollapseOptions{}, false, "");
    REQUIRE_MESSAGE(rep.result.ok, rep.result.error);
    io::mesh_model(run, {.igm = small_budget()});
    check_mesh(run, hexes);
}

TEST_CASE("pipeline/the API's collapse and smoothing defaults are the meshing pipeline's (hexcollapse mesh, the demo)") {
    const hexcollapse::CollapseSettings api;
    const collapse::CollapseOptions pipeline = io::pipeline_collapse_options();
    CHECK(api.relax == pipeline.relax);
    CHECK(api.patch_merge == pipeline.patch_merge);
    CHECK(api.arc_merge == pipeline.arc_merge);
    CHECK(pipeline.relax);
    CHECK_FALSE(pipeline.patch_merge);
    CHECK_FALSE(pipeline.arc_merge);
    CHECK(collapse::CollapseOptions{}.patch_merge);  // hexcollapse collapse keeps them on
    CHECK(collapse::CollapseOptions{}.arc_merge);
    CHECK(hexcollapse::MapSettings{}.smooth == io::kPipelineSmoothRounds);
    CHECK(hexcollapse::MapSettings{}.optimize_map == io::kPipelineOptimizeMap);
}
