#include "collapse/embedded.hpp"

#include <algorithm>

#include "collapse/connectivity.hpp"
#include "core/str.hpp"
#include "shift/collapse_embedding.hpp"
#include "shift/detail.hpp"

namespace hexc::collapse {

std::string embed_pillow_block_collapse(TetMesh& m, Embedding& emb, Block b, Patch vanishing, ShiftStats& st) {
    const Complex& cx = emb.complex();
    const int j = cx.patch_block[vanishing.v][0] == b ? 0 : 1;
    const Block b1 = cx.patch_block[vanishing.v][1 - j];
    if (cx.patch_block[vanishing.v][j] != b || !b1.valid())
        return str("patch ", vanishing.v, " does not separate block ", b.v, " from another block");
    std::vector<Tet> tets;
    emb.block_tets(m, b, tets);
    if (tets.empty()) return str("block ", b.v, " has no tets");
    // charts: flood from the vanishing patch, each tet against a neighbour already in b1's chart
    std::sort(tets.begin(), tets.end());
    std::vector<std::uint8_t> done_at(tets.size(), 0);  // by position in the sorted `tets`: O(|b|) memory
    auto done = [&](Tet t) -> std::uint8_t& {
        return done_at[static_cast<std::size_t>(std::lower_bound(tets.begin(), tets.end(), t) - tets.begin())];
    };
    std::vector<Tet> order;
    order.reserve(tets.size());
    for (const Tet t : tets)
        for (int lf = 0; lf < 4 && !done(t); ++lf)
            if (emb.halfpatch_of(hf(t, lf)) == HalfPatch(vanishing, j)) {
                shift_detail::transport_chart_from(m, emb, vanishing, j, t, lf);
                done(t) = 1;
                order.push_back(t);
            }
    if (order.empty()) return str("block ", b.v, " has no face in patch ", vanishing.v);
    for (std::size_t i = 0; i < order.size(); ++i) {
        const Tet t = order[i];
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace o = m.opp(hf(t, lf));
            if (!o.valid() || emb.patch_of(hf(t, lf)).valid()) continue;
            const Tet n = tet_of(o);
            if (emb.block_of(n) != b || done(n)) continue;
            shift_detail::transport_chart_from(m, emb, vanishing, j, n, lf_of(o));
            done(n) = 1;
            order.push_back(n);
        }
    }
    if (order.size() != tets.size())
        return str("block ", b.v, ": ", tets.size() - order.size(), " tets are not reachable from patch ", vanishing.v,
                   " without crossing another patch");
    // the patch's faces join no patch; the tets join b1
    for (const Tet t : tets)
        for (int lf = 0; lf < 4; ++lf)
            if (emb.patch_of(hf(t, lf)) == vanishing) emb.assign_face(m, hf(t, lf), HalfPatch{});
    for (const Tet t : tets) emb.move_tet(t, b1);
    st.patch_shifts += tets.size();
    return "";
}

std::string embed_cigar_block_collapse(TetMesh& m, Embedding& emb, Block b, ShiftStats& st) {
    const Complex& cx = emb.complex();
    const CigarLeftovers left = cigar_leftovers(cx, b);
    std::vector<std::vector<Edge>> arc_edges;
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    for (const Arc a : left.arcs) {
        if (!emb.arc_path(m, a, edges, verts)) return str("arc ", a.v, " of cigar block ", b.v, " has a broken path");
        arc_edges.push_back(edges);
    }
    const std::string why = embed_pillow_block_collapse(m, emb, b, cx.block_patches[b.v][0].patch(), st);
    if (!why.empty()) return why;
    for (const auto& es : arc_edges)
        for (const Edge e : es) emb.assign_edge(m, e, Arc{});
    for (const Node n : left.nodes) {
        const Vert v = emb.node_vert(n);
        if (v.valid()) emb.tags().vert[v.v] = NONE;
        emb.set_node_vert(n, Vert{});
    }
    return "";
}

namespace {

/// De-refines this arc collapse's refinement vertices so far (dirty[from..]) before the next
/// NODEARCPATCHSHIFT runs.
/// Why: each step's fans run through the previous step's refinement around the node, and rule I splits
/// every spoke to an arc vertex there, so kept refinement compounds from edge to edge (one 4-edge arc
/// of a fuzz case went 348 -> 3088 -> 10681 -> 9694 splits per step, 1.3e5 tets from 2.2e3). The
/// survivors stay on the list with a fresh try count: the operator's own derefine() call retries them.
void derefine_step(TetMesh& m, DirtyVerts& dirty, std::size_t from, ShiftStats& st) {
    if (dirty.size() <= from) return;
    DirtyVerts step;
    step.verts.assign(dirty.verts.begin() + static_cast<std::ptrdiff_t>(from), dirty.verts.end());
    step.fails.assign(step.verts.size(), 0);
    derefine(m, step, st);
    dirty.verts.resize(from);
    dirty.fails.resize(from);
    for (const Vert v : step.verts) dirty.push_back(v);
    dirty.retired.insert(dirty.retired.end(), step.retired.begin(), step.retired.end());
}

}  // namespace

std::string embed_arc_collapse(TetMesh& m, Embedding& emb, HalfArc h, Arc last, ShiftStats& st, DirtyVerts& dirty,
                               bool* untouched, const ArcCollapseSteps& steps) {
    const bool merge = steps.node_merge;
    if (untouched) *untouched = false;
    const Complex& cx = emb.complex();
    const Arc a = h.arc();
    const Node from = cx.halfarc_from(h), to = cx.halfarc_to(h);
    const int end = h.reversed() ? 1 : 0;  // from = arc_node[a][end]
    const Vert target = emb.node_vert(to);
    if (!target.valid() || !emb.node_vert(from).valid()) return str("arc ", a.v, ": an end node has no vertex");
    // one NODEARCPATCHSHIFT per edge; each shortens the arc by one edge at `from`'s end (bounded by the
    // arc's length, which refinement inside the operator never grows)
    const std::size_t dirty_before = dirty.size();
    if (merge && steps.arc_merge && !last.valid()) (void)shrink_arc(m, emb, a, st);  // fewer edges, fewer steps
    for (std::uint32_t guard = 0; guard < (1u << 24); ++guard) {
        const Edge e = end == 0 ? emb.arc_first(a) : emb.arc_last(a);
        if (!e.valid() || !m.alive(e)) return str("arc ", a.v, " has no edge at node ", from.v);
        const Vert v = emb.node_vert(from);
        const Vert w = m.edge_v(e, 0) == v ? m.edge_v(e, 1) : m.edge_v(e, 0);
        // the last edge: the node moves onto the other node's vertex, whose arcs are already there; the
        // other node is taken off that vertex for the shift and put back after it (the connectivity update
        // then merges the two nodes)
        const bool final = w == target;
        // the cheap way first: where collapsing e in the mesh keeps the embedding valid, no refinement
        if (merge && !last.valid() && node_merge(m, emb, from, e, st) == ShiftRefusal::none) {
            if (final) return "";
            continue;
        }
        if (final) emb.tags().vert[w.v] = NONE;
        const NodeArcPatchShiftResult r = node_arc_patch_shift(m, emb, from, e, st, dirty, last, steps.cheapest_fan);
        if (!r.ok()) {
            if (final && emb.node_vert(from) == v) {
                emb.tags().vert[w.v] = to.v;  // refused before any change: the other node goes back
            }
            // every completed NODEARCPATCHSHIFT leaves a valid embedding (the node part-way along the arc),
            // and a refusal changes nothing: only a failed refinement leaves it invalid
            if (untouched) *untouched = r.why != ShiftRefusal::refinement_failed;
            return str("NODEARCPATCHSHIFT of node ", from.v, " along edge ", e.v, " of arc ", a.v, ": ", to_string(r.why),
                       r.stage ? str(" (", r.stage, ")") : std::string{});
        }
        if (final) {
            emb.tags().vert[w.v] = to.v;
            emb.set_node_vert(to, w);
            emb.set_node_vert(from, Vert{});
            return "";
        }
        derefine_step(m, dirty, dirty_before, st);
    }
    return str("arc ", a.v, ": the collapse does not end");
}

std::string embed_pillow_patch_collapse(TetMesh& m, Embedding& emb, Patch p, Arc moving, ShiftStats& st,
                                        DirtyVerts& dirty, bool* untouched, bool merge) {
    const CollapseEmbeddingResult r = collapse_pillow_patch_embedding(m, emb, p, moving, st, dirty, merge);
    if (untouched) *untouched = !r.ok() && r.steps == 0 && r.why != ShiftRefusal::refinement_failed;
    if (r.ok()) return "";
    return str("pillow-patch zipper of patch ", p.v, " (moving arc ", moving.v, "): ", to_string(r.why),
               r.stage ? str(" (", r.stage, ")") : std::string{}, r.steps > 0 ? str(" after ", r.steps, " shifts") : std::string{});
}

}  // namespace hexc::collapse
