// The embedding updates of the arc and pillow-patch collapses (paper Sec. 5.3): see collapse_embedding.hpp.
#include "shift/collapse_embedding.hpp"

#include "shift/detail.hpp"

namespace hexc {

namespace {

constexpr std::uint8_t kFixed = flag_feature | flag_singular | flag_critical;

}  // namespace

CollapseEmbeddingResult collapse_arc_embedding(TetMesh& m, Embedding& emb, HalfArc h, ShiftStats& st,
                                               DirtyVerts& dirty) {
    CollapseEmbeddingResult res;
    auto refuse = [&](ShiftRefusal why) {
        res.why = why;
        return res;
    };
    const Complex& cx = emb.complex();
    if (!h.valid() || h.arc().v >= cx.n_arcs()) return refuse(ShiftRefusal::bad_id);
    const Arc a = h.arc();
    const Node from = cx.halfarc_from(h), to = cx.halfarc_to(h);
    if (from == to) return refuse(ShiftRefusal::not_supported);  // a loop contracts onto its node (not needed)
    if (cx.node_flags[from.v] & kFixed) return refuse(ShiftRefusal::fixed_cell);
    // A.1: the moving side of a collapse is never the boundary side
    const bool boundary_arc = (cx.arc_flags[a.v] & flag_boundary) || m.is_boundary(emb.arc_first(a));
    if ((m.is_boundary(emb.node_vert(from)) || (cx.node_flags[from.v] & flag_boundary)) && !boundary_arc)
        return refuse(ShiftRefusal::boundary_cell);
    // edge by edge from n_from's end; each step's refusals come before its changes, and the first step
    // checks everything the later ones would (same node, same arcs and patches)
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    if (!emb.arc_path(m, a, edges, verts)) return refuse(ShiftRefusal::bad_id);
    const std::size_t limit = edges.size() + 1;
    for (std::size_t step = 0; step < limit; ++step) {
        const Edge e = h.reversed() ? emb.arc_last(a) : emb.arc_first(a);
        const bool last = emb.arc_first(a) == emb.arc_last(a);
        const NodeArcPatchShiftResult r = last ? shift_detail::node_arc_merge_shift(m, emb, from, e, st, dirty)
                                               : node_arc_patch_shift(m, emb, from, e, st, dirty);
        if (!r.ok()) {
            if (step == 0 || r.why == ShiftRefusal::refinement_failed) {
                res.stage = r.stage;
                return refuse(step == 0 ? r.why : ShiftRefusal::refinement_failed);
            }
            return refuse(shift_detail::failed(res.stage, "arc collapse: a later step was refused"));
        }
        ++res.steps;
        if (last) return res;
    }
    return refuse(shift_detail::failed(res.stage, "arc collapse: the arc did not get shorter"));
}

}  // namespace hexc
