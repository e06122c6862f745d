/// engine/quantize on hand-made T-meshes: the separation check (what naive rounding breaks and the
/// quantizer keeps), the coarsest and target-count modes, the validator's verdict on imported
/// quantizations naming the violated constraint, and generated T-meshes with features and singular arcs.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string_view>
#include <string>
#include <vector>

#include "build/build_complex.hpp"
#include "check/check_embedding.hpp"
#include "check/check_tmesh.hpp"
#include "core/str.hpp"
#include "grid_fixture.hpp"
#include "io/hexq.hpp"
#include "quantize/check_quantization.hpp"
#include "quantize/quantize.hpp"
#include "quantize/separation.hpp"
#include "synth/tmesh_gen.hpp"

using namespace hexc;
using fixtures::Grid;
using fixtures::plane_faces;

namespace {

/// A Kuhn grid of xs.size()-1 x ys.size()-1 x zs.size()-1 cubes whose grid planes sit at the given
/// coordinates (identity charts), so parametric lengths can be made to round badly.
Grid stretched_grid(const std::vector<double>& xs, const std::vector<double>& ys, const std::vector<double>& zs) {
    Grid g = fixtures::kuhn_grid(static_cast<int>(xs.size()) - 1, static_cast<int>(ys.size()) - 1,
                                 static_cast<int>(zs.size()) - 1);
    for (Vec3& p : g.mesh.vert_pos)
        p = Vec3(xs[static_cast<std::size_t>(p.x())], ys[static_cast<std::size_t>(p.y())], zs[static_cast<std::size_t>(p.z())]);
    for (std::uint32_t t = 0; t < g.mesh.n_tets(); ++t)
        for (int c = 0; c < 4; ++c) g.mesh.tet_uvw[4 * t + c] = g.mesh.pos(g.mesh.vert(Tet{t}, c));
    return g;
}

constexpr double kPlate = 0.375;  // the plane x = kPlate: parametric distance 0.375 from the boundary x = 0

bool in(double v, double lo, double hi) { return v > lo && v < hi; }

/// The box [0, 4] x [0, 6]^2: a layer x in [0, kPlate] cut by the planes y, z = 2, 4 into 9 blocks, and one
/// block x in [kPlate, 4] whose -x side is tiled by the layer's 9 patches (a T-mesh side: T-nodes on its
/// edges and inside it). With `feature`, the middle patch of the plane x = kPlate is a feature surface with
/// its rim as feature curves and its corners as feature points (paper App. B conventions).
std::unique_ptr<Model> plate_model(bool feature) {
    const Grid g = stretched_grid({0, kPlate, 4}, {0, 2, 4, 6}, {0, 2, 4, 6});
    const TetMesh& m = g.mesh;
    std::vector<HalfFace> walls = plane_faces(m, 0, kPlate);
    for (const double c : {2.0, 4.0})
        for (int a = 1; a < 3; ++a) walls = fixtures::concat(walls, plane_faces(m, a, c, [](const Vec3& x) { return x.x() < kPlate; }));
    std::vector<HalfFace> faces;
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    if (feature) {
        faces = plane_faces(m, 0, kPlate, [](const Vec3& c) { return in(c.y(), 2, 4) && in(c.z(), 2, 4); });
        auto rim = [](const Vec3& p) {
            return p.x() == kPlate && p.y() >= 2 && p.y() <= 4 && p.z() >= 2 && p.z() <= 4 &&
                   (p.y() == 2 || p.y() == 4 || p.z() == 2 || p.z() == 4);
        };
        for (std::uint32_t e = 0; e < m.n_edges(); ++e) {
            const Vec3 &a = m.pos(m.edge_v(Edge{e}, 0)), &b = m.pos(m.edge_v(Edge{e}, 1));
            if (rim(a) && rim(b) && (a.y() == b.y() || a.z() == b.z()) && (a.y() == b.y() ? a.y() != 3 : a.z() != 3))
                edges.push_back(Edge{e});
        }
        for (std::uint32_t v = 0; v < m.n_verts(); ++v) {
            const Vec3& p = m.pos(Vert{v});
            if (p.x() == kPlate && (p.y() == 2 || p.y() == 4) && (p.z() == 2 || p.z() == 4)) verts.push_back(Vert{v});
        }
    }
    BuildInput in;
    in.walls = walls;
    in.feature_faces = faces;
    in.feature_edges = edges;
    in.feature_verts = verts;
    auto md = build_complex(g.mesh, in);
    REQUIRE(first_violation(check_tmesh(md->cx)) == "");
    REQUIRE(first_violation(check_embedding(md->mesh, md->emb)) == "");
    return md;
}

std::uint32_t feature_patch(const Complex& cx) {
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        if (cx.patch_flags[p] & flag_feature) return p;
    return NONE;
}

/// Sum of a block's edge run along axis k.
std::int64_t axis_len(const Complex& cx, std::uint32_t b, int k) {
    std::int64_t s = 0;
    for (const HalfArc h : cx.block_frame[b].edge_arcs[block_edge_index(k, false, false)]) s += cx.arc_length[h.arc().v];
    return s;
}

/// The x-thickness of the layer [0, kPlate] and of the big block, read off arcs by parametric length.
std::pair<std::int64_t, std::int64_t> x_layers(const Complex& cx) {
    std::int64_t layer = -1, big = -1;
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        if (cx.arc_param_length[a] == kPlate) layer = cx.arc_length[a];
        if (cx.arc_param_length[a] == 4 - kPlate) big = cx.arc_length[a];
    }
    return {layer, big};
}

void naive_rounding(Complex& cx, double scale) {
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) cx.arc_length[a] = static_cast<std::int32_t>(std::lround(scale * cx.arc_param_length[a]));
}

std::string hexq_text(const Model& md) {
    std::ostringstream os;
    io::write_hexq(os, md.mesh, md.emb, md.cx);
    return os.str();
}

}  // namespace

TEST_CASE("quantize/a feature plane near the boundary: rounding collapses it onto the boundary, ours keeps it apart") {
    const auto md = plate_model(true);
    Complex& cx = md->cx;
    CHECK(cx.n_blocks() == 10);
    const std::uint32_t fp = feature_patch(cx);
    REQUIRE(fp != NONE);
    CHECK((cx.patch_flags[fp] & flag_critical) != 0);

    // Rounding the parametric lengths (scale 1) gives the layer [0, 0.375] thickness 0: every patch
    // equality and every link still holds, but the feature region lies on the boundary x = 0.
    naive_rounding(cx, 1.0);
    CHECK(x_layers(cx).first == 0);
    CHECK(check_tmesh(cx, {.require_quantization = true}).empty());
    const auto v = check_quantization(cx);
    REQUIRE(v.size() == 1);
    CHECK(v[0].rule == "quant.separation");
    CHECK(v[0].detail.find(str("region of patch ", fp)) != std::string::npos);  // the feature region is named
    // with the geometric separation check alone: the feature region meets the boundary x = 0 region
    const CriticalEntities ce = critical_entities(cx);
    const auto sep = check_separation(cx, ce);
    bool feature_vs_boundary = false;
    for (const auto& s : sep.violations) {
        const bool e_feat = ce.kind[s.e] == CriticalEntities::Kind::region && ce.rep[s.e] == fp;
        const bool f_feat = ce.kind[s.f] == CriticalEntities::Kind::region && ce.rep[s.f] == fp;
        const std::uint32_t other = e_feat ? s.f : f_feat ? s.e : NONE;
        if (other != NONE && ce.kind[other] == CriticalEntities::Kind::region && (cx.patch_flags[ce.rep[other]] & flag_boundary))
            feature_vs_boundary = true;
    }
    CHECK(feature_vs_boundary);

    SUBCASE("target hex count at scale 1: close to the rounding, but separated") {
        const QuantizeStats st = quantize(cx, {.mode = QuantizeOptions::Mode::hexes, .hexes = 4 * 6 * 6});
        CHECK(st.scale == doctest::Approx(1.0));
        CHECK(st.cuts >= 1);
        CHECK(check_quantization(cx).empty());
        CHECK(x_layers(cx).first >= 1);
        CHECK(x_layers(cx).second >= 1);
        // every y and z arc (parametric length 2) keeps its rounded length: the cut only opened the layer
        for (std::uint32_t a = 0; a < cx.n_arcs(); ++a)
            if (cx.arc_param_length[a] == 2) CHECK(cx.arc_length[a] == 2);
    }
    SUBCASE("coarsest: one hex layer on each side of the feature plane, nothing more") {
        const QuantizeStats st = quantize(cx, {});
        CHECK(check_quantization(cx).empty());
        // The minimum: x: the feature must be 1 away from x = 0 and from x = 4 (the big block); y and z: its
        // rim links need >= 1 and must be 1 away from the boundary on both sides, so 3 layers each.
        CHECK(x_layers(cx) == std::pair<std::int64_t, std::int64_t>(1, 1));
        for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) CHECK(axis_len(cx, b, 0) == 1);
        CHECK(st.zeros.blocks == 0);
        CHECK(st.zeros.hexes == 9 + 1 * 3 * 3);
    }
}

TEST_CASE("quantize/without the feature the same layer collapses (zero blocks are allowed)") {
    const auto md = plate_model(false);
    Complex& cx = md->cx;
    REQUIRE(feature_patch(cx) == NONE);
    naive_rounding(cx, 1.0);
    CHECK(check_quantization(cx).empty());  // the rounding that was invalid with the feature is valid here
    const QuantizeStats st = quantize(cx, {});
    CHECK(check_quantization(cx).empty());
    const auto [layer, big] = x_layers(cx);
    CHECK(layer + big == 1);  // the boundary creases along x need 1; nothing else does
    CHECK(st.zeros.blocks >= 1);
    CHECK(st.cuts == 0);
}

TEST_CASE("quantize/imported quantizations: an invalid one is rejected naming the constraint") {
    const auto md = plate_model(true);
    Complex& cx = md->cx;
    (void)quantize(cx, {});
    const std::string good = hexq_text(*md);
    auto import = [&](const std::string& text) {
        for (auto& l : cx.arc_length) l = Complex::kUnset;
        io::apply_hexq(io::parse_hexq(text, "q.hexq"), md->mesh, md->emb, cx);
        return check_quantization(cx);
    };
    CHECK(import(good).empty());

    SUBCASE("a patch whose opposite sides differ: the patch and its sides are named") {
        // raise one arc of length 1 along x: the patches holding it lose their balance
        std::istringstream in(good);
        std::string out, line;
        std::uint32_t changed = NONE;
        for (std::uint32_t i = 0; std::getline(in, line); ++i) {
            std::string_view rest = line;
            if (i >= 2 && changed == NONE && cx.arc_param_length[i - 2] == kPlate) {
                // appended piecewise rather than line.replace(0, find(' '), "5"): GCC 12 at -O3 warns
                // (-Wrestrict, a known false positive) on the string operations of the simpler forms
                out.push_back('5');
                rest.remove_prefix(std::min(rest.find(' '), rest.size()));
                changed = i - 2;
            }
            out.append(rest);
            out.push_back('\n');
        }
        REQUIRE(changed != NONE);
        const auto v = import(out);
        REQUIRE(!v.empty());
        CHECK(v[0].rule == "quant.patch");
        const Patch p = cx.arc_patches[changed][0];
        bool named = false;
        for (const Patch q : cx.arc_patches[changed]) named = named || v[0].detail.starts_with(str("patch ", q.v, ": side "));
        CHECK(named);
        CHECK(v[0].detail.find(" sum ") != std::string::npos);
        (void)p;
    }
    SUBCASE("the rounded quantization: the separated pair is named") {
        naive_rounding(cx, 1.0);
        const auto v = import(hexq_text(*md));
        REQUIRE(!v.empty());
        CHECK(v[0].rule == "quant.separation");
        CHECK(v[0].detail.find(" and ") != std::string::npos);
        CHECK(v[0].detail.find(" meet at block ") != std::string::npos);
    }
    SUBCASE("all zero: a critical link of length 0") {
        for (auto& l : cx.arc_length) l = 0;
        const auto v = import(hexq_text(*md));
        REQUIRE(!v.empty());
        CHECK(v[0].rule == "quant.link");
        CHECK(v[0].detail.find("has length 0") != std::string::npos);
        // collecting everything: every rule beyond check_tmesh's fires on the all-zero quantization
        const auto all = check_quantization(cx, {.all = true});
        for (const char* rule : quantization_rules()) {
            CAPTURE(rule);
            CHECK(std::any_of(all.begin(), all.end(), [&](const Violation& x) { return x.rule == rule; }));
        }
    }
}

TEST_CASE("quantize/separation: two critical nodes joined by a zero arc") {
    // The feature plate's valid coarsest result with the y-layer [2, 4] squeezed to 0: still a consistent
    // T-mesh quantization, but the rim's feature corners (critical nodes) land on each other (the rim links
    // along y get length 0 too, which check_quantization reports first; the separation check alone names
    // the corner pairs).
    const auto md = plate_model(true);
    Complex& cx = md->cx;
    (void)quantize(cx, {});
    auto y_span = [&](std::uint32_t a) {
        const double y0 = md->mesh.pos(md->emb.node_vert(cx.arc_node[a][0])).y();
        const double y1 = md->mesh.pos(md->emb.node_vert(cx.arc_node[a][1])).y();
        return std::pair(std::min(y0, y1), std::max(y0, y1));
    };
    std::int32_t mid = -1;
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a)
        if (y_span(a) == std::pair(2.0, 4.0)) mid = cx.arc_length[a];
    REQUIRE(mid >= 1);
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        if (y_span(a) == std::pair(2.0, 4.0)) cx.arc_length[a] = 0;  // the layer's arcs along y
        if (y_span(a) == std::pair(0.0, 6.0)) cx.arc_length[a] -= mid;  // the big block's far edges span it
    }
    CHECK(check_tmesh(cx, {.require_quantization = true}).empty());
    const CriticalEntities ce = critical_entities(cx);
    const auto sep = check_separation(cx, ce);
    bool nodes = false;
    for (const auto& s : sep.violations)
        nodes = nodes || (ce.kind[s.e] == CriticalEntities::Kind::node && ce.kind[s.f] == CriticalEntities::Kind::node);
    CHECK(nodes);
}

TEST_CASE("quantize/deterministic, and the same on a copy") {
    const auto a = plate_model(true), b = plate_model(true);
    (void)quantize(a->cx, {.mode = QuantizeOptions::Mode::hexes, .hexes = 500});
    (void)quantize(b->cx, {.mode = QuantizeOptions::Mode::hexes, .hexes = 500});
    CHECK(a->cx.arc_length == b->cx.arc_length);
    CHECK(hexq_text(*a) == hexq_text(*b));
}

TEST_CASE("quantize/generated T-meshes with features and singular arcs: coarsest and 2000 hexes validate") {
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
        synth::TMeshOptions o;
        o.blocks = 12;
        o.target_tets = 1500;
        o.seed = seed;
        o.features = true;
        o.singular = seed != 2;
        o.domain = seed == 3 ? synth::Domain::L : synth::Domain::box;
        synth::GeneratedTMesh g = synth::generate_tmesh(o);
        Complex& cx = g.model->cx;
        CAPTURE(seed);
        const QuantizeStats c = quantize(cx, {});
        CHECK(check_quantization(cx).empty());
        const std::vector<std::int32_t> coarsest = cx.arc_length;
        // the generator's own random quantization is valid and separating by construction: never coarser
        synth::random_quantization(g.info, cx, seed, 0.3);
        REQUIRE(check_quantization(cx).empty());
        std::int64_t ours = 0, theirs = 0;
        for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) ours += coarsest[a], theirs += cx.arc_length[a];
        CHECK(ours <= theirs);
        const QuantizeStats h = quantize(cx, {.mode = QuantizeOptions::Mode::hexes, .hexes = 2000});
        CHECK(check_quantization(cx).empty());
        CHECK(h.zeros.hexes > 1000);
        CHECK(h.zeros.hexes < 4000);
        MESSAGE(str("seed ", seed, ": coarsest zeros ", c.zeros.blocks, "/", c.zeros.patches, "/", c.zeros.arcs, " hexes ",
                    c.zeros.hexes, " (", c.rounds, " ILPs, ", c.cuts, " cuts); 2000-target ", h.zeros.hexes, " hexes"));
    }
}
