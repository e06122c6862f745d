#include "complex/embedding.hpp"

#include <algorithm>
#include <cassert>

namespace hexc {

using local::edge_of;
using local::face_edge;
using local::face_vert;

Embedding::Embedding(const TetMesh& m, const Complex& c) : cx_(&c), tags_(m, /*paired_hf=*/true) {
    fit_mesh(m);
    fit_cells();
}

void Embedding::fit_mesh(const TetMesh& m) {
    tags_.fit(m);
    vert_arc_edges.resize(m.vert_capacity(), 0);
    vert_patch_faces.resize(m.vert_capacity(), 0);
    edge_patch_faces.resize(m.edge_capacity(), 0);
}

void Embedding::fit_cells() {
    node_vert_.resize(cx_->n_nodes(), Vert{});
    arc_first_.resize(cx_->n_arcs(), Edge{});
    arc_last_.resize(cx_->n_arcs(), Edge{});
    patch_anchor_.resize(cx_->n_patches(), HalfFace{});
    block_anchor_.resize(cx_->n_blocks(), Tet{});
}

void Embedding::set_halfpatch(const TetMesh& m, HalfFace h, HalfPatch hp) {
    tags_.hf[h.v] = hp.v;
    const HalfFace o = m.opp(h);
    if (o.valid()) tags_.hf[o.v] = hp.valid() ? hp.opp().v : NONE;
}

namespace {

/// Calls f(edge, local index of v's neighbour) once per tet for the three edges of t at v.
template <class F>
void for_edges_at(const TetMesh& m, Tet t, Vert v, F&& f) {
    const int lv = m.local_vert(t, v);
    for (int c = 0; c < 4; ++c)
        if (c != lv) f(m.edge(t, edge_of[lv][c]), c);
}

/// The other end of e.
Vert other_end(const TetMesh& m, Edge e, Vert v) { return m.edge_v(e, 0) == v ? m.edge_v(e, 1) : m.edge_v(e, 0); }

}  // namespace

// ---------------------------------------------------------------------------------------------------
// rebuild: counters and anchors from the inverse maps

void Embedding::rebuild(const TetMesh& m) {
    fit_mesh(m);
    fit_cells();
    std::fill(vert_arc_edges.begin(), vert_arc_edges.end(), 0);
    std::fill(vert_patch_faces.begin(), vert_patch_faces.end(), 0);
    std::fill(edge_patch_faces.begin(), edge_patch_faces.end(), 0);
    std::fill(node_vert_.begin(), node_vert_.end(), Vert{});
    std::fill(arc_first_.begin(), arc_first_.end(), Edge{});
    std::fill(arc_last_.begin(), arc_last_.end(), Edge{});
    std::fill(patch_anchor_.begin(), patch_anchor_.end(), HalfFace{});
    std::fill(block_anchor_.begin(), block_anchor_.end(), Tet{});

    for (std::uint32_t ti = 0; ti < m.tet_capacity(); ++ti) {
        const Tet t{ti};
        if (!m.alive(t)) continue;
        const std::uint32_t b = tags_.tet[ti];
        if (b < block_anchor_.size() && !block_anchor_[b].valid()) block_anchor_[b] = t;
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(t, lf);
            const std::uint32_t hp = tags_.hf[h.v];
            if (hp == NONE) continue;
            if ((hp & 1u) == 0 && (hp >> 1) < patch_anchor_.size() && !patch_anchor_[hp >> 1].valid())
                patch_anchor_[hp >> 1] = h;
            const HalfFace o = m.opp(h);
            if (o.valid() && o < h) continue;  // count each face once
            for (int i = 0; i < 3; ++i) ++vert_patch_faces[m.vert(t, face_vert[lf][i]).v];
            for (int i = 0; i < 3; ++i) ++edge_patch_faces[m.edge(t, face_edge[lf][i]).v];
        }
    }
    for (std::uint32_t ei = 0; ei < m.edge_capacity(); ++ei) {
        const Edge e{ei};
        if (!m.alive(e) || tags_.edge[ei] == NONE) continue;
        ++vert_arc_edges[m.edge_v(e, 0).v];
        ++vert_arc_edges[m.edge_v(e, 1).v];
    }
    for (std::uint32_t vi = 0; vi < m.vert_capacity(); ++vi) {
        const std::uint32_t n = tags_.vert[vi];
        if (m.alive(Vert{vi}) && n < node_vert_.size() && !node_vert_[n].valid()) node_vert_[n] = Vert{vi};
    }
    for (std::uint32_t a = 0; a < cx_->n_arcs(); ++a) {
        arc_first_[a] = arc_end_edge(m, Arc{a}, 0, Edge{});
        arc_last_[a] = arc_end_edge(m, Arc{a}, 1, arc_first_[a]);
    }
}

Edge Embedding::arc_end_edge(const TetMesh& m, Arc a, int end, Edge exclude) const {
    const Node n = cx_->arc_node[a.v][end];
    if (!n.valid() || n.v >= node_vert_.size()) return Edge{};
    const Vert v = node_vert_[n.v];
    if (!v.valid() || !m.alive(v)) return Edge{};
    const bool loop = cx_->arc_node[a.v][0] == cx_->arc_node[a.v][1];
    Edge best;
    m.vert_star(v, star_);
    for (const Tet t : star_)
        for_edges_at(m, t, v, [&](Edge e, int) {
            if (tags_.edge[e.v] != a.v || (loop && e == exclude)) return;
            if (!best.valid() || e < best) best = e;  // smallest id: deterministic
        });
    return best;
}

// ---------------------------------------------------------------------------------------------------
// incremental edits

void Embedding::assign_face(const TetMesh& m, HalfFace h, HalfPatch hp) {
    const bool was = tags_.hf[h.v] != NONE, is = hp.valid();
    set_halfpatch(m, h, hp);
    if (was == is) return;
    const std::uint32_t delta = is ? 1u : ~0u;  // +1 or -1 in modular arithmetic
    const Tet t = tet_of(h);
    const int lf = lf_of(h);
    for (int i = 0; i < 3; ++i) vert_patch_faces[m.vert(t, face_vert[lf][i]).v] += delta;
    for (int i = 0; i < 3; ++i) edge_patch_faces[m.edge(t, face_edge[lf][i]).v] += delta;
}

void Embedding::assign_edge(const TetMesh& m, Edge e, Arc a) {
    const bool was = tags_.edge[e.v] != NONE, is = a.valid();
    tags_.edge[e.v] = a.v;
    if (was == is) return;
    const std::uint32_t delta = is ? 1u : ~0u;
    vert_arc_edges[m.edge_v(e, 0).v] += delta;
    vert_arc_edges[m.edge_v(e, 1).v] += delta;
}

void Embedding::move_node(Node n, Vert v) {
    const Vert old = node_vert_[n.v];
    if (old.valid() && tags_.vert[old.v] == n.v) tags_.vert[old.v] = NONE;
    tags_.vert[v.v] = n.v;
    node_vert_[n.v] = v;
}

void Embedding::refresh_arc_ends(const TetMesh& m, Arc a) {
    arc_first_[a.v] = arc_end_edge(m, a, 0, Edge{});
    arc_last_[a.v] = arc_end_edge(m, a, 1, arc_first_[a.v]);
}

// ---------------------------------------------------------------------------------------------------
// cells of elements

CellRef Embedding::cell_of(const TetMesh& m, Vert v) const {
    if (tags_.vert[v.v] != NONE) return {0, tags_.vert[v.v]};
    if (vert_arc_edges[v.v] > 0 || vert_patch_faces[v.v] > 0) {
        m.vert_star(v, star_);
        if (vert_arc_edges[v.v] > 0)
            for (const Tet t : star_) {
                std::uint32_t found = NONE;
                for_edges_at(m, t, v, [&](Edge e, int) {
                    if (tags_.edge[e.v] != NONE) found = tags_.edge[e.v];
                });
                if (found != NONE) return {1, found};
            }
        for (const Tet t : star_) {
            const int lv = m.local_vert(t, v);
            for (int lf = 0; lf < 4; ++lf)
                if (lf != lv && tags_.hf[4 * t.v + lf] != NONE) return {2, tags_.hf[4 * t.v + lf] >> 1};
        }
    }
    const HalfFace h = m.vert_hf[v.v];
    return {3, tags_.tet[tet_of(h).v]};
}

CellRef Embedding::cell_of(const TetMesh& m, Edge e) const {
    if (tags_.edge[e.v] != NONE) return {1, tags_.edge[e.v]};
    if (edge_patch_faces[e.v] > 0) {
        m.edge_ring(e, ring_);
        for (const RingTet& r : ring_)
            for (const int lf : {int(r.lc), int(r.ld)})
                if (tags_.hf[4 * r.t.v + lf] != NONE) return {2, tags_.hf[4 * r.t.v + lf] >> 1};
    }
    return {3, tags_.tet[tet_of(m.edge_hf[e.v]).v]};
}

// ---------------------------------------------------------------------------------------------------
// forward images

bool Embedding::arc_path(const TetMesh& m, Arc a, std::vector<Edge>& edges, std::vector<Vert>& verts) const {
    edges.clear();
    verts.clear();
    const Node n0 = cx_->arc_node[a.v][0];
    if (!n0.valid() || !node_vert_[n0.v].valid()) return false;
    Vert cur = node_vert_[n0.v];
    Edge e = arc_first_[a.v];
    const Edge last = arc_last_[a.v];
    if (!e.valid() || !last.valid() || !m.alive(e)) return false;
    verts.push_back(cur);
    const std::uint32_t limit = m.n_edges();
    for (;;) {
        if (m.edge_v(e, 0) != cur && m.edge_v(e, 1) != cur) return false;
        edges.push_back(e);
        cur = other_end(m, e, cur);
        verts.push_back(cur);
        if (e == last) break;
        if (edges.size() > limit || tags_.vert[cur.v] != NONE) return false;  // a node before the last edge
        Edge next;
        int found = 0;
        m.vert_star(cur, star_);
        for (const Tet t : star_)
            for_edges_at(m, t, cur, [&](Edge f, int) {
                if (f == e || tags_.edge[f.v] != a.v || f == next) return;
                if (!next.valid()) next = f;
                found = next == f ? 1 : 2;
            });
        if (found != 1) return false;  // the arc branches or ends at a non-node vertex
        e = next;
    }
    const Node n1 = cx_->arc_node[a.v][1];
    return n1.valid() && verts.back() == node_vert_[n1.v];
}

HalfFace Embedding::next_on_side(const TetMesh& m, HalfFace h, int k) const {
    // Rotate about edge k of the face (its vertices k, k+1), from h's tet through the tets on h's side,
    // until a face carrying any halfpatch; that half-face (in the tet reached) faces the same side as h.
    Tet t = tet_of(h);
    const auto fv = face_vert[lf_of(h)];
    const Vert a = m.vert(t, fv[k]), b = m.vert(t, fv[(k + 1) % 3]);
    int cur_lf = lf_of(h);
    for (std::uint32_t step = 0; step < 1u << 16; ++step) {
        // the other face of t containing (a, b): opposite the vertex of cur face that is not a or b
        const auto cf = face_vert[cur_lf];
        int third = -1;
        for (int i = 0; i < 3; ++i) {
            const Vert x = m.vert(t, cf[i]);
            if (x != a && x != b) third = cf[i];
        }
        const HalfFace g = hf(t, third);
        if (tags_.hf[g.v] != NONE) return g;
        const HalfFace o = m.opp(g);
        if (!o.valid()) return HalfFace{};
        t = tet_of(o);
        cur_lf = lf_of(o);
    }
    return HalfFace{};
}

void Embedding::patch_halffaces(const TetMesh& m, Patch p, std::vector<HalfFace>& out) const {
    out.clear();
    const HalfFace h0 = patch_anchor_[p.v];
    if (!h0.valid()) return;
    seen_.begin();
    seen_.insert(h0.v);
    out.push_back(h0);
    for (std::size_t i = 0; i < out.size(); ++i) {
        const HalfFace h = out[i];
        const Tet t = tet_of(h);
        for (int k = 0; k < 3; ++k) {
            // cross only edges interior to the patch
            const auto fv = face_vert[lf_of(h)];
            const Edge e = m.edge(t, edge_of[fv[k]][fv[(k + 1) % 3]]);
            if (tags_.edge[e.v] != NONE) continue;
            const HalfFace g = next_on_side(m, h, k);
            if (g.valid() && tags_.hf[g.v] == 2 * p.v && seen_.insert(g.v)) out.push_back(g);
        }
    }
}

void Embedding::block_tets(const TetMesh& m, Block b, std::vector<Tet>& out) const {
    out.clear();
    const Tet t0 = block_anchor_[b.v];
    if (!t0.valid()) return;
    seen_.begin();
    seen_.insert(t0.v);
    out.push_back(t0);
    for (std::size_t i = 0; i < out.size(); ++i) {
        const Tet t = out[i];
        for (int lf = 0; lf < 4; ++lf) {
            if (tags_.hf[4 * t.v + lf] != NONE) continue;
            const HalfFace o = m.tet_adj[4 * t.v + lf];
            if (o.valid() && tags_.tet[tet_of(o).v] == b.v && seen_.insert(tet_of(o).v)) out.push_back(tet_of(o));
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// incremental maintenance

void Embedding::on_change(const TetMesh& m, const MeshDelta& d) {
    fit_mesh(m);
    if (d.op == MeshOp::collapse_edge) {
        note_lost_anchors(d);
        update_collapse_counters(m, d);
        tags_.on_change(m, d);
        repair_collapse_anchors(m, d);
    } else if (d.op == MeshOp::flip_23 || d.op == MeshOp::flip_32) {
        on_flip(m, d);
    } else {
        tags_.on_change(m, d);
        update_split_counters(m, d);
        repair_split_anchors(m, d);
    }
}

void Embedding::on_flip(const TetMesh& m, const MeshDelta& d) {
    // allow_flip admitted only cavities inside one block with untagged inner faces and removed edge, so
    // no counter changes: the outer faces (the only patch faces) and all old edges but the removed one
    // are kept. A freed tet may have been its block's anchor; a rewritten half-face its patch's.
    for (const Tet t : d.tets_freed) {
        const std::uint32_t b = tags_.tet[t.v];
        if (b != NONE && b < block_anchor_.size() && block_anchor_[b] == t) block_anchor_[b] = d.tet_from.front().first;
    }
    tags_.on_change(m, d);
    for (const Edge e : d.edge_fresh) edge_patch_faces[e.v] = 0;
    for (const Edge e : d.edges_freed) edge_patch_faces[e.v] = 0;
    repair_split_anchors(m, d);
}

void Embedding::note_lost_anchors(const MeshDelta& d) {
    lost_arc_.clear();
    lost_patch_.clear();
    lost_block_.clear();
    for (const Tet t : d.tets_freed) {
        const std::uint32_t b = tags_.tet[t.v];
        if (b != NONE && b < block_anchor_.size() && block_anchor_[b] == t) lost_block_.push_back(b);
        for (int lf = 0; lf < 4; ++lf) {
            const std::uint32_t hp = tags_.hf[4 * t.v + lf];
            if (hp != NONE && (hp >> 1) < patch_anchor_.size() && patch_anchor_[hp >> 1] == hf(t, lf))
                lost_patch_.push_back(hp >> 1);
        }
    }
    for (const Edge e : d.edges_freed) {
        const std::uint32_t a = tags_.edge[e.v];
        if (a != NONE && a < arc_first_.size() && (arc_first_[a] == e || arc_last_[a] == e)) lost_arc_.push_back(a);
    }
    const std::uint32_t n = tags_.vert[d.removed_vert.v];
    if (n != NONE && n < node_vert_.size()) node_vert_[n] = Vert{};  // only without the veto: invalid
}

void Embedding::update_collapse_counters(const TetMesh& m, const MeshDelta& d) {
    // All tags read here are the pre-operation ones (tags_ has not seen the delta yet); topology is post.
    const Vert a = d.removed_vert, b = d.kept_vert;
    const Edge e = d.edges_freed.front();
    auto tagged = [&](HalfFace h) { return tags_.hf[h.v] != NONE; };
    auto is_arc = [&](Edge x) { return tags_.edge[x.v] != NONE; };
    vert_patch_faces[b.v] += vert_patch_faces[a.v];
    vert_arc_edges[b.v] += vert_arc_edges[a.v] - (is_arc(e) ? 2 : 0);
    // faces containing (a, b) vanish: counted at a, b and their third vertex, and on the two merged edges
    auto vanish = [&](HalfFace f, Vert w, Edge merged) {
        if (!tagged(f)) return;
        vert_patch_faces[b.v] -= 2;
        vert_patch_faces[w.v] -= 1;
        edge_patch_faces[merged.v] -= 2;  // the kept edge (b, w) receives the gone edge's count below
    };
    for (const auto& r : d.ring) vanish(r.opp_d, r.c, r.to_c);
    if (d.ring_open) vanish(d.ring.back().opp_c, d.ring.back().d, d.ring.back().to_d);
    // faces (a, c, d) and (b, c, d) become one: two patch faces become one
    for (const auto& r : d.ring) {
        if (!(tagged(r.opp_from) && tagged(r.opp_to))) continue;
        vert_patch_faces[b.v] -= 1;
        vert_patch_faces[r.c.v] -= 1;
        vert_patch_faces[r.d.v] -= 1;
        edge_patch_faces[r.to_c.v] -= 1;
        edge_patch_faces[r.to_d.v] -= 1;
        edge_patch_faces[r.cd.v] -= 1;
    }
    for (const auto& [gone, kept] : d.edge_merged) {
        edge_patch_faces[kept.v] += edge_patch_faces[gone.v];
        if (is_arc(gone) && is_arc(kept)) {
            vert_arc_edges[b.v] -= 1;
            vert_arc_edges[other_end(m, kept, b).v] -= 1;
        }
    }
    vert_arc_edges[a.v] = vert_patch_faces[a.v] = 0;
    for (const Edge x : d.edges_freed) edge_patch_faces[x.v] = 0;
}

void Embedding::update_split_counters(const TetMesh& m, const MeshDelta& d) {
    const Vert v = d.new_vert;
    if (!v.valid()) return;
    // Everything incident to v is new: count it from star(v), which is small (4, 6 or 2k tets).
    m.vert_star(v, star_);
    edges_.clear();
    for (const Tet t : star_)
        for_edges_at(m, t, v, [&](Edge e, int) {
            if (std::find(edges_.begin(), edges_.end(), e) == edges_.end()) edges_.push_back(e);
        });
    std::uint32_t arcs = 0, faces = 0;
    for (const Edge e : edges_) {
        edge_patch_faces[e.v] = 0;
        if (tags_.edge[e.v] != NONE) ++arcs;
    }
    for (const Tet t : star_) {
        const int lv = m.local_vert(t, v);
        for (int lf = 0; lf < 4; ++lf) {
            if (lf == lv) continue;
            const HalfFace h = hf(t, lf);
            if (tags_.hf[h.v] == NONE) continue;
            const HalfFace o = m.opp(h);
            if (o.valid() && o < h) continue;
            ++faces;
            for (const int k : face_edge[lf]) {
                const Edge e = m.edge(t, k);
                if (m.edge_v(e, 0) == v || m.edge_v(e, 1) == v) ++edge_patch_faces[e.v];
            }
        }
    }
    vert_arc_edges[v.v] = arcs;
    vert_patch_faces[v.v] = faces;
    // An old vertex w gains one patch face for every old patch face split into two faces at w: exactly the
    // new edges (v, w) inside an old patch face, which lie in two patch faces each.
    for (const Edge e : d.edge_fresh) vert_patch_faces[other_end(m, e, v).v] += edge_patch_faces[e.v] / 2;
}

void Embedding::repair_split_anchors(const TetMesh& m, const MeshDelta& d) {
    // Tets and edges keep their ids through splits (children reuse the parent's row); half-faces may not:
    // split_tet turns three of the parent's half-faces into interior ones.
    for (const auto& [dst, src] : d.hf_from) {
        const std::uint32_t hp = tags_.hf[dst.v];
        if (hp == NONE || (hp & 1u)) continue;
        HalfFace& anchor = patch_anchor_[hp >> 1];
        if (!anchor.valid() || tags_.hf[anchor.v] != hp) anchor = dst;
    }
    if (d.op != MeshOp::split_edge) return;
    // The split edge keeps its id as (a, v); if it was an arc's end edge, the end may now be the upper half.
    for (const auto& [dst, src] : d.edge_from) {
        const std::uint32_t a = tags_.edge[dst.v];
        if (a == NONE || dst == src) continue;
        for (int end = 0; end < 2; ++end) {
            Edge& anchor = end == 0 ? arc_first_[a] : arc_last_[a];
            if (anchor != src) continue;
            const Vert nv = node_vert_[cx_->arc_node[a][end].v];
            if (m.edge_v(src, 0) != nv && m.edge_v(src, 1) != nv) anchor = dst;
        }
    }
}

void Embedding::repair_collapse_anchors(const TetMesh& m, const MeshDelta& d) {
    // Every element that died was incident to the collapsed edge, and every surviving element of the same
    // cell next to it is in star(to) now, so a lost anchor is found there again (or the cell vanished,
    // which only a vetoed collapse can do; the checker reports it).
    if (lost_block_.empty() && lost_patch_.empty() && lost_arc_.empty()) return;
    m.vert_star(d.kept_vert, star_);
    for (const std::uint32_t b : lost_block_) {
        block_anchor_[b] = Tet{};
        for (const Tet t : star_)
            if (tags_.tet[t.v] == b) {
                block_anchor_[b] = t;
                break;
            }
    }
    for (const std::uint32_t p : lost_patch_) {
        patch_anchor_[p] = HalfFace{};
        for (const Tet t : star_) {
            for (int lf = 0; lf < 4 && !patch_anchor_[p].valid(); ++lf) {
                const HalfFace h = hf(t, lf);
                if (tags_.hf[h.v] == 2 * p) patch_anchor_[p] = h;
                else if (tags_.hf[h.v] == 2 * p + 1 && m.opp(h).valid()) patch_anchor_[p] = m.opp(h);
            }
            if (patch_anchor_[p].valid()) break;
        }
    }
    for (const std::uint32_t a : lost_arc_) {
        const bool first_lost = !m.alive(arc_first_[a]) || tags_.edge[arc_first_[a].v] != a;
        const bool last_lost = !m.alive(arc_last_[a]) || tags_.edge[arc_last_[a].v] != a;
        if (first_lost) arc_first_[a] = arc_end_edge(m, Arc{a}, 0, last_lost ? Edge{} : arc_last_[a]);
        if (last_lost) arc_last_[a] = arc_end_edge(m, Arc{a}, 1, arc_first_[a]);
    }
}

void Embedding::on_compact(const TetMesh& m, const Compaction& c) {
    tags_.on_compact(m, c);
    auto remap = [](std::vector<std::uint32_t>& v, const auto& map, std::size_t n) {
        std::vector<std::uint32_t> out(n, 0);
        for (std::size_t i = 0; i < map.size(); ++i)
            if (map[i].valid()) out[map[i].v] = v[i];
        v = std::move(out);
    };
    remap(vert_arc_edges, c.vert, m.vert_capacity());
    remap(vert_patch_faces, c.vert, m.vert_capacity());
    remap(edge_patch_faces, c.edge, m.edge_capacity());
    for (Vert& v : node_vert_)
        if (v.valid()) v = c.vert[v.v];
    for (Edge& e : arc_first_)
        if (e.valid()) e = c.edge[e.v];
    for (Edge& e : arc_last_)
        if (e.valid()) e = c.edge[e.v];
    for (HalfFace& h : patch_anchor_)
        if (h.valid()) h = c.half_face(h);
    for (Tet& t : block_anchor_)
        if (t.valid()) t = c.tet[t.v];
}

// ---------------------------------------------------------------------------------------------------
// the veto

bool Embedding::allow_flip(const TetMesh& m, std::span<const Tet> tets, Edge removed) {
    const std::uint32_t b = tags_.tet[tets.front().v];
    for (const Tet t : tets) {
        if (tags_.tet[t.v] != b) return false;
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace o = m.opp(hf(t, lf));
            if (o.valid() && std::find(tets.begin(), tets.end(), tet_of(o)) != tets.end() && tags_.hf[4 * t.v + lf] != NONE)
                return false;
        }
    }
    return !removed.valid() || (tags_.edge[removed.v] == NONE && edge_patch_faces[removed.v] == 0);
}

bool Embedding::allow_collapse(const TetMesh& m, Edge e, Vert from, Vert to) {
    (void)to;
    // nodes never move; an arc vertex moves along an arc edge, a patch vertex along a patch edge on no arc
    const MoveRule rule = move_rule(from);
    if (!admits(rule, e)) return false;
    // a node merge: the caller checked where the node's cells go (shift/node_merge.cpp); only the merge
    // rules below
    const bool node_merge = e == rule.merge;
    if (!node_merge && rule.kind == MoveRule::along_arc) {
        // ... along its own arc only
        const std::uint32_t a = tags_.edge[e.v];
        m.vert_star(from, star_);
        bool other = false;
        for (const Tet t : star_)
            for_edges_at(m, t, from, [&](Edge f, int) {
                if (tags_.edge[f.v] != NONE && tags_.edge[f.v] != a) other = true;
            });
        if (other) return false;
    } else if (!node_merge && rule.kind == MoveRule::in_patch) {
        // ... inside its one patch only
        m.vert_star(from, star_);
        std::uint32_t p = NONE;
        for (const Tet t : star_) {
            const int lv = m.local_vert(t, from);
            for (int lf = 0; lf < 4; ++lf) {
                const std::uint32_t hp = tags_.hf[4 * t.v + lf];
                if (lf == lv || hp == NONE) continue;
                if (p == NONE) p = hp >> 1;
                if ((hp >> 1) != p) return false;
            }
        }
    }
    // No two elements of the complex may be merged, and the link condition must hold inside every cell's
    // closure: two arc edges (from, c), (to, c) merging, two patch faces (from, c, d), (to, c, d) gluing, or
    // two patch edges around a face (from, to, c) that is not a patch face.
    m.edge_ring(e, ring_);
    for (const RingTet& r : ring_) {
        const bool from_is_a = m.vert(r.t, r.la) == from;
        const int lf = from_is_a ? r.la : r.lb, lt = from_is_a ? r.lb : r.la;
        if (tags_.hf[4 * r.t.v + lf] != NONE && tags_.hf[4 * r.t.v + lt] != NONE) return false;
        for (const int c : {int(r.lc), int(r.ld)}) {
            const Edge from_c = m.edge(r.t, edge_of[from_is_a ? r.la : r.lb][c]);
            const Edge to_c = m.edge(r.t, edge_of[from_is_a ? r.lb : r.la][c]);
            if (tags_.edge[from_c.v] != NONE && tags_.edge[to_c.v] != NONE) return false;
            if (edge_patch_faces[from_c.v] > 0 && edge_patch_faces[to_c.v] > 0) {
                const int other = c == r.lc ? r.ld : r.lc;  // face (from, to, c) is opposite the other one
                if (tags_.hf[4 * r.t.v + other] == NONE) return false;
            }
        }
    }
    return true;
}

}  // namespace hexc
