// The embedding update of the pillow-patch collapse, the zipper (paper Sec. 5.3): see collapse_embedding.hpp.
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
    const auto& f = local::face_vert[lf_of(h)];  // the face's edges, read off its tet (no star search)
    std::array<int, 3> touches{};                 // arc edges at each corner
    for (int i = 0; i < 3; ++i)
        if (emb.arc_of(m.edge(tet_of(h), local::edge_of[f[i]][f[(i + 1) % 3]])) == a)
            ++r.n, ++touches[i], ++touches[(i + 1) % 3];
    for (int i = 0; i < 3; ++i) {
        if (r.n == 1 && touches[i] == 0) r.apex = vs[i];
        if (r.n == 2 && touches[i] == 2) r.middle = vs[i];
    }
    return r;
}

}  // namespace

CollapseEmbeddingResult collapse_pillow_patch_embedding(TetMesh& m, Embedding& emb, Patch p, Arc moving,
                                                        ShiftStats& st, DirtyVerts& dirty, bool shrink) {
    CollapseEmbeddingResult res;
    auto refuse = [&](ShiftRefusal why, const char* because = nullptr) {
        res.why = why;
        if (because) res.stage = because;
        return res;
    };
    auto fail = [&](const char* what) { return refuse(shift_detail::failed(res.stage, what)); };
    const Complex& cx = emb.complex();
    if (!p.valid() || p.v >= cx.n_patches() || !moving.valid() || moving.v >= cx.n_arcs() || !cx.alive(p) || !cx.alive(moving))
        return refuse(ShiftRefusal::bad_id);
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
    if (cx.arc_flags[moving.v] & kFixed) return refuse(ShiftRefusal::fixed_cell, "the moving arc is fixed");
    const auto boundary_arc = [&](Arc a) { return (cx.arc_flags[a.v] & flag_boundary) || m.is_boundary(emb.arc_first(a)); };
    if (boundary_arc(moving) && !boundary_arc(stationary))
        return refuse(ShiftRefusal::boundary_cell, "the moving arc is on the boundary, the stationary one is not");
    const bool boundary_patch = cx.is_boundary(p);
    if (boundary_arc(moving) != boundary_patch)  // A.1
        return refuse(ShiftRefusal::boundary_cell, "a boundary arc moves across boundary faces only");
    // fixed patches: features and critical ones off the boundary (boundary patches are critical too, and
    // the MC3D samples mark every boundary face a feature: on the boundary they only stay there, A.1)
    const auto fixed_patch = [&](Patch q) {
        return (cx.patch_flags[q.v] & (flag_feature | flag_critical)) && !cx.is_boundary(q);
    };
    if (fixed_patch(p)) return refuse(ShiftRefusal::fixed_cell, "p is a feature or critical patch");
    // the patches dragged along: at least one (the last successors), none fixed; on the boundary the other
    // boundary patch is the last successor of every step (A.1)
    int others = 0;
    for (const Patch q : cx.arc_patches[moving.v]) {
        if (q == p) continue;
        ++others;
        if (fixed_patch(q))
            return refuse(ShiftRefusal::fixed_cell, "a feature or critical patch at the moving arc would have to follow it");
        if (cx.is_boundary(q) && !boundary_patch)
            return refuse(ShiftRefusal::fixed_cell, "a boundary patch at the moving arc would have to follow it inward");
    }
    if (others == 0) return refuse(ShiftRefusal::not_supported, "the moving arc bounds p only");
    if (shrink) shrink_pillow_patch(m, emb, p, moving, st);  // fewer faces, fewer shifts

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
    const std::size_t initial = faces.size();
    std::int64_t left = static_cast<std::int64_t>(initial);
    // membership of the curve, by vertex id (refinement only appends vertices)
    std::vector<std::uint8_t> on_curve;
    auto mark = [&](Vert v, bool on) {
        if (v.v >= on_curve.size()) on_curve.resize(std::max<std::size_t>(v.v + 1, 2 * on_curve.size()), 0);
        on_curve[v.v] = on ? 1 : 0;
    };
    auto curve_has = [&](Vert v) { return v.v < on_curve.size() && on_curve[v.v] != 0; };
    for (const Vert v : curve) mark(v, true);
    // scan from the last step's place: the next shiftable face is nearly always next to it
    std::size_t hint = 0;
    shift_detail::Wheel wh;
    std::vector<HalfFace> at;
    for (std::size_t guard = 0;; ++guard) {
        // every step takes one face off p (a rule-III split adds at most one): bounded by p's initial size
        if (guard > 4 * initial + 4096) return fail("zipper: p does not shrink");
        bool moving_left = false, moved = false;
        const std::size_t n_edges = curve.size() - 1;
        for (std::size_t k = 0; k < n_edges && !moved; ++k) {
            const std::size_t i = (hint + k) % n_edges;
            const Edge g = m.find_edge(curve[i], curve[i + 1]);
            if (!g.valid() || emb.arc_of(g) != moving) continue;
            moving_left = true;
            wh.load(m, g);
            at.clear();
            for (int q = 0; q < wh.n_faces(); ++q)
                if (emb.patch_of(wh.any(q)) == p) at.push_back(wh.any(q));
            for (const HalfFace f : at) {
                const FaceOnArc on = face_on_arc(m, emb, f, moving);
                if (on.n == 0 || on.n == 3) continue;
                if (on.n == 1 && curve_has(on.apex)) continue;
                // over a vertex that is also on the stationary arc (the curve touches it there): later, from
                // the faces beside it
                if (on.n == 2 && emb.arc_edges_at(on.middle) != 2) continue;
                const ArcPatchShiftResult r = shift_detail::arc_patch_shift_beside(m, emb, moving, f, stationary, st, dirty);
                if (!r.ok()) {
                    if (res.steps == 0 && r.why != ShiftRefusal::refinement_failed) return refuse(r.why, r.stage);
                    return fail(r.stage ? r.stage : "zipper: an ARCPATCHSHIFT was refused after the first");
                }
                const bool split = on.n == 1 ? r.apex != on.apex : r.apex.valid();  // rule III: f split 1:3 first
                left += split ? (on.n == 1 ? 1 : 0) : -1;
                if (on.n == 1) {
                    // g = (curve[i], curve[i + 1]) became (curve[i], x, curve[i + 1]), x = the apex or the
                    // rule-III vertex
                    curve.insert(curve.begin() + static_cast<std::ptrdiff_t>(i) + 1, r.apex);
                    mark(r.apex, true);
                } else {
                    const auto it = std::find(curve.begin(), curve.end(), on.middle);
                    mark(on.middle, false);
                    if (r.apex.valid()) *it = r.apex, mark(r.apex, true);  // rule III: the split vertex replaces it
                    else curve.erase(it);
                }
                ++res.steps;
                hint = i > 0 ? i - 1 : 0;
                moved = true;
                break;
            }
        }
        if (!moving_left) break;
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
