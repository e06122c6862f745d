/// engine/hex and io/hexmesh_*: hex extraction from the integer-grid map (exact counts, conformity, no
/// inverted hexes, feature membership), the three writers, `hexcollapse mesh`, and the zero-free shared
/// samples under their reference quantizations.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "core/str.hpp"
#include "hex/hex_mesh.hpp"
#include "igm/igm.hpp"
#include "io/hexmesh_out.hpp"
#include "io/hexmesh_pipeline.hpp"
#include "synth/tmesh_gen.hpp"
#include "test_files.hpp"

using namespace hexc;
using namespace hexc::test_files;
namespace fs = std::filesystem;

namespace {

io::HexRun generated_run(std::uint32_t blocks, synth::Domain domain, std::uint64_t seed, bool features) {
    synth::TMeshOptions o;
    o.blocks = blocks;
    o.domain = domain;
    o.seed = seed;
    o.features = features;
    o.target_tets = 2500;
    synth::GeneratedTMesh g = synth::generate_tmesh(o);
    synth::random_quantization(g.info, g.model->cx, seed + 3, 0.0);
    io::HexRun run;
    run.model = std::move(g.model);
    io::mesh_model(run);
    return run;
}

/// The vertices on a face of exactly one hex (the domain's boundary), counted without the library's helpers.
std::vector<bool> on_one_hex_face(const hex::HexMesh& h) {
    std::map<std::array<std::uint32_t, 4>, int> face_count;
    constexpr int kFaces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    for (const auto& x : h.hexes)
        for (const auto& f : kFaces) {
            std::array<std::uint32_t, 4> k{x[f[0]], x[f[1]], x[f[2]], x[f[3]]};
            std::sort(k.begin(), k.end());
            ++face_count[k];
        }
    std::vector<bool> out(h.n_verts(), false);
    for (const auto& [k, n] : face_count)
        if (n == 1)
            for (const std::uint32_t v : k) out[v] = true;
    return out;
}

/// Σ over blocks of the product of the frame's axis lengths (read off the frame's lowest edges).
std::uint64_t quantization_hexes(const Complex& cx) {
    std::uint64_t n = 0;
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) {
        std::uint64_t p = 1;
        for (int k = 0; k < 3; ++k) {
            std::int64_t s = 0;
            for (const HalfArc h : cx.block_frame[b].edge_arcs[block_edge_index(k, false, false)]) s += cx.arc_length[h.arc().v];
            p *= static_cast<std::uint64_t>(s);
        }
        n += p;
    }
    return n;
}

void check_valid(const io::HexRun& run) {
    const Complex& cx = run.model->cx;
    CHECK(run.hexes.n_hexes() == quantization_hexes(cx));
    CHECK(run.quality.hexes == run.hexes.n_hexes());
    CHECK(run.quality.inverted == 0);
    CHECK(run.quality.min_scaled_jacobian > 0);
    CHECK(run.conformity.ok());
    CHECK(run.conformity.bad_quads == 0);
    CHECK(run.conformity.boundary_not_on_patch == 0);
    CHECK(run.conformity.patch_quads_not_faces == 0);
    CHECK(run.hexes.unlocated == 0);
    CHECK(run.map.bijective_blocks() == cx.n_blocks());
    // Euler characteristic of a conforming hex mesh of a ball-like domain is checked through the face
    // count: 6H = 2·interior + boundary
    CHECK(6ull * run.hexes.n_hexes() == 2ull * run.conformity.interior_quads + run.conformity.boundary_quads);
}

}  // namespace

TEST_CASE("hex/cube, L-shape and a multi-block model: exact counts, conforming, nothing inverted") {
    {
        INFO("cube");
        const auto run = generated_run(1, synth::Domain::box, 1, false);
        check_valid(run);
        CHECK(run.quality.min_scaled_jacobian > 0.999);  // identity charts of a box: a regular grid
    }
    {
        INFO("L");
        const auto run = generated_run(3, synth::Domain::L, 2, false);
        check_valid(run);
    }
    {
        INFO("multi-block with T-junctions and features");
        const auto run = generated_run(16, synth::Domain::box, 6, true);
        check_valid(run);
        const Complex& cx = run.model->cx;
        // feature surfaces are covered by hex faces: every feature patch contributes its A·B quads
        std::map<std::uint32_t, std::uint64_t> feature_quads;
        for (std::size_t q = 0; q < run.hexes.quads.size(); ++q)
            if (run.hexes.quad_flags[q] & flag_feature) ++feature_quads[run.hexes.quad_patch[q].v];
        std::uint32_t feature_patches = 0;
        for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
            if (!(cx.patch_flags[p] & flag_feature)) continue;
            ++feature_patches;
            CHECK(feature_quads[p] == std::uint64_t(cx.patch_side_length(Patch{p}, 0) * cx.patch_side_length(Patch{p}, 1)));
        }
        CHECK(feature_patches > 0);
        // vertices carry their cell: those on feature arcs are feature vertices, positions on the arc
        for (std::uint32_t v = 0; v < run.hexes.n_verts(); ++v) {
            const std::uint32_t c = run.hexes.vert_cell[v];
            switch (run.hexes.vert_dim[v]) {
                case 0: CHECK(run.hexes.vert_flags[v] == cx.node_flags[c]); break;
                case 1: CHECK(run.hexes.vert_flags[v] == cx.arc_flags[c]); break;
                case 2: CHECK(run.hexes.vert_flags[v] == cx.patch_flags[c]); break;
                default: CHECK(run.hexes.vert_flags[v] == cx.block_flags[c]);
            }
        }
    }
}

TEST_CASE("hex/scaled Jacobian of a unit cube, a sheared and an inverted hex") {
    std::array<Vec3, 8> p{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0),
                          Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(1, 1, 1), Vec3(0, 1, 1)};
    CHECK(hex::scaled_jacobian(p) == doctest::Approx(1.0));
    auto q = p;
    for (int c = 4; c < 8; ++c) q[c].x() += 1;  // 45° shear
    CHECK(hex::scaled_jacobian(q) == doctest::Approx(std::sqrt(0.5)));
    std::swap(p[0], p[4]);
    std::swap(p[1], p[5]);
    std::swap(p[2], p[6]);
    std::swap(p[3], p[7]);  // mirrored
    CHECK(hex::scaled_jacobian(p) < 0);
}

TEST_CASE("hex/writers: .mesh, .vtu, .ovm are consistent, byte-stable and atomic") {
    const auto run = generated_run(5, synth::Domain::box, 9, true);
    const hex::HexMesh& h = run.hexes;
    TempDir d;
    for (const char* ext : {".mesh", ".vtu", ".ovm"}) {
        const fs::path p = d.path / (std::string("m") + ext);
        io::write_hex_mesh(p, h);
        const std::string a = slurp(p);
        io::write_hex_mesh(p, h);
        CHECK(slurp(p) == a);
    }
    CHECK(d.entries() == std::vector<std::string>{"m.mesh", "m.ovm", "m.vtu"});  // no temp files left
    CHECK_THROWS_AS(io::write_hex_mesh(d.path / "m.obj", h), std::invalid_argument);
    CHECK_THROWS_AS(io::write_hex_mesh(d.path / "missing" / "m.vtu", h), std::runtime_error);

    {  // Medit: counts and 1-based hexes with block refs
        std::istringstream in(slurp(d.path / "m.mesh"));
        std::string word;
        std::size_t nv = 0, nq = 0, nh = 0;
        while (in >> word) {
            if (word == "Vertices") in >> nv;
            if (word == "Quadrilaterals") in >> nq;
            if (word == "Hexahedra") {
                in >> nh;
                std::uint32_t x = 0, lo = ~0u, hi = 0;
                for (std::size_t i = 0; i < nh; ++i)
                    for (int c = 0; c < 9; ++c) {
                        in >> x;
                        if (c < 8) lo = std::min(lo, x), hi = std::max(hi, x);
                    }
                CHECK(lo == 1);
                CHECK(hi == h.n_verts());
            }
        }
        CHECK(nv == h.n_verts());
        CHECK(nh == h.n_hexes());
        CHECK(nq > 0);
    }
    {  // OVM: read back; every face in at most two cells, twice only through opposite half-faces, and each
       // cell's half-face normal points into the cell
        std::istringstream in(slurp(d.path / "m.ovm"));
        std::string line;
        std::getline(in, line);
        CHECK(line == "OVM ASCII");
        std::string word;
        std::size_t n = 0;
        in >> word >> n;
        REQUIRE(word == "Vertices");
        std::vector<Vec3> pos(n);
        for (auto& p : pos) in >> p[0] >> p[1] >> p[2];
        in >> word >> n;
        REQUIRE(word == "Edges");
        std::vector<std::array<std::uint32_t, 2>> edges(n);
        for (auto& e : edges) in >> e[0] >> e[1];
        in >> word >> n;
        REQUIRE(word == "Faces");
        std::vector<std::vector<std::uint32_t>> faces(n);  // vertex cycles
        for (auto& f : faces) {
            int k = 0;
            in >> k;
            for (int i = 0; i < k; ++i) {
                std::uint32_t he = 0;
                in >> he;
                const auto& e = edges[he / 2];
                f.push_back(he % 2 ? e[1] : e[0]);
            }
        }
        in >> word >> n;
        REQUIRE(word == "Polyhedra");
        CHECK(n == h.n_hexes());
        std::map<std::uint32_t, std::vector<std::uint32_t>> uses;
        for (std::size_t c = 0; c < n; ++c) {
            int k = 0;
            in >> k;
            REQUIRE(k == 6);
            std::vector<std::uint32_t> hfs(6);
            Vec3 centre = Vec3::Zero();
            for (auto& x : hfs) {
                in >> x;
                for (const auto v : faces[x / 2]) centre += pos[v] / 24.0;
            }
            for (const auto x : hfs) {
                auto cyc = faces[x / 2];
                if (x % 2) std::reverse(cyc.begin(), cyc.end());
                const Vec3 nrm = (pos[cyc[1]] - pos[cyc[0]]).cross(pos[cyc[2]] - pos[cyc[0]]);
                CHECK(nrm.dot(centre - pos[cyc[0]]) > 0);
                uses[x / 2].push_back(x);
            }
        }
        for (const auto& [f, hs] : uses) {
            REQUIRE(hs.size() <= 2);
            if (hs.size() == 2) CHECK(hs[0] != hs[1]);
        }
        CHECK(uses.size() == faces.size());
    }
}

TEST_CASE("cli/mesh: generated model in, valid hex mesh and stats out") {
    TempDir d;
    std::string out, err;
    const std::string model = (d.path / "m.hexex").string();
    REQUIRE(run({"generate", "--blocks", "6", "--tets", "2000", "--seed", "3", "--zeros", "0", "-o", model}, out, err) ==
            0);
    const std::string hexq = (d.path / "m.hexq").string(), vtu = (d.path / "h.vtu").string(),
                      stats = (d.path / "s.json").string();
    CHECK(run({"mesh", model, "--quantization", hexq, "-o", vtu, "--stats", stats}, out, err) == 0);
    CHECK(out.find("valid") != std::string::npos);
    CHECK(fs::exists(vtu));
    const std::string js = slurp(stats);
    for (const char* key : {"\"read\"", "\"build\"", "\"igm\"", "\"extract\"", "\"total\"", "\"hexes\"",
                            "\"min_scaled_jacobian\"", "\"avg_scaled_jacobian\"", "\"inverted\": 0",
                            "\"bijective_blocks_percent\": 100"})
        CHECK_MESSAGE(js.find(key) != std::string::npos, key);
    CHECK(run({"mesh", model, "--quantization", hexq, "--quiet"}, out, err) == 0);
    CHECK(out.empty());
    // nothing inverted: --explain-inverted adds no line
    CHECK(run({"mesh", model, "--quantization", hexq, "--explain-inverted"}, out, err) == 0);
    CHECK(out.find("inverted hex ") == std::string::npos);
    CHECK(out.find("valid") != std::string::npos);
    CHECK(run({"mesh", model, "--quantization", hexq, "--scale", "2", "-o", (d.path / "h.ovm").string(), "--quiet"},
              out, err) == 0);
    // usage errors
    CHECK(run({"mesh", model}, out, err) == cli::exit_usage);
    CHECK(err.find("a quantization is required") != std::string::npos);
    CHECK(run({"mesh", model, "-q", hexq, "-o", "x.obj"}, out, err) == cli::exit_usage);
    // zero elements: collapsed first (tests/test_pipeline.cpp)
}

TEST_CASE("hex/the zero-free shared samples under their reference quantizations") {
    const fs::path root = data_root();
    const fs::path samples = root / "mc3d-samples", quant = root / "reference-quantizations";
    if (!fs::is_directory(samples) || !fs::is_directory(quant)) {
        MESSAGE(str("no shared data under ", root.string(), " (set HEXCOLLAPSE_DATA); skipping"));
        return;
    }
    struct Sample {
        const char* hexex;
        const char* hexq;
        std::int32_t scale;
    };
    // scale: the reference quantization multiplied (all five also mesh at scale 1, but double-torus's 5
    // hexes of a genus-2 solid share faces, so it is checked at a scale where hexes are distinct)
    for (const Sample s : {Sample{"hex-me/s01c_cube_MC.hexex", "s01c_cube.hexq", 1},
                           Sample{"metamesh-guided-hexalab/2017_-_Explicit_Cylindrical_Maps_for_General_Tubular_Shapes_"
                                  "cylinder_grid_MC.hexex",
                                  "2017_-_Explicit_Cylindrical_Maps_for_General_Tubular_Shapes_cylinder_grid.hexq", 1},
                           Sample{"singularity-constrained-fields/fanpart_MC.hexex", "fanpart.hexq", 1},
                           Sample{"singularity-constrained-fields/sphere_MC.hexex", "sphere.hexq", 1},
                           Sample{"singularity-constrained-fields/sphere_MC.hexex", "sphere.hexq", 3}}) {
        CAPTURE(s.hexex);
        CAPTURE(s.scale);
        const io::HexRun run = io::run_hex_pipeline(samples / s.hexex, quant / s.hexq, s.scale);
        check_valid(run);
    }
    // a sample with zero elements is refused
    CHECK_THROWS_WITH_AS((void)io::run_hex_pipeline(samples / "hex-me/s07c_notch_MC.hexex", quant / "s07c_notch.hexq"),
                         doctest::Contains("zero elements present: collapse is needed first"),
                         std::runtime_error);
}

TEST_CASE("hex/smoothing moves vertices off the boundary and features only, and repairs inverted hexes") {
    auto run = generated_run(12, synth::Domain::box, 12, false);
    hex::HexMesh& h = run.hexes;
    REQUIRE(hex::hex_quality(h).inverted == 0);
    // the fixed vertices, found independently of the smoother: on a face of one hex (the domain's
    // boundary) or with a feature flag
    const std::vector<bool> on_boundary = on_one_hex_face(h);
    // push one block-interior vertex and one vertex of an interior, non-feature patch (with free
    // neighbours only) through their neighbours
    const auto free_around = [&](std::uint32_t v) {
        for (const auto& x : h.hexes)
            if (std::find(x.begin(), x.end(), v) != x.end())
                for (const std::uint32_t u : x)
                    if (on_boundary[u] || (h.vert_flags[u] & flag_feature)) return false;
        return true;
    };
    std::uint32_t block_v = NONE, patch_v = NONE;
    for (std::uint32_t i = 0; i < h.n_verts(); ++i) {
        if (h.vert_dim[i] == 3 && block_v == NONE && !on_boundary[i]) block_v = i;
        if (h.vert_dim[i] == 2 && patch_v == NONE && free_around(i)) patch_v = i;
    }
    REQUIRE(block_v != NONE);
    REQUIRE(patch_v != NONE);
    const auto before = h.pos;
    for (const std::uint32_t v : {block_v, patch_v}) {
        Vec3 far = Vec3::Zero();
        for (const auto& x : h.hexes)
            if (std::find(x.begin(), x.end(), v) != x.end()) far = h.pos[x[6]] - h.pos[x[0]];
        h.pos[v] += 1.5 * far;
    }
    const std::uint32_t inverted = hex::hex_quality(h).inverted;
    REQUIRE(inverted > 0);
    const double avg_before = hex::hex_quality(h).avg_scaled_jacobian;
    CHECK(hex::smooth_hexes(h, 10) > 0);
    const hex::Quality q = hex::hex_quality(h);
    CHECK(q.inverted == 0);
    CHECK(q.avg_scaled_jacobian > avg_before);
    for (std::uint32_t i = 0; i < h.n_verts(); ++i)
        if (on_boundary[i] || (h.vert_flags[i] & flag_feature)) CHECK(h.pos[i] == before[i]);
}

namespace {

/// An n x n x n grid of unit hexes (VTK corner order), every vertex a block vertex of block 0.
hex::HexMesh hex_grid(int n) {
    hex::HexMesh h;
    const auto id = [n](int i, int j, int k) { return std::uint32_t((k * (n + 1) + j) * (n + 1) + i); };
    for (int k = 0; k <= n; ++k)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) {
                h.pos.emplace_back(double(i), double(j), double(k));
                h.vert_dim.push_back(3);
                h.vert_cell.push_back(0);
                h.vert_flags.push_back(0);
            }
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                h.hexes.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                                   id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
                h.hex_block.push_back(Block{0});
            }
    return h;
}

}  // namespace

TEST_CASE("hex/smoothing repairs hexes that no single vertex move can open") {
    // a 5^3 grid, its 64 inner vertices thrown up to 2.5 cells away (the boundary stays): ~115 of the 125
    // hexes inverted. The single-vertex rules (no hex of the vertex more inverted) stall in tangles where
    // every move of one vertex inverts a neighbour's hex; the rescue pass lets the compass trade them and
    // keeps its result only where the mesh ends with fewer inverted hexes. Without it, 10 rounds leave 334
    // inverted hexes over these 40 seeds (seed 6: 1); with it 293 (seed 6: 0).
    std::uint32_t total = 0;
    for (std::uint64_t seed = 0; seed < 40; ++seed) {
        hex::HexMesh h = hex_grid(5);
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> d(-2.5, 2.5);
        for (std::uint32_t v = 0; v < h.n_verts(); ++v) {
            const Vec3 p = h.pos[v];
            if (p.minCoeff() > 0 && p.maxCoeff() < 5) h.pos[v] += Vec3(d(rng), d(rng), d(rng));
        }
        const std::vector<Vec3> grid = hex_grid(5).pos, thrown = h.pos;
        const std::uint32_t before = hex::hex_quality(h).inverted;
        REQUIRE(before > 100);
        (void)hex::smooth_hexes(h, 10);
        const std::uint32_t after = hex::hex_quality(h).inverted;
        CHECK(after < before);
        if (seed == 6) CHECK(after == 0);
        total += after;
        for (std::uint32_t v = 0; v < h.n_verts(); ++v)
            if (grid[v].minCoeff() == 0 || grid[v].maxCoeff() == 5) CHECK(h.pos[v] == thrown[v]);
    }
    CHECK(total <= 300);
}

TEST_CASE("hex/smoothing leaves feature vertices where they are") {
    auto run = generated_run(4, synth::Domain::box, 12, true);
    hex::HexMesh& h = run.hexes;
    std::vector<bool> feature(h.n_verts(), false);
    std::size_t n_feature = 0;
    for (std::uint32_t i = 0; i < h.n_verts(); ++i) feature[i] = (h.vert_flags[i] & flag_feature) != 0;
    for (std::size_t q = 0; q < h.quads.size(); ++q)
        if (h.quad_flags[q] & flag_feature)
            for (const std::uint32_t v : h.quads[q]) feature[v] = true;
    for (const bool f : feature) n_feature += f;
    REQUIRE(n_feature > 0);
    // every free vertex nudged off its place, so the smoother has work everywhere
    const auto before = h.pos;
    for (std::uint32_t i = 0; i < h.n_verts(); ++i)
        if (!feature[i]) h.pos[i] += Vec3(1e-3, -2e-3, 1.5e-3);
    (void)hex::smooth_hexes(h, 5);
    for (std::uint32_t i = 0; i < h.n_verts(); ++i)
        if (feature[i]) CHECK(h.pos[i] == before[i]);
}

TEST_CASE("hex/smoothing with the map slides boundary and feature vertices on their own planes and lines") {
    auto run = generated_run(12, synth::Domain::L, 12, true);
    hex::HexMesh& h = run.hexes;
    REQUIRE(hex::hex_quality(h).inverted == 0);
    // the generated domain's patches are axis-aligned planes and its arcs axis-aligned lines: per patch the
    // axes on which all its quad corners agree, per arc those on which its points agree
    const std::uint32_t nv = h.n_verts();
    std::map<std::uint32_t, std::array<bool, 3>> patch_flat, arc_flat;
    std::map<std::uint32_t, Vec3> patch_ref;
    for (std::size_t q = 0; q < h.quads.size(); ++q) {
        const std::uint32_t p = h.quad_patch[q].v;
        auto [it, fresh] = patch_flat.try_emplace(p, std::array<bool, 3>{true, true, true});
        if (fresh) patch_ref[p] = h.pos[h.quads[q][0]];
        for (const std::uint32_t v : h.quads[q])
            for (int k = 0; k < 3; ++k) it->second[k] = it->second[k] && h.pos[v][k] == patch_ref[p][k];
    }
    std::map<std::uint32_t, std::vector<std::uint32_t>> arc_points;
    for (std::uint32_t v = 0; v < nv; ++v)
        if (h.vert_dim[v] == 1) arc_points[h.vert_cell[v]].push_back(v);
    for (const auto& [a, pts] : arc_points) {
        std::array<bool, 3> flat{true, true, true};
        if (pts.size() < 2) flat = {false, false, false};  // one point shows no line: not checked
        for (const std::uint32_t v : pts)
            for (int k = 0; k < 3; ++k) flat[k] = flat[k] && h.pos[v][k] == h.pos[pts[0]][k];
        arc_flat[a] = flat;
    }
    // the kept vertices, found independently of the smoother (a face of one hex, or a feature)
    std::vector<bool> kept = on_one_hex_face(h);
    for (std::uint32_t v = 0; v < nv; ++v) kept[v] = kept[v] || (h.vert_flags[v] & flag_feature);
    for (std::size_t q = 0; q < h.quads.size(); ++q)
        if (h.quad_flags[q] & flag_feature)
            for (const std::uint32_t v : h.quads[q]) kept[v] = true;
    // push one boundary patch vertex most of the way across a quad of its patch onto the opposite corner
    // (it stays in the plane; along an edge the scaled Jacobian would not see it)
    std::uint32_t pushed = NONE;
    for (std::size_t q = 0; q < h.quads.size() && pushed == NONE; ++q) {
        const std::uint32_t v = h.quads[q][0], u = h.quads[q][2];
        if (!run.model->cx.is_boundary(h.quad_patch[q]) || h.vert_dim[v] != 2 || h.vert_cell[v] != h.quad_patch[q].v) continue;
        h.pos[v] += 0.97 * (h.pos[u] - h.pos[v]);
        pushed = v;
    }
    REQUIRE(pushed != NONE);
    const double pushed_sj = hex::hex_quality(h).min_scaled_jacobian;
    REQUIRE(pushed_sj < 0.2);
    const auto before = h.pos;
    CHECK(hex::smooth_hexes(h, 10, &run.map) > 0);
    std::uint32_t slid = 0;
    for (std::uint32_t v = 0; v < nv; ++v) {
        if (!kept[v]) continue;
        if (h.vert_dim[v] == 0) CHECK(h.pos[v] == before[v]);
        const std::array<bool, 3>* flat = h.vert_dim[v] == 2   ? &patch_flat[h.vert_cell[v]]
                                          : h.vert_dim[v] == 1 ? &arc_flat[h.vert_cell[v]]
                                                               : nullptr;
        if (flat)
            for (int k = 0; k < 3; ++k)
                if ((*flat)[k]) CHECK(h.pos[v][k] == before[v][k]);
        slid += h.pos[v] != before[v];
    }
    CHECK(slid > 0);
    CHECK(h.pos[pushed] != before[pushed]);
    const hex::Quality q = hex::hex_quality(h);
    CHECK(q.inverted == 0);
    CHECK(q.min_scaled_jacobian > pushed_sj);

    // with the complex, nodes slide too: along a crease or on their patches, so a node keeps every
    // coordinate on which all the boundary and feature quads around it are flat
    std::map<std::uint32_t, std::array<bool, 3>> node_flat;
    for (std::size_t q2 = 0; q2 < h.quads.size(); ++q2) {
        if (!run.model->cx.is_boundary(h.quad_patch[q2]) && !(h.quad_flags[q2] & flag_feature)) continue;
        for (const std::uint32_t v : h.quads[q2]) {
            if (h.vert_dim[v] != 0) continue;
            auto [it, fresh] = node_flat.try_emplace(v, std::array<bool, 3>{true, true, true});
            for (const std::uint32_t u : h.quads[q2])
                for (int k = 0; k < 3; ++k) it->second[k] = it->second[k] && h.pos[u][k] == h.pos[v][k];
        }
    }
    REQUIRE(!node_flat.empty());
    const auto settled = h.pos;
    (void)hex::smooth_hexes(h, 10, &run.map, &run.model->cx);
    for (const auto& [v, flat] : node_flat)
        for (int k = 0; k < 3; ++k)
            if (flat[k]) CHECK(h.pos[v][k] == settled[v][k]);
    CHECK(hex::hex_quality(h).inverted == 0);
}

TEST_CASE("hex/explain_inverted: fixed corners are searched exactly, an arc corner over its polyline points") {
    // one hex in VTK order whose corner 6 = (1,1,1) sits at (0.2,0.2,-0.5): inverted there
    hex::HexMesh h;
    h.pos = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0),
             Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0.2, 0.2, -0.5), Vec3(0, 1, 1)};
    h.vert_dim.assign(8, 0);
    h.vert_cell = {0, 1, 2, 3, 4, 5, 6, 7};
    h.vert_flags.assign(8, 0);
    h.hexes = {{0, 1, 2, 3, 4, 5, 6, 7}};
    h.hex_block = {Block{0}};
    const double sj = hex::scaled_jacobian({h.pos[0], h.pos[1], h.pos[2], h.pos[3], h.pos[4], h.pos[5], h.pos[6], h.pos[7]});
    REQUIRE(sj <= 0);
    // without the map every corner is kept (all on the boundary) and none slides: the one placement is it
    auto r = hex::explain_inverted(h);
    REQUIRE(r.size() == 1);
    CHECK(r[0].hex == 0);
    CHECK(r[0].searched);
    CHECK(r[0].tried == 1);
    CHECK(r[0].best == doctest::Approx(sj));
    for (const auto& c : r[0].corners) CHECK(c.freedom == hex::InvertedHex::Freedom::fixed);
    // corner 6 on arc 0, whose polyline passes through (1,1,1): the search finds the valid placement
    igm::IntegerGridMap map;
    map.arcs.resize(1);
    map.arcs[0].xyz = {Vec3(0.2, 0.2, -0.5), Vec3(0.6, 0.6, 0.2), Vec3(1, 1, 1)};
    h.vert_dim[6] = 1;
    h.vert_cell[6] = 0;
    r = hex::explain_inverted(h, &map);
    REQUIRE(r.size() == 1);
    CHECK(r[0].corners[6].freedom == hex::InvertedHex::Freedom::arc);
    CHECK(r[0].searched);
    CHECK(r[0].tried == 3);
    CHECK(r[0].best == doctest::Approx(1.0));
    CHECK(r[0].scaled_jacobian == doctest::Approx(sj));
    // over the cap nothing is enumerated
    r = hex::explain_inverted(h, &map, nullptr, 2);
    CHECK_FALSE(r[0].searched);
    CHECK(r[0].best == doctest::Approx(sj));
}
