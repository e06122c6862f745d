#include "check/check_embedding.hpp"

#include <algorithm>
#include <utility>

#include "check/report.hpp"
#include "core/str.hpp"

namespace hexc {

namespace {

using local::edge_of;
using local::face_edge;
using local::face_vert;

using check_detail::Reporter;

/// Everything the rules share: the mesh, the embedding, the complex, and recounted incidences.
struct Ctx {
    const TetMesh& m;
    const Embedding& emb;
    const Complex& cx;
    const TagChannels& tg;
    Reporter& rep;
};

bool alive_face_once(const TetMesh& m, HalfFace h) {
    const HalfFace o = m.opp(h);
    return !o.valid() || h < o;
}

// ---- sizes, ranges, pairing -------------------------------------------------------------------------

bool check_sizes(Ctx& c) {
    const auto& m = c.m;
    if (c.tg.tet.size() < m.tet_capacity() || c.tg.hf.size() < 4 * std::size_t{m.tet_capacity()} ||
        c.tg.edge.size() < m.edge_capacity() || c.tg.vert.size() < m.vert_capacity() ||
        c.emb.vert_arc_edges.size() < m.vert_capacity() || c.emb.vert_patch_faces.size() < m.vert_capacity() ||
        c.emb.edge_patch_faces.size() < m.edge_capacity())
        return c.rep("emb.size", "tag channels or counters are smaller than the mesh");
    return false;
}

bool check_complex_ranges(Ctx& c) {
    const auto& cx = c.cx;
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a)
        for (const Node n : cx.arc_node[a])
            if (cx.alive(Arc{a}) && (!n.valid() || n.v >= cx.n_nodes()))
                if (c.rep("emb.range", "arc ", a, ": end node ", n.v, " does not exist (node-less arcs are not supported)"))
                    return true;
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
        if (!cx.alive(Patch{p})) continue;
        for (const HalfArc h : cx.patch_arcs[p])
            if (h.arc().v >= cx.n_arcs())
                if (c.rep("emb.range", "patch ", p, ": halfarc ", h.v, " names no arc")) return true;
        for (const Block b : cx.patch_block[p])
            if (b.valid() && b.v >= cx.n_blocks())
                if (c.rep("emb.range", "patch ", p, ": block ", b.v, " does not exist")) return true;
    }
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b)
        for (const HalfPatch h : cx.block_patches[b])
            if (h.patch().v >= cx.n_patches())
                if (c.rep("emb.range", "block ", b, ": halfpatch ", h.v, " names no patch")) return true;
    return false;
}

bool check_tag_ranges(Ctx& c) {
    const auto& m = c.m;
    const auto& cx = c.cx;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        if (!m.alive(Tet{t})) continue;
        const std::uint32_t b = c.tg.tet[t];
        if (b != NONE && b >= cx.n_blocks())
            if (c.rep("emb.range", "tet ", t, ": block ", b, " does not exist")) return true;
        if (b != NONE && b < cx.n_blocks() && !cx.alive(Block{b}))
            if (c.rep("emb.dead", "tet ", t, " is in the deleted block ", b)) return true;
        for (int lf = 0; lf < 4; ++lf) {
            const std::uint32_t hp = c.tg.hf[4 * t + lf];
            if (hp != NONE && (hp >> 1) >= cx.n_patches())
                if (c.rep("emb.range", "half-face ", 4 * t + lf, ": patch ", hp >> 1, " does not exist")) return true;
            if (hp != NONE && (hp >> 1) < cx.n_patches() && !cx.alive(Patch{hp >> 1}))
                if (c.rep("emb.dead", "half-face ", 4 * t + lf, " is in the deleted patch ", hp >> 1)) return true;
        }
    }
    for (std::uint32_t e = 0; e < m.edge_capacity(); ++e) {
        if (!m.alive(Edge{e}) || c.tg.edge[e] == NONE) continue;
        if (c.tg.edge[e] >= cx.n_arcs()) {
            if (c.rep("emb.range", "edge ", e, ": arc ", c.tg.edge[e], " does not exist")) return true;
        } else if (!cx.alive(Arc{c.tg.edge[e]}) && c.rep("emb.dead", "edge ", e, " is in the deleted arc ", c.tg.edge[e])) {
            return true;
        }
    }
    for (std::uint32_t v = 0; v < m.vert_capacity(); ++v) {
        if (!m.alive(Vert{v}) || c.tg.vert[v] == NONE) continue;
        if (c.tg.vert[v] >= cx.n_nodes()) {
            if (c.rep("emb.range", "vertex ", v, ": node ", c.tg.vert[v], " does not exist")) return true;
        } else if (!cx.alive(Node{c.tg.vert[v]}) && c.rep("emb.dead", "vertex ", v, " is the deleted node ", c.tg.vert[v])) {
            return true;
        }
    }
    return false;
}

bool check_pairs_and_surjectivity(Ctx& c) {
    const auto& m = c.m;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        if (!m.alive(Tet{t})) continue;
        if (c.tg.tet[t] == NONE && c.rep("surj.tet", "tet ", t, " is in no block")) return true;
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(Tet{t}, lf), o = m.opp(h);
            const std::uint32_t hp = c.tg.hf[h.v];
            if (!o.valid()) {
                if (hp == NONE) {
                    if (c.rep("surj.boundary", "boundary half-face ", h.v, " (tet ", t, ") is in no patch")) return true;
                    continue;
                }
                const Patch p{hp >> 1};
                if ((hp & 1u) != 0 || c.cx.patch_block[p.v][1].valid())
                    if (c.rep("surj.boundary", "boundary half-face ", h.v, " is halfpatch ", hp, " of patch ", p.v,
                              ", but a boundary patch must face the outside with side 1 (patch_block {b, none})"))
                        return true;
                continue;
            }
            const std::uint32_t ho = c.tg.hf[o.v];
            const bool ok = (hp == NONE && ho == NONE) || (hp != NONE && ho != NONE && (hp ^ 1u) == ho);
            if (!ok && alive_face_once(m, h))
                if (c.rep("emb.pair", "half-faces ", h.v, " and ", o.v, " carry halfpatches ",
                          hp == NONE ? -1 : std::int64_t{hp}, " and ", ho == NONE ? -1 : std::int64_t{ho}))
                    return true;
            if (hp == NONE && ho == NONE && c.tg.tet[t] != c.tg.tet[tet_of(o).v] && alive_face_once(m, h))
                if (c.rep("inj.face", "face of half-face ", h.v, " is in no patch but separates blocks ", c.tg.tet[t],
                          " and ", c.tg.tet[tet_of(o).v]))
                    return true;
        }
    }
    return false;
}

bool check_patch_sides(Ctx& c) {
    const auto& m = c.m;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        if (!m.alive(Tet{t})) continue;
        for (int lf = 0; lf < 4; ++lf) {
            const std::uint32_t hp = c.tg.hf[4 * t + lf];
            if (hp == NONE) continue;
            const Block want = c.cx.patch_block[hp >> 1][hp & 1u];
            if (want.v != c.tg.tet[t])
                if (c.rep("patch.side", "half-face ", 4 * t + lf, " is halfpatch ", hp, " of patch ", hp >> 1,
                          ", which faces block ", want.valid() ? std::int64_t{want.v} : -1, ", but its tet ", t,
                          " is in block ", c.tg.tet[t]))
                    return true;
        }
    }
    return false;
}

// ---- counters and injectivity at edges and vertices ---------------------------------------------------

/// Recounts the incidence counters and checks the injectivity rules at edges and vertices.
bool check_counters_and_injectivity(Ctx& c) {
    const auto& m = c.m;
    std::vector<std::uint32_t> va(m.vert_capacity(), 0), vp(m.vert_capacity(), 0), ep(m.edge_capacity(), 0);
    std::vector<std::uint32_t> v_arc(m.vert_capacity(), NONE), v_patch(m.vert_capacity(), NONE);
    std::vector<std::uint32_t> e_patch(m.edge_capacity(), NONE);
    std::vector<bool> v_multi_arc(m.vert_capacity(), false), v_multi_patch(m.vert_capacity(), false),
        e_multi_patch(m.edge_capacity(), false);
    for (std::uint32_t e = 0; e < m.edge_capacity(); ++e) {
        const std::uint32_t a = c.tg.edge[e];
        if (!m.alive(Edge{e}) || a == NONE) continue;
        for (int i = 0; i < 2; ++i) {
            const Vert v = m.edge_v(Edge{e}, i);
            ++va[v.v];
            if (v_arc[v.v] == NONE) v_arc[v.v] = a;
            else if (v_arc[v.v] != a) v_multi_arc[v.v] = true;
        }
    }
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        if (!m.alive(Tet{t})) continue;
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(Tet{t}, lf);
            const std::uint32_t hp = c.tg.hf[h.v];
            if (hp == NONE || !alive_face_once(m, h)) continue;
            const std::uint32_t p = hp >> 1;
            for (const auto k : face_vert[lf]) {
                const Vert v = m.vert(Tet{t}, k);
                ++vp[v.v];
                if (v_patch[v.v] == NONE) v_patch[v.v] = p;
                else if (v_patch[v.v] != p) v_multi_patch[v.v] = true;
            }
            for (const auto k : face_edge[lf]) {
                const Edge e = m.edge(Tet{t}, k);
                ++ep[e.v];
                if (e_patch[e.v] == NONE) e_patch[e.v] = p;
                else if (e_patch[e.v] != p) e_multi_patch[e.v] = true;
            }
        }
    }
    for (std::uint32_t v = 0; v < m.vert_capacity(); ++v) {
        if (!m.alive(Vert{v})) continue;
        if (va[v] != c.emb.vert_arc_edges[v] || vp[v] != c.emb.vert_patch_faces[v])
            if (c.rep("emb.counter", "vertex ", v, ": counters say ", c.emb.vert_arc_edges[v], " arc edges, ",
                      c.emb.vert_patch_faces[v], " patch faces; recount ", va[v], ", ", vp[v]))
                return true;
        if (c.tg.vert[v] != NONE) continue;
        if (va[v] > 0 && (v_multi_arc[v] || va[v] != 2))
            if (c.rep("inj.vertex", "vertex ", v, " is in no node but has ", va[v], " arc edges",
                      v_multi_arc[v] ? " of different arcs" : ""))
                return true;
        if (va[v] == 0 && v_multi_patch[v])
            if (c.rep("inj.vertex", "vertex ", v, " is on no arc but on two patches (", v_patch[v], " and another)"))
                return true;
    }
    for (std::uint32_t e = 0; e < m.edge_capacity(); ++e) {
        if (!m.alive(Edge{e})) continue;
        if (ep[e] != c.emb.edge_patch_faces[e])
            if (c.rep("emb.counter", "edge ", e, ": counter says ", c.emb.edge_patch_faces[e], " patch faces; recount ",
                      ep[e]))
                return true;
        if (c.tg.edge[e] == NONE && ep[e] > 0 && (e_multi_patch[e] || ep[e] != 2))
            if (c.rep("inj.edge", "edge ", e, " is in no arc but in ", ep[e], " patch faces",
                      e_multi_patch[e] ? " of different patches" : ""))
                return true;
    }
    return false;
}

// ---- nodes and arcs --------------------------------------------------------------------------------

bool check_nodes(Ctx& c) {
    const auto& m = c.m;
    const auto& cx = c.cx;
    std::vector<std::uint32_t> count(cx.n_nodes(), 0);
    for (std::uint32_t v = 0; v < m.vert_capacity(); ++v)
        if (m.alive(Vert{v}) && c.tg.vert[v] != NONE && c.tg.vert[v] < cx.n_nodes()) ++count[c.tg.vert[v]];
    // arc ends per node, loops twice
    std::vector<std::uint32_t> ends(cx.n_nodes(), 0);
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a)
        for (const Node n : cx.arc_node[a])
            if (cx.alive(Arc{a})) ++ends[n.v];
    for (std::uint32_t n = 0; n < cx.n_nodes(); ++n) {
        if (!cx.alive(Node{n})) continue;
        const Vert v = c.emb.node_vert(Node{n});
        if (count[n] != 1)
            if (c.rep("node.image", "node ", n, " is embedded at ", count[n], " vertices")) return true;
        if (!v.valid() || !m.alive(v) || c.tg.vert[v.v] != n) {
            if (c.rep("emb.anchor", "node ", n, ": node_vert ", v.valid() ? std::int64_t{v.v} : -1,
                      " is not a live vertex of the node"))
                return true;
            continue;
        }
        if (c.emb.vert_arc_edges[v.v] != ends[n])
            if (c.rep("node.image", "node ", n, " (vertex ", v.v, ") has ", c.emb.vert_arc_edges[v.v],
                      " arc edges, but ", ends[n], " arc ends in the complex"))
                return true;
    }
    return false;
}

bool check_arcs(Ctx& c) {
    const auto& m = c.m;
    const auto& cx = c.cx;
    std::vector<std::uint32_t> count(cx.n_arcs(), 0);
    for (std::uint32_t e = 0; e < m.edge_capacity(); ++e)
        if (m.alive(Edge{e}) && c.tg.edge[e] != NONE && c.tg.edge[e] < cx.n_arcs()) ++count[c.tg.edge[e]];
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        if (!cx.alive(Arc{a})) continue;
        const Edge f = c.emb.arc_first(Arc{a}), l = c.emb.arc_last(Arc{a});
        if (!f.valid() || !l.valid() || !m.alive(f) || !m.alive(l) || c.tg.edge[f.v] != a || c.tg.edge[l.v] != a) {
            if (c.rep("emb.anchor", "arc ", a, ": first/last edge ", f.valid() ? std::int64_t{f.v} : -1, "/",
                      l.valid() ? std::int64_t{l.v} : -1, " are not live edges of the arc"))
                return true;
            continue;
        }
        if (!c.emb.arc_path(m, Arc{a}, edges, verts)) {
            if (c.rep("arc.path", "arc ", a, ": the walk from node ", cx.arc_node[a][0].v, " breaks after ", edges.size(),
                      " edges at vertex ", verts.empty() ? -1 : std::int64_t{verts.back().v}))
                return true;
            continue;
        }
        if (edges.size() != count[a])
            if (c.rep("arc.path", "arc ", a, ": path has ", edges.size(), " edges, but ", count[a],
                      " edges are tagged with it"))
                return true;
        std::vector<Vert> inner(verts.begin() + 1, verts.end() - 1);
        std::sort(inner.begin(), inner.end());
        if (std::adjacent_find(inner.begin(), inner.end()) != inner.end())
            if (c.rep("arc.path", "arc ", a, ": path visits a vertex twice")) return true;
    }
    return false;
}

// ---- patches ---------------------------------------------------------------------------------------

bool check_patch(Ctx& c, Patch p, std::uint32_t tagged_halffaces, std::vector<HalfFace>& hfs) {
    const auto& m = c.m;
    const auto& cx = c.cx;
    const HalfFace h0 = c.emb.patch_anchor(p);
    if (!h0.valid() || !m.alive(tet_of(h0)) || c.tg.hf[h0.v] != 2 * p.v)
        return c.rep("emb.anchor", "patch ", p.v, ": anchor ", h0.valid() ? std::int64_t{h0.v} : -1,
                     " is not a live half-face of halfpatch ", 2 * p.v);
    c.emb.patch_halffaces(m, p, hfs);
    if (hfs.size() != tagged_halffaces)
        if (c.rep("patch.connected", "patch ", p.v, ": flood from half-face ", h0.v, " reaches ", hfs.size(), " of ",
                  tagged_halffaces, " half-faces")) return true;
    // oriented boundary: count each directed edge of the faces; interior edges cancel in pairs
    // Directed edges as sorted keys (edge << 1 | runs edge_v(0) -> edge_v(1)); counts are run lengths.
    std::vector<std::uint64_t> dir, want;
    std::vector<Vert> verts;
    std::vector<std::uint32_t> inner_edges;
    auto key = [&](Edge e, Vert from) { return (std::uint64_t{e.v} << 1) | (m.edge_v(e, 0) == from ? 1u : 0u); };
    for (const HalfFace h : hfs) {
        const auto vs = m.hf_verts(h);
        for (int k = 0; k < 3; ++k) {
            const Vert a = vs[k], b = vs[(k + 1) % 3];
            const Tet t = tet_of(h);
            const Edge e = m.edge(t, edge_of[m.local_vert(t, a)][m.local_vert(t, b)]);
            dir.push_back(key(e, a));
            if (c.tg.edge[e.v] == NONE) inner_edges.push_back(e.v);
            verts.push_back(a);
        }
    }
    // what the halfarc cycle demands
    std::vector<Edge> edges;
    std::vector<Vert> path;
    for (const HalfArc ha : cx.patch_arcs[p.v]) {
        if (!c.emb.arc_path(m, ha.arc(), edges, path)) continue;  // reported by arc.path
        for (std::size_t i = 0; i < edges.size(); ++i) want.push_back(key(edges[i], ha.reversed() ? path[i + 1] : path[i]));
    }
    std::sort(dir.begin(), dir.end());
    std::sort(want.begin(), want.end());
    auto count_of = [](const std::vector<std::uint64_t>& v, std::uint64_t k) {
        const auto [lo, hi] = std::equal_range(v.begin(), v.end(), k);
        return static_cast<int>(hi - lo);
    };
    for (std::size_t i = 0; i < dir.size();) {
        const std::uint64_t k = dir[i];
        std::size_t j = i;
        while (j < dir.size() && dir[j] == k) ++j;
        const int n = static_cast<int>(j - i);
        i = j;
        const std::uint32_t e = static_cast<std::uint32_t>(k >> 1);
        if (c.tg.edge[e] == NONE) {
            const int back = count_of(dir, k ^ 1u);
            if (n != 1 || back != 1)
                if (c.rep("patch.boundary", "patch ", p.v, ": edge ", e, " is in no arc but is used ", n, " + ", back,
                          " times by the patch's half-faces (an open boundary or a fold)"))
                    return true;
            continue;
        }
        const int w = count_of(want, k);
        if (n != w)
            if (c.rep("patch.boundary", "patch ", p.v, ": arc edge ", e, " (arc ", c.tg.edge[e], ") is used ", n,
                      " times in this direction by the half-faces, ", w, " times by the halfarc cycle"))
                return true;
    }
    for (const std::uint64_t k : want)
        if (count_of(dir, k) == 0)
            if (c.rep("patch.boundary", "patch ", p.v, ": the cycle runs over edge ", k >> 1, " (arc ", c.tg.edge[k >> 1],
                      "), which bounds none of the patch's half-faces in that direction"))
                return true;
    // open-cell Euler characteristic: F - E_inner + V_inner = 1
    std::sort(verts.begin(), verts.end());
    verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
    std::sort(inner_edges.begin(), inner_edges.end());
    inner_edges.erase(std::unique(inner_edges.begin(), inner_edges.end()), inner_edges.end());
    std::int64_t v_inner = 0;
    for (const Vert v : verts) {
        if (c.emb.vert_arc_edges[v.v] > 0 || c.tg.vert[v.v] != NONE) continue;
        ++v_inner;
    }
    const std::int64_t chi = std::int64_t(hfs.size()) - std::int64_t(inner_edges.size()) + v_inner;
    if (chi != 1)
        if (c.rep("patch.manifold", "patch ", p.v, ": open-cell Euler characteristic ", chi, " (F ", hfs.size(), " E ",
                  inner_edges.size(), " V ", v_inner, "), an open disk has 1"))
            return true;
    // interior vertex fans: faces at v = inner edges at v (each face has two edges at v; each inner
    // edge two faces), and one cycle. Closed fans are already implied by the edge rule; count them here.
    // (vertex << 1 | 0) once per face at an interior vertex, (vertex << 1 | 1) once per interior edge
    std::vector<std::uint64_t> fan;
    auto interior = [&](Vert v) { return c.emb.vert_arc_edges[v.v] == 0 && c.tg.vert[v.v] == NONE; };
    for (const HalfFace h : hfs)
        for (const Vert v : m.hf_verts(h))
            if (interior(v)) fan.push_back(std::uint64_t{v.v} << 1);
    for (const std::uint32_t e : inner_edges)
        for (int i = 0; i < 2; ++i)
            if (const Vert v = m.edge_v(Edge{e}, i); interior(v)) fan.push_back((std::uint64_t{v.v} << 1) | 1u);
    std::sort(fan.begin(), fan.end());
    for (std::size_t i = 0; i < fan.size();) {
        const std::uint64_t v = fan[i] >> 1;
        int faces = 0, inner = 0;
        for (; i < fan.size() && (fan[i] >> 1) == v; ++i) ((fan[i] & 1u) ? inner : faces) += 1;
        if (faces != inner)
            if (c.rep("patch.manifold", "patch ", p.v, ": interior vertex ", v, " has ", faces, " faces but ", inner,
                      " interior edges (not one closed fan)"))
                return true;
    }
    return false;
}

bool check_patches(Ctx& c) {
    std::vector<std::uint32_t> count(c.cx.n_patches(), 0);
    for (std::uint32_t t = 0; t < c.m.tet_capacity(); ++t) {
        if (!c.m.alive(Tet{t})) continue;
        for (int lf = 0; lf < 4; ++lf) {
            const std::uint32_t hp = c.tg.hf[4 * t + lf];
            if (hp != NONE && (hp & 1u) == 0) ++count[hp >> 1];
        }
    }
    std::vector<HalfFace> hfs;
    for (std::uint32_t p = 0; p < c.cx.n_patches(); ++p)
        if (c.cx.alive(Patch{p}) && check_patch(c, Patch{p}, count[p], hfs) && c.rep.stopped) return true;
    return false;
}

// ---- blocks ----------------------------------------------------------------------------------------

bool check_blocks(Ctx& c) {
    const auto& m = c.m;
    const auto& cx = c.cx;
    std::vector<std::uint32_t> count(cx.n_blocks(), 0);
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
        if (m.alive(Tet{t}) && c.tg.tet[t] != NONE) ++count[c.tg.tet[t]];
    std::vector<Tet> tets;
    std::vector<std::uint32_t> vstamp(m.vert_capacity(), NONE), estamp(m.edge_capacity(), NONE);
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) {
        if (!cx.alive(Block{b})) continue;
        const Tet t0 = c.emb.block_anchor(Block{b});
        if (!t0.valid() || !m.alive(t0) || c.tg.tet[t0.v] != b) {
            if (c.rep("emb.anchor", "block ", b, ": anchor tet ", t0.valid() ? std::int64_t{t0.v} : -1,
                      " is not a live tet of the block"))
                return true;
            continue;
        }
        c.emb.block_tets(m, Block{b}, tets);
        if (tets.size() != count[b])
            if (c.rep("block.connected", "block ", b, ": flood from tet ", t0.v, " reaches ", tets.size(), " of ", count[b],
                      " tets"))
                return true;
        // halfpatches seen from inside vs block_patches
        std::vector<std::uint32_t> seen, listed;
        std::int64_t f_inner2 = 0, e_inner = 0, v_inner = 0;
        for (const Tet t : tets) {
            for (int lf = 0; lf < 4; ++lf) {
                const std::uint32_t hp = c.tg.hf[4 * t.v + lf];
                if (hp != NONE) seen.push_back(hp);
                else ++f_inner2;
            }
            for (int k = 0; k < 6; ++k) {
                const Edge e = m.edge(t, k);
                if (estamp[e.v] != b && c.emb.edge_patch_faces[e.v] == 0) ++e_inner;
                estamp[e.v] = b;
            }
            for (int i = 0; i < 4; ++i) {
                const Vert v = m.vert(t, i);
                if (vstamp[v.v] != b && c.emb.vert_patch_faces[v.v] == 0) ++v_inner;
                vstamp[v.v] = b;
            }
        }
        for (const HalfPatch h : cx.block_patches[b]) listed.push_back(h.v);
        std::sort(seen.begin(), seen.end());
        seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
        std::sort(listed.begin(), listed.end());
        if (seen != listed)
            if (c.rep("block.patches", "block ", b, ": its tets touch ", seen.size(), " halfpatches, block_patches lists ",
                      listed.size(), seen.size() == listed.size() ? " (different ones)" : ""))
                return true;
        const std::int64_t chi = -std::int64_t(tets.size()) + f_inner2 / 2 - e_inner + v_inner;
        if (chi != -1)
            if (c.rep("block.manifold", "block ", b, ": open-cell Euler characteristic ", chi, " (T ", tets.size(),
                      " F ", f_inner2 / 2, " E ", e_inner, " V ", v_inner, "), an open ball has -1"))
                return true;
    }
    return false;
}

}  // namespace

std::vector<Violation> check_embedding(const TetMesh& m, const Embedding& emb, CheckOptions opt) {
    std::vector<Violation> out;
    Reporter rep{out, opt.all};
    Ctx c{m, emb, emb.complex(), emb.tags(), rep};
    // Later rules walk what earlier rules validated; stop before walking garbage.
    if (check_sizes(c) || check_complex_ranges(c) || !out.empty()) return out;
    if (check_tag_ranges(c) || !out.empty()) return out;
    if (check_pairs_and_surjectivity(c)) return out;
    if (check_patch_sides(c)) return out;
    if (check_counters_and_injectivity(c)) return out;
    if (check_nodes(c)) return out;
    if (check_arcs(c)) return out;
    if (check_patches(c)) return out;
    check_blocks(c);
    return out;
}

}  // namespace hexc
