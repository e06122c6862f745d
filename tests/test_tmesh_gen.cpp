// generate_tmesh: the random T-mesh generator (complex structure, exact embedding, determinism, tet
// counts) and random_quantization (validity, separation of flagged coordinates, zeros).
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <map>
#include <string>

#include "check/check_embedding.hpp"
#include "check/check_tmesh.hpp"
#include "check/check_topology.hpp"
#include "core/str.hpp"
#include "synth/tmesh_gen.hpp"

using namespace hexc;
using synth::Domain;
using synth::GeneratedTMesh;
using synth::TMeshOptions;

namespace {

constexpr Domain kDomains[] = {Domain::box, Domain::L, Domain::U, Domain::frame};

std::string rules(const std::vector<Violation>& v) {
    std::string s;
    for (const auto& x : v) s += x.rule + ": " + x.detail + "\n";
    return s;
}

/// Position of node n from the info's coordinate table.
Vec3 node_pos(const synth::TMeshInfo& info, Node n) {
    const auto& c = info.node_coord[n.v];
    return {info.coords[0][c[0]], info.coords[1][c[1]], info.coords[2][c[2]]};
}

/// Unit vector of a direction.
Vec3 dir_vec(Dir d) {
    Vec3 v = Vec3::Zero();
    v[axis(d)] = negative(d) ? -1 : 1;
    return v;
}

/// Patch sides: 4, perpendicular, opposite sides opposite, each side's arcs running along its direction
/// in space (charts are the identity), and the normal dir0 x dir1 pointing out of block 0 through the
/// box face the patch lies on.
void check_patch_geometry(const GeneratedTMesh& g) {
    const Complex& cx = g.model->cx;
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
        const auto& dir = cx.patch_side_dir[p];
        for (int k = 0; k < 4; ++k) {
            REQUIRE(dir[k] != Dir::none);
            CHECK(dir[(k + 2) % 4] == flip(dir[k]));
            CHECK(axis(dir[(k + 1) % 4]) != axis(dir[k]));
            const auto side = cx.patch_side(Patch{p}, k);
            REQUIRE_FALSE(side.empty());
            for (const HalfArc h : side) {
                const Vec3 step = node_pos(g.info, cx.halfarc_to(h)) - node_pos(g.info, cx.halfarc_from(h));
                CHECK(step.normalized().isApprox(dir_vec(dir[k])));
            }
        }
        const Vec3 normal = dir_vec(dir[0]).cross(dir_vec(dir[1]));
        const synth::LeafBox& b0 = g.info.boxes[cx.patch_block[p][0].v];
        const Vec3 on = node_pos(g.info, cx.halfarc_from(cx.patch_arcs[p][0]));
        const int a = normal[0] != 0 ? 0 : normal[1] != 0 ? 1 : 2;
        CHECK(on[a] == (normal[a] > 0 ? b0.max[a] : b0.min[a]));
    }
}

/// Block frames: corners at the box corners (bit k = + side of axis k), edge runs chaining corner to corner
/// along + axis, 6 non-empty sides.
void check_block_frames(const GeneratedTMesh& g) {
    const Complex& cx = g.model->cx;
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) {
        const BlockFrame& f = cx.block_frame[b];
        const synth::LeafBox& box = g.info.boxes[b];
        CHECK(box.block == Block{b});
        for (int c = 0; c < 8; ++c)
            for (int k = 0; k < 3; ++k)
                CHECK(node_pos(g.info, f.corner[c])[k] == ((c >> k) & 1 ? box.max[k] : box.min[k]));
        for (int a = 0; a < 3; ++a) {
            const int lo = a == 0 ? 1 : 0, hi = a == 2 ? 1 : 2;
            for (int bits = 0; bits < 4; ++bits) {
                const int e = block_edge_index(a, bits & 2, bits & 1);
                const int c0 = ((bits & 2) ? 1 << lo : 0) | ((bits & 1) ? 1 << hi : 0);
                const auto& run = f.edge_arcs[e];
                REQUIRE_FALSE(run.empty());
                CHECK(cx.halfarc_from(run.front()) == f.corner[c0]);
                CHECK(cx.halfarc_to(run.back()) == f.corner[c0 | 1 << a]);
                CHECK(f.edge_nodes[e].size() == run.size() - 1);
            }
        }
        for (int s = 0; s < 6; ++s) CHECK_FALSE(f.side_patches[s].empty());
    }
}

/// The embedding, element by element: blocks, node vertices at the node positions, arc paths whose
/// length is the arc's, patch anchors; plus the project's checkers.
void check_embedding_exact(const GeneratedTMesh& g) {
    const Model& md = *g.model;
    const TetMesh& m = md.mesh;
    const Complex& cx = md.cx;
    for (std::uint32_t t = 0; t < m.n_tets(); ++t) {
        const Block b = md.emb.block_of(Tet{t});
        REQUIRE(b.valid());
        Vec3 c = Vec3::Zero();
        for (int i = 0; i < 4; ++i) c += 0.25 * m.pos(m.vert(Tet{t}, i));
        const synth::LeafBox& box = g.info.boxes[b.v];
        CHECK(((box.min.array() < c.array()).all() && (c.array() < box.max.array()).all()));
    }
    for (std::uint32_t n = 0; n < cx.n_nodes(); ++n) {
        const Vert v = md.emb.node_vert(Node{n});
        REQUIRE(v.valid());
        CHECK(m.pos(v) == node_pos(g.info, Node{n}));
    }
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        REQUIRE(md.emb.arc_path(m, Arc{a}, edges, verts));
        CHECK(edges.size() > 0);
        double len = 0;
        for (std::size_t i = 0; i + 1 < verts.size(); ++i) len += (m.pos(verts[i + 1]) - m.pos(verts[i])).norm();
        CHECK(len == doctest::Approx(cx.arc_param_length[a]));
    }
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) CHECK(md.emb.patch_anchor(Patch{p}).valid());
    for (std::uint32_t i = 0; i < 4 * m.n_tets(); ++i)
        CHECK(m.tet_uvw[i] == m.pos(m.tet_vert[i]));
    const auto vt = check_topology(m);
    CHECK_MESSAGE(vt.empty(), rules(vt));
    const auto ve = check_embedding(m, md.emb);
    CHECK_MESSAGE(ve.empty(), rules(ve));
    CHECK(g.info.snapped_verts == 0);  // TetGen puts its Steiner points exactly on our planes
    CHECK(m.listener == &md.emb);       // later mesh operations keep the embedding in sync
}

/// The whole structural check of one generated T-mesh.
void check_generated(const GeneratedTMesh& g, Domain d, std::uint32_t blocks) {
    const Complex& cx = g.model->cx;
    CHECK(cx.n_blocks() == blocks);
    CHECK(g.info.boxes.size() == blocks);
    // Euler characteristic of the complex: 1 for a ball, 0 for the solid torus (frame)
    const std::int64_t chi = std::int64_t{cx.n_nodes()} - cx.n_arcs() + cx.n_patches() - cx.n_blocks();
    CHECK(chi == (d == Domain::frame ? 0 : 1));
    const auto vx = check_tmesh(cx);
    CHECK_MESSAGE(vx.empty(), rules(vx));
    check_patch_geometry(g);
    check_block_frames(g);
    check_embedding_exact(g);
}

/// Quantized position of every coordinate, rebuilt from the arc lengths; fails the test when the arcs
/// disagree (then no per-axis map explains them).
std::array<std::vector<std::int64_t>, 3> quantized_coords(const GeneratedTMesh& g) {
    const Complex& cx = g.model->cx;
    std::array<std::vector<std::int64_t>, 3> q;
    for (int k = 0; k < 3; ++k) q[k].assign(g.info.coords[k].size(), -1);
    for (int k = 0; k < 3; ++k) q[k][0] = 0;
    // per axis, coordinates are chained by the arcs along that axis: propagate until nothing changes,
    // then every arc must agree
    const auto ends = [&](std::uint32_t a) {
        return std::pair{g.info.node_coord[cx.arc_node[a][0].v], g.info.node_coord[cx.arc_node[a][1].v]};
    };
    for (bool changed = true; changed;) {
        changed = false;
        for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
            const auto [c0, c1] = ends(a);
            for (int k = 0; k < 3; ++k) {
                if (c0[k] == c1[k]) continue;
                auto& x0 = q[k][c0[k]];
                auto& x1 = q[k][c1[k]];
                if (x0 >= 0 && x1 < 0) x1 = x0 + cx.arc_length[a], changed = true;
                else if (x1 >= 0 && x0 < 0) x0 = x1 - cx.arc_length[a], changed = true;
            }
        }
    }
    std::uint32_t disagree = 0;
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        const auto [c0, c1] = ends(a);
        for (int k = 0; k < 3; ++k)
            if (c0[k] != c1[k]) disagree += q[k][c1[k]] - q[k][c0[k]] != cx.arc_length[a];
    }
    CHECK(disagree == 0);
    return q;
}

GeneratedTMesh gen(Domain d, std::uint32_t blocks, std::uint32_t tets, std::uint64_t seed, bool features = false,
                    bool singular = false) {
    TMeshOptions o;
    o.domain = d;
    o.blocks = blocks;
    o.target_tets = tets;
    o.seed = seed;
    o.features = features;
    o.singular = singular;
    return synth::generate_tmesh(o);
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace

TEST_CASE("tmesh_gen/cell counts, Euler characteristic, frames and exact embedding on every domain") {
    for (const Domain d : kDomains)
        for (const std::uint64_t seed : {1u, 2u, 3u}) {
            const std::uint32_t blocks = 8 + 11 * static_cast<std::uint32_t>(seed - 1);
            CAPTURE(synth::to_string(d));
            CAPTURE(seed);
            const GeneratedTMesh g = gen(d, blocks, 1000, seed, seed == 2, seed == 3);
            check_generated(g, d, blocks);
        }
}

TEST_CASE("tmesh_gen/the smallest T-meshes: 5 blocks, and the macro cells alone") {
    for (const Domain d : {Domain::box, Domain::L, Domain::U}) {
        CAPTURE(synth::to_string(d));
        check_generated(gen(d, 5, 1000, 9), d, 5);
    }
    const GeneratedTMesh g = gen(Domain::frame, 8, 1000, 9);  // frame: exactly its 8 macro cells
    check_generated(g, Domain::frame, 8);
    CHECK(g.model->cx.n_nodes() == 32);
    CHECK(g.model->cx.n_patches() == 8 * 6 - 8);  // 8 shared walls around the ring
}

TEST_CASE("tmesh_gen/same seed, byte-identical output; other seed, other output") {
    const GeneratedTMesh a = gen(Domain::L, 40, 3000, 17, true, true);
    const GeneratedTMesh b = gen(Domain::L, 40, 3000, 17, true, true);
    const Model& x = *a.model;
    const Model& y = *b.model;
    CHECK(same_bytes(x.mesh.vert_pos, y.mesh.vert_pos));
    CHECK(same_bytes(x.mesh.tet_vert, y.mesh.tet_vert));
    CHECK(same_bytes(x.mesh.tet_edge, y.mesh.tet_edge));
    CHECK(same_bytes(x.mesh.tet_uvw, y.mesh.tet_uvw));
    CHECK(same_bytes(x.cx.node_flags, y.cx.node_flags));
    CHECK(same_bytes(x.cx.arc_node, y.cx.arc_node));
    CHECK(same_bytes(x.cx.arc_flags, y.cx.arc_flags));
    CHECK(same_bytes(x.cx.arc_param_length, y.cx.arc_param_length));
    CHECK(same_bytes(x.cx.patch_block, y.cx.patch_block));
    CHECK(same_bytes(x.cx.patch_side_begin, y.cx.patch_side_begin));
    CHECK(same_bytes(x.cx.patch_side_dir, y.cx.patch_side_dir));
    CHECK(same_bytes(x.cx.patch_flags, y.cx.patch_flags));
    CHECK(same_bytes(x.cx.block_flags, y.cx.block_flags));
    REQUIRE(x.cx.n_patches() == y.cx.n_patches());
    for (std::uint32_t p = 0; p < x.cx.n_patches(); ++p) CHECK(same_bytes(x.cx.patch_arcs[p], y.cx.patch_arcs[p]));
    REQUIRE(x.cx.n_blocks() == y.cx.n_blocks());
    for (std::uint32_t bl = 0; bl < x.cx.n_blocks(); ++bl) {
        CHECK(same_bytes(x.cx.block_patches[bl], y.cx.block_patches[bl]));
        const BlockFrame& f = x.cx.block_frame[bl];
        const BlockFrame& h = y.cx.block_frame[bl];
        CHECK(f.corner == h.corner);
        for (int e = 0; e < 12; ++e) CHECK((same_bytes(f.edge_arcs[e], h.edge_arcs[e]) && same_bytes(f.edge_nodes[e], h.edge_nodes[e])));
        for (int s = 0; s < 6; ++s)
            CHECK((same_bytes(f.side_patches[s], h.side_patches[s]) && same_bytes(f.side_arcs[s], h.side_arcs[s]) &&
                   same_bytes(f.side_nodes[s], h.side_nodes[s])));
    }
    CHECK(same_bytes(x.emb.tags().tet, y.emb.tags().tet));
    CHECK(same_bytes(x.emb.tags().hf, y.emb.tags().hf));
    CHECK(same_bytes(x.emb.tags().edge, y.emb.tags().edge));
    CHECK(same_bytes(x.emb.tags().vert, y.emb.tags().vert));
    CHECK(same_bytes(x.feature_verts, y.feature_verts));
    CHECK(same_bytes(x.feature_edges, y.feature_edges));
    CHECK(same_bytes(x.feature_faces, y.feature_faces));
    CHECK(a.info.switches == b.info.switches);
    // another seed: other boxes (the same options otherwise)
    const GeneratedTMesh c = gen(Domain::L, 40, 3000, 18, true, true);
    CHECK_FALSE(same_bytes(x.mesh.vert_pos, c.model->mesh.vert_pos));
    // features do not change the geometry: they draw from their own stream
    const GeneratedTMesh plain = gen(Domain::L, 40, 3000, 17);
    CHECK(same_bytes(x.mesh.vert_pos, plain.model->mesh.vert_pos));
    CHECK(same_bytes(x.cx.arc_node, plain.model->cx.arc_node));
}

TEST_CASE("tmesh_gen/random quantization: valid, separating, with and without zeros") {
    for (const Domain d : kDomains) {
        CAPTURE(synth::to_string(d));
        GeneratedTMesh g = gen(d, 60, 1000, 5, true, true);
        Complex& cx = g.model->cx;
        for (const std::uint64_t qseed : {1u, 2u, 3u}) {
            CAPTURE(qseed);
            synth::random_quantization(g.info, cx, qseed, 0.4);
            std::uint32_t zeros = 0;
            for (const std::int32_t l : cx.arc_length) zeros += l == 0;
            CHECK(zeros > 0);
            for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
                for (int k = 0; k < 2; ++k) CHECK(cx.patch_side_length(Patch{p}, k) == cx.patch_side_length(Patch{p}, k + 2));
            const auto vq = check_tmesh(cx, {.require_quantization = true});
            CHECK_MESSAGE(vq.empty(), rules(vq));
            // one per-axis map explains every arc, and flagged coordinates keep distinct values
            const auto q = quantized_coords(g);
            for (int k = 0; k < 3; ++k) {
                std::map<std::int64_t, std::size_t> flagged;
                for (std::size_t i = 0; i < q[k].size(); ++i) {
                    REQUIRE(q[k][i] >= 0);
                    if (i > 0) CHECK(q[k][i] >= q[k][i - 1]);
                    if (!g.info.coord_flags[k][i]) continue;
                    CHECK_MESSAGE(flagged.count(q[k][i]) == 0,
                                  str("axis ", k, ": flagged coordinates ", flagged[q[k][i]], " and ", i, " meet"));
                    flagged[q[k][i]] = i;
                }
            }
            for (std::uint32_t a = 0; a < cx.n_arcs(); ++a)
                if (cx.arc_flags[a] & flag_singular) CHECK(cx.arc_length[a] >= 1);
            // zero-free variant
            synth::random_quantization(g.info, cx, qseed, 0.0);
            CHECK(*std::min_element(cx.arc_length.begin(), cx.arc_length.end()) >= 1);
            const auto vz = check_tmesh(cx, {.after_collapse = true});
            CHECK_MESSAGE(vz.empty(), rules(vz));
        }
    }
}

TEST_CASE("tmesh_gen/features and singular arcs follow the App. B conventions") {
    for (const Domain d : kDomains) {
        CAPTURE(synth::to_string(d));
        const GeneratedTMesh g = gen(d, 30, 1000, 21, true, true);
        const Model& md = *g.model;
        const Complex& cx = md.cx;
        std::uint32_t n_feature_patches = 0, n_singular = 0;
        for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
            if (cx.patch_flags[p] & flag_feature) {
                ++n_feature_patches;
                CHECK_FALSE(cx.is_boundary(Patch{p}));
            }
        CHECK(n_feature_patches > 0);
        // feature curves end (and turn) at feature nodes
        std::vector<std::vector<int>> axes(cx.n_nodes());
        for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
            if (cx.arc_flags[a] & flag_singular) {
                ++n_singular;
                CHECK((cx.arc_flags[a] & (flag_boundary | flag_feature)) == 0);
            }
            if (!(cx.arc_flags[a] & flag_feature)) continue;
            const Vec3 s = node_pos(g.info, cx.arc_node[a][1]) - node_pos(g.info, cx.arc_node[a][0]);
            const int ax = s[0] != 0 ? 0 : s[1] != 0 ? 1 : 2;
            for (const Node n : cx.arc_node[a]) axes[n.v].push_back(ax);
        }
        CHECK(n_singular > 0);
        for (std::uint32_t n = 0; n < cx.n_nodes(); ++n)
            if (!axes[n].empty() && !(axes[n].size() == 2 && axes[n][0] == axes[n][1])) CHECK((cx.node_flags[n] & flag_feature) != 0);
        // the Model's feature lists are exactly the images of the feature cells
        std::size_t n_feature_nodes = 0, n_feature_edges = 0, n_feature_faces = 0;
        for (std::uint32_t n = 0; n < cx.n_nodes(); ++n) n_feature_nodes += (cx.node_flags[n] & flag_feature) != 0;
        for (std::uint32_t e = 0; e < md.mesh.n_edges(); ++e) {
            const Arc a = md.emb.arc_of(Edge{e});
            n_feature_edges += a.valid() && (cx.arc_flags[a.v] & flag_feature);
        }
        for (std::uint32_t h = 0; h < 4 * md.mesh.n_tets(); ++h) {
            const HalfPatch hp = md.emb.halfpatch_of(HalfFace{h});
            n_feature_faces += hp.valid() && hp.side() == 0 && (cx.patch_flags[hp.patch().v] & flag_feature);
        }
        CHECK(md.feature_verts.size() == n_feature_nodes);
        CHECK(md.feature_edges.size() == n_feature_edges);
        CHECK(md.feature_faces.size() == n_feature_faces);
        for (const Vert v : md.feature_verts) CHECK((cx.node_flags[md.emb.node_of(v).v] & flag_feature) != 0);
        for (const Edge e : md.feature_edges) CHECK((cx.arc_flags[md.emb.arc_of(e).v] & flag_feature) != 0);
        for (const HalfFace h : md.feature_faces) CHECK((cx.patch_flags[md.emb.patch_of(h).v] & flag_feature) != 0);
    }
    const GeneratedTMesh plain = gen(Domain::box, 30, 1000, 21);
    for (const std::uint8_t f : plain.model->cx.patch_flags) CHECK((f & (flag_feature | flag_singular)) == 0);
    for (const std::uint8_t f : plain.model->cx.arc_flags) CHECK((f & (flag_feature | flag_singular)) == 0);
    CHECK(plain.model->feature_verts.empty());
    CHECK(plain.model->feature_faces.empty());
}

TEST_CASE("tmesh_gen/tet counts near the target") {
    struct Case {
        Domain d;
        std::uint32_t blocks, tets;
    };
    const Case cases[] = {{Domain::box, 8, 1000},    {Domain::L, 8, 1000},     {Domain::U, 8, 1000},
                          {Domain::frame, 8, 1000},  {Domain::box, 20, 10000}, {Domain::frame, 20, 10000},
                          {Domain::L, 50, 10000},    {Domain::box, 8, 100000}};
    for (const Case& c : cases) {
        const auto t0 = std::chrono::steady_clock::now();
        const GeneratedTMesh g = gen(c.d, c.blocks, c.tets, 3);
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double ratio = static_cast<double>(g.model->mesh.n_tets()) / c.tets;
        MESSAGE(str(synth::to_string(c.d), " blocks ", c.blocks, " target ", c.tets, ": ", g.model->mesh.n_tets(),
                    " tets (x", ratio, ") in ", secs, " s, ", g.info.tetgen_runs, " TetGen runs, ", g.info.switches));
        CHECK(ratio > 1 / 1.5);
        CHECK(ratio < 1.5);
        CHECK(g.model->cx.n_blocks() == c.blocks);
    }
}

TEST_CASE("tmesh_gen/2000 blocks") {
    const auto t0 = std::chrono::steady_clock::now();
    const GeneratedTMesh g = gen(Domain::frame, 2000, 1000, 4, true, true);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Complex& cx = g.model->cx;
    MESSAGE(str("frame, 2000 blocks: ", cx.n_nodes(), " nodes ", cx.n_arcs(), " arcs ", cx.n_patches(), " patches, ",
                g.model->mesh.n_tets(), " tets in ", secs, " s"));
    CHECK(cx.n_blocks() == 2000);
    CHECK(std::int64_t{cx.n_nodes()} - cx.n_arcs() + cx.n_patches() - cx.n_blocks() == 0);
    const auto vx = check_tmesh(cx);
    CHECK_MESSAGE(vx.empty(), rules(vx));
    const auto ve = check_embedding(g.model->mesh, g.model->emb);
    CHECK_MESSAGE(ve.empty(), rules(ve));
}

TEST_CASE("tmesh_gen/bad options are rejected") {
    TMeshOptions o;
    o.domain = Domain::frame;
    o.blocks = 7;  // fewer than the 8 macro cells
    CHECK_THROWS_AS((void)synth::generate_tmesh(o), std::invalid_argument);
    o.blocks = 8;
    o.target_tets = 0;
    CHECK_THROWS_AS((void)synth::generate_tmesh(o), std::invalid_argument);
}
