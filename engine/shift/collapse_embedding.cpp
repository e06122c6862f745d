// The embedding updates of the arc and pillow-patch collapses (paper Sec. 5.3): see collapse_embedding.hpp.
#include "shift/collapse_embedding.hpp"

#include <algorithm>
#include <array>
#include <vector>

#include "shift/detail.hpp"
#include "shift/wheel.hpp"

namespace hexc {

namespace {

constexpr std::uint8_t kFixed = flag_feature | flag_singular | flag_critical;

/// The edges of face h on arc a and, for one such edge, the vertex of h off it (`apex`), for two the
/// vertex they share (`middle`).
struct FaceOnArc {
    int n = 0;
    Vert apex, middle;
};
FaceOnArc face_on_arc(const TetMesh& m, const Embedding& emb, HalfFace h, Arc a) {
    FaceOnArc r;
    const auto vs = m.hf_verts(h);
    std::array<int, 3> touches{};  // arc edges at each corner
    for (int i = 0; i < 3; ++i)
        if (emb.arc_of(m.find_edge(vs[i], vs[(i + 1) % 3])) == a) ++r.n, ++touches[i], ++touches[(i + 1) % 3];
    for (int i = 0; i < 3; ++i) {
        if (r.n == 1 && touches[i] == 0) r.apex = vs[i];
        if (r.n == 2 && touches[i] == 2) r.middle = vs[i];
    }
    return r;
}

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

CollapseEmbeddingResult collapse_pillow_patch_embedding(TetMesh& m, Embedding& emb, Patch p, Arc moving,
                                                        ShiftStats& st, DirtyVerts& dirty) {
    CollapseEmbeddingResult res;
    auto refuse = [&](ShiftRefusal why) {
        res.why = why;
        return res;
    };
    auto fail = [&](const char* what) { return refuse(shift_detail::failed(res.stage, what)); };
    const Complex& cx = emb.complex();
    if (!p.valid() || p.v >= cx.n_patches() || !moving.valid() || moving.v >= cx.n_arcs()) return refuse(ShiftRefusal::bad_id);
    // a pillow: two halfarcs of two distinct arcs between the same two nodes, `moving` one of them
    const auto& cycle = cx.patch_arcs[p.v];
    if (cycle.size() != 2 || cycle[0].arc() == cycle[1].arc()) return refuse(ShiftRefusal::not_incident);
    if (cycle[0].arc() != moving && cycle[1].arc() != moving) return refuse(ShiftRefusal::not_incident);
    const Arc stationary = cycle[0].arc() == moving ? cycle[1].arc() : cycle[0].arc();
    auto ends = [&](Arc a) {
        auto e = cx.arc_node[a.v];
        if (e[1].v < e[0].v) std::swap(e[0], e[1]);
        return e;
    };
    if (ends(moving) != ends(stationary) || ends(moving)[0] == ends(moving)[1]) return refuse(ShiftRefusal::not_incident);
    // REFERENCE-NOTES 4.5: the moving arc is free, and not boundary while the stationary one is not
    if (cx.arc_flags[moving.v] & kFixed) return refuse(ShiftRefusal::fixed_cell);
    const auto boundary_arc = [&](Arc a) { return (cx.arc_flags[a.v] & flag_boundary) || m.is_boundary(emb.arc_first(a)); };
    if (boundary_arc(moving) && !boundary_arc(stationary)) return refuse(ShiftRefusal::boundary_cell);
    const bool boundary_patch = cx.is_boundary(p);
    if (boundary_arc(moving) != boundary_patch) return refuse(ShiftRefusal::boundary_cell);  // A.1
    if (cx.patch_flags[p.v] & (flag_feature | flag_critical)) return refuse(ShiftRefusal::fixed_cell);
    // the patches dragged along: at least one (the last successors), none fixed; on the boundary the other
    // boundary patch is the last successor of every step (A.1)
    int others = 0;
    for (const Patch q : cx.arc_patches[moving.v]) {
        if (q == p) continue;
        ++others;
        if (cx.patch_flags[q.v] & (flag_feature | flag_critical)) return refuse(ShiftRefusal::fixed_cell);
        if (cx.is_boundary(q) && !boundary_patch) return refuse(ShiftRefusal::fixed_cell);
    }
    if (others == 0) return refuse(ShiftRefusal::not_supported);  // a valence-1 arc: nothing to attach

    // the moving curve as a vertex sequence from one node to the other: its edges are the moving arc's or,
    // where it already coincides, the stationary arc's; a shift that would visit a vertex twice waits
    // (extendable shellability of the disk p, Sec. 5.3)
    std::vector<Edge> edges;
    std::vector<Vert> curve;
    if (!emb.arc_path(m, moving, edges, curve)) return refuse(ShiftRefusal::bad_id);
    // p is a disk now, but pinches into several once the curve touches the stationary arc inside: its
    // faces are counted, not flooded, and the candidates are found around the moving arc's edges
    std::vector<HalfFace> faces;
    emb.patch_halffaces(m, p, faces);
    std::int64_t left = static_cast<std::int64_t>(faces.size());
    shift_detail::Wheel wh;
    for (std::size_t guard = 0;; ++guard) {
        faces.clear();
        bool moving_left = false;
        for (std::size_t i = 0; i + 1 < curve.size(); ++i) {
            const Edge g = m.find_edge(curve[i], curve[i + 1]);
            if (!g.valid() || emb.arc_of(g) != moving) continue;
            moving_left = true;
            wh.load(m, g);
            for (int k = 0; k < wh.n_faces(); ++k)
                if (emb.patch_of(wh.any(k)) == p) faces.push_back(wh.any(k));
        }
        if (!moving_left) break;
        if (guard > 64 * static_cast<std::size_t>(std::max<std::int64_t>(left, 0)) + 4096) return fail("zipper: p does not shrink");
        bool moved = false;
        for (const HalfFace f : faces) {
            const FaceOnArc on = face_on_arc(m, emb, f, moving);
            if (on.n == 0 || on.n == 3) continue;
            if (on.n == 1 && std::find(curve.begin(), curve.end(), on.apex) != curve.end()) continue;
            // over a vertex that is also on the stationary arc (the curve touches it there): later, from
            // the faces beside it
            if (on.n == 2 && emb.arc_edges_at(on.middle) != 2) continue;
            const auto vs = m.hf_verts(f);  // before the shift: refinement may split f
            const ArcPatchShiftResult r = shift_detail::arc_patch_shift_beside(m, emb, moving, f, stationary, st, dirty);
            if (!r.ok()) {
                if (res.steps == 0 && r.why != ShiftRefusal::refinement_failed) return refuse(r.why);
                return fail(r.stage ? r.stage : "zipper: an ARCPATCHSHIFT was refused after the first");
            }
            const bool split = on.n == 1 ? r.apex != on.apex : r.apex.valid();  // rule III: f split 1:3 first
            left += split ? (on.n == 1 ? 1 : 0) : -1;
            if (on.n == 1) {
                // (u, v) became (u, x, v): x (or the rule-III vertex) between them in the curve
                const Vert u = vs[0] == on.apex ? vs[1] : vs[0], v = vs[2] == on.apex ? vs[1] : vs[2];
                for (std::size_t i = 0; i + 1 < curve.size(); ++i)
                    if ((curve[i] == u && curve[i + 1] == v) || (curve[i] == v && curve[i + 1] == u)) {
                        curve.insert(curve.begin() + static_cast<std::ptrdiff_t>(i) + 1, r.apex);
                        break;
                    }
            } else {
                const auto it = std::find(curve.begin(), curve.end(), on.middle);
                if (r.apex.valid()) *it = r.apex;  // rule III: the split vertex replaces the middle one
                else curve.erase(it);
            }
            ++res.steps;
            moved = true;
            break;
        }
        if (!moved) return fail("zipper: every face of p left waits (not shellable from the moving arc)");
    }
    if (left != 0) return fail("zipper: the moving arc reached the stationary one with faces of p left");
    // the curve now runs along the stationary arc only
    for (std::size_t i = 0; i + 1 < curve.size(); ++i)
        if (emb.arc_of(m.find_edge(curve[i], curve[i + 1])) != stationary) return fail("zipper: the curve left both arcs");
    emb.set_arc_ends(moving, Edge{}, Edge{});
    emb.set_patch_anchor(p, HalfFace{});
    return res;
}

}  // namespace hexc
