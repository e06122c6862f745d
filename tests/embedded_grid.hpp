#pragma once
/// Test fixture: an embedded cell complex on a structured Kuhn grid, derived from a coarse cell → block
/// labelling and a coarse wall face → patch labelling. It is deliberately independent of engine/build and
/// engine/synth so it can test the checker that validates them.
///
/// The fine grid has s × s × s cubes per coarse cell, 6 tets per cube (Kuhn split along the main diagonal),
/// integer coordinates, identity charts. Walls are the coarse faces between cells of different blocks and
/// on the boundary; a patch is the set of wall faces with one patch label (default: one per coarse face);
/// arc edges are the edges where patches of different labels meet; nodes are the vertices with other than
/// two arc edges, plus one vertex on each node-less loop. Blocks need not be cuboids: the checker's rules
/// about manifoldness can be exercised with shells and split blocks.
#include <algorithm>
#include <array>
#include <functional>
#include <map>
#include <memory>
#include <vector>

#include "check/check_embedding.hpp"
#include "check/check_topology.hpp"
#include "complex/model.hpp"

namespace hexc::fixtures {

struct GridSpec {
    int gx = 1, gy = 1, gz = 1;  ///< coarse cells per axis
    int s = 2;                   ///< fine cubes per coarse cell and axis
    std::function<std::uint32_t(int, int, int)> block_of_cell = [](int, int, int) { return 0u; };
    /// Label of the wall coarse face with normal `axis` at coarse corner (i, j, k); equal labels = one patch.
    /// Default: every coarse face its own patch.
    std::function<std::int64_t(int axis, int i, int j, int k)> patch_label;
};

inline std::unique_ptr<Model> grid_model(const GridSpec& g) {
    const int nx = g.gx * g.s, ny = g.gy * g.s, nz = g.gz * g.s;
    auto vid = [&](int i, int j, int k) { return static_cast<std::uint32_t>((k * (ny + 1) + j) * (nx + 1) + i); };
    std::vector<Vec3> pos;
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i) pos.emplace_back(double(i), double(j), double(k));
    std::vector<std::array<std::uint32_t, 4>> tets;
    std::vector<std::uint32_t> tet_cell_block;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                auto c = [&](int a, int b, int d) { return vid(i + a, j + b, k + d); };
                const std::uint32_t v000 = c(0, 0, 0), v111 = c(1, 1, 1);
                const std::array<std::array<std::uint32_t, 2>, 6> mid{{{c(1, 0, 0), c(1, 1, 0)},
                                                                      {c(1, 1, 0), c(0, 1, 0)},
                                                                      {c(0, 1, 0), c(0, 1, 1)},
                                                                      {c(0, 1, 1), c(0, 0, 1)},
                                                                      {c(0, 0, 1), c(1, 0, 1)},
                                                                      {c(1, 0, 1), c(1, 0, 0)}}};
                for (const auto& q : mid) {
                    tets.push_back({v000, q[0], q[1], v111});
                    tet_cell_block.push_back(g.block_of_cell(i / g.s, j / g.s, k / g.s));
                }
            }
    auto model = make_model(TetMesh::from_arrays(pos, tets, {}, OrientationPolicy::fix));
    TetMesh& m = model->mesh;
    Complex& cx = model->cx;
    std::uint32_t n_blocks = 0;
    for (const std::uint32_t b : tet_cell_block) n_blocks = std::max(n_blocks, b + 1);
    for (std::uint32_t b = 0; b < n_blocks; ++b) cx.add_block();

    // patches: wall faces grouped by label (default: the coarse face), numbered in first-seen order
    auto coarse = [&](double x) { return static_cast<int>(x) / g.s; };
    std::map<std::int64_t, std::uint32_t> patch_of_label;
    std::vector<std::pair<HalfFace, std::uint32_t>> side0;  // (half-face of block 0's side, patch)
    for (std::uint32_t t = 0; t < m.n_tets(); ++t)
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(Tet{t}, lf), o = m.opp(h);
            const std::uint32_t bt = tet_cell_block[t], bo = o.valid() ? tet_cell_block[tet_of(o).v] : NONE;
            if (bt == bo) continue;
            const auto vs = m.hf_verts(h);
            int axis = -1;
            for (int a = 0; a < 3; ++a)
                if (m.pos(vs[0])[a] == m.pos(vs[1])[a] && m.pos(vs[0])[a] == m.pos(vs[2])[a]) axis = a;
            const Vec3 cen = (m.pos(vs[0]) + m.pos(vs[1]) + m.pos(vs[2])) / 3.0;
            std::array<int, 3> ci{coarse(cen[0]), coarse(cen[1]), coarse(cen[2])};
            ci[axis] = static_cast<int>(cen[axis]) / g.s;  // the plane's coarse index
            const std::int64_t label = g.patch_label ? g.patch_label(axis, ci[0], ci[1], ci[2])
                                                     : ((std::int64_t{axis} * 1000 + ci[0]) * 1000 + ci[1]) * 1000 + ci[2];
            // block 0 is the block on the lower side of the plane when there is one
            const Tet lower_tet = [&] {
                const Vec3 tc = (m.pos(m.vert(Tet{t}, 0)) + m.pos(m.vert(Tet{t}, 1)) + m.pos(m.vert(Tet{t}, 2)) +
                                 m.pos(m.vert(Tet{t}, 3))) / 4.0;
                return tc[axis] < cen[axis] ? Tet{t} : (o.valid() ? tet_of(o) : Tet{t});
            }();
            if (lower_tet != Tet{t}) continue;  // visit each face from its block-0 side
            auto [it, fresh] = patch_of_label.emplace(label, cx.n_patches());
            if (fresh) {
                const std::uint32_t other = tet_cell_block[t] == bt && o.valid() ? bo : NONE;
                cx.add_patch({}, Block{bt}, Block{other}, 0);
            }
            side0.emplace_back(h, it->second);
        }
    for (const auto& [h, p] : side0) model->emb.set_halfpatch(m, h, HalfPatch(Patch{p}, 0));
    for (std::uint32_t t = 0; t < m.n_tets(); ++t) model->emb.set_block(Tet{t}, Block{tet_cell_block[t]});

    // arc edges: where faces of different patches meet
    const auto& tg = model->emb.tags();
    std::vector<bool> arc_edge(m.n_edges(), false);
    std::vector<RingTet> ring;
    for (std::uint32_t e = 0; e < m.n_edges(); ++e) {
        m.edge_ring(Edge{e}, ring);
        std::vector<std::uint32_t> ps;
        for (const RingTet& r : ring)
            for (const int lf : {int(r.lc), int(r.ld)})
                if (tg.hf[4 * r.t.v + lf] != NONE) ps.push_back(tg.hf[4 * r.t.v + lf] >> 1);
        std::sort(ps.begin(), ps.end());
        ps.erase(std::unique(ps.begin(), ps.end()), ps.end());
        arc_edge[e] = ps.size() >= 2;
    }
    std::vector<std::vector<Edge>> at(m.n_verts());
    for (std::uint32_t e = 0; e < m.n_edges(); ++e)
        if (arc_edge[e])
            for (int i = 0; i < 2; ++i) at[m.edge_v(Edge{e}, i).v].push_back(Edge{e});
    std::vector<std::uint32_t> node_of(m.n_verts(), NONE);
    auto make_node = [&](std::uint32_t v) {
        node_of[v] = cx.n_nodes();
        cx.add_node();
        model->emb.set_node(Vert{v}, Node{node_of[v]});
    };
    for (std::uint32_t v = 0; v < m.n_verts(); ++v)
        if (!at[v].empty() && at[v].size() != 2) make_node(v);
    // arcs: chains between nodes; node-less loops get a node at their smallest vertex
    std::vector<bool> used(m.n_edges(), false);
    std::vector<std::pair<Edge, Edge>> ends;
    auto walk = [&](std::uint32_t v0, Edge e0) {
        const Arc a = cx.add_arc(Node{node_of[v0]}, Node{});
        Vert cur{v0};
        Edge e = e0;
        for (;;) {
            used[e.v] = true;
            model->emb.set_arc(e, a);
            cur = m.edge_v(e, 0) == cur ? m.edge_v(e, 1) : m.edge_v(e, 0);
            if (node_of[cur.v] != NONE) break;
            e = at[cur.v][0] == e ? at[cur.v][1] : at[cur.v][0];
        }
        cx.arc_node[a.v][1] = Node{node_of[cur.v]};
        ends.emplace_back(e0, e);
    };
    for (std::uint32_t v = 0; v < m.n_verts(); ++v)
        for (std::size_t i = 0; node_of[v] != NONE && i < at[v].size(); ++i)
            if (!used[at[v][i].v]) walk(v, at[v][i]);
    for (std::uint32_t v = 0; v < m.n_verts(); ++v)
        if (!at[v].empty() && !used[at[v][0].v]) {
            make_node(v);
            walk(v, at[v][0]);
        }
    for (const HalfPatch hp : [&] {
             std::vector<HalfPatch> all;
             for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
                 for (int s = 0; s < 2; ++s) all.emplace_back(Patch{p}, s);
             return all;
         }())
        if (cx.halfpatch_block(hp).valid()) cx.block_patches[cx.halfpatch_block(hp).v].push_back(hp);
    model->emb.fit_cells();
    model->emb.rebuild(m);
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) model->emb.set_arc_ends(Arc{a}, ends[a].first, ends[a].second);

    // patch cycles: the arcs bounding each patch's side-0 half-faces, with the direction the faces give
    std::vector<Edge> es;
    std::vector<Vert> vs;
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
        std::vector<HalfFace> hfs;
        model->emb.patch_halffaces(m, Patch{p}, hfs);
        std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;  // (from vertex, to vertex) on arcs
        for (const HalfFace h : hfs) {
            const auto fv = m.hf_verts(h);
            for (int k = 0; k < 3; ++k) directed[{fv[k].v, fv[(k + 1) % 3].v}] += 1;
        }
        std::vector<HalfArc> cycle;
        for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
            model->emb.arc_path(m, Arc{a}, es, vs);
            if (directed.count({vs[0].v, vs[1].v})) cycle.emplace_back(Arc{a}, false);
            if (directed.count({vs[1].v, vs[0].v})) cycle.emplace_back(Arc{a}, true);
        }
        // chain the halfarcs head to tail where possible (deterministic; separate loops are concatenated)
        std::vector<HalfArc> chained;
        std::vector<bool> taken(cycle.size(), false);
        for (std::size_t start = 0; start < cycle.size(); ++start) {
            if (taken[start]) continue;
            taken[start] = true;
            chained.push_back(cycle[start]);
            for (bool grew = true; grew;) {
                grew = false;
                for (std::size_t i = 0; i < cycle.size(); ++i)
                    if (!taken[i] && cx.halfarc_from(cycle[i]) == cx.halfarc_to(chained.back())) {
                        taken[i] = true;
                        chained.push_back(cycle[i]);
                        grew = true;
                        break;
                    }
            }
        }
        cx.patch_arcs[p] = std::move(chained);
    }
    cx.rebuild_incidence();
    return model;
}

/// The first violation of check_topology, else of check_embedding ("" when the model is valid).
inline std::string violations(const Model& md) {
    auto v = check_topology(md.mesh);
    if (v.empty()) v = check_embedding(md.mesh, md.emb);
    return first_violation(v);
}

/// 2 x 2 x 2 coarse cells, one block each, the mesh listening to the embedding: the centre node has 6
/// arcs and 12 patches around it.
inline std::unique_ptr<Model> octants(int s = 2) {
    GridSpec g;
    g.gx = g.gy = g.gz = 2;
    g.s = s;
    g.block_of_cell = [](int i, int j, int k) { return static_cast<std::uint32_t>(i + 2 * j + 4 * k); };
    auto md = grid_model(g);
    md->mesh.listener = &md->emb;
    return md;
}

}  // namespace hexc::fixtures
