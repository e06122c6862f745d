// NODEMERGE: a node moved along its arc's end edge by collapsing that edge in the tet mesh, where the
// collapse keeps the embedding valid without any refinement (see shift.hpp).
#include <algorithm>
#include <cmath>

#include "core/predicates.hpp"
#include "mesh/ops.hpp"
#include "remesh/remesh.hpp"
#include "shift/detail.hpp"
#include "shift/shift.hpp"

namespace hexc {

using local::edge_of;
using shift_detail::star_quality;
using shift_detail::StarCorners;
using shift_detail::tet_quality;

namespace {

/// Curves whose geometry a merge must not move (features, singularities, critical links).
constexpr std::uint8_t kCurve = flag_feature | flag_singular | flag_critical;

/// Counts a refusal by its reason (ShiftStats::merge_refused) and returns `why`.
ShiftRefusal refused(ShiftStats& st, NodeMergeRefusal r, ShiftRefusal why) {
    ++st.merge_refused[static_cast<int>(r)];
    return why;
}

/// The arcs, patches and blocks whose images touch vertex x, each sorted and unique.
struct CellsAt {
    std::vector<std::uint32_t> arcs, patches, blocks;
    void gather(const TetMesh& m, const Embedding& emb, const std::vector<Tet>& star, Vert x) {
        arcs.clear(), patches.clear(), blocks.clear();
        for (const Tet t : star) {
            const int lx = m.local_vert(t, x);
            if (emb.block_of(t).valid()) blocks.push_back(emb.block_of(t).v);
            for (int i = 0; i < 4; ++i) {
                if (i == lx) continue;
                if (const Arc a = emb.arc_of(m.edge(t, edge_of[lx][i])); a.valid()) arcs.push_back(a.v);
                if (const Patch p = emb.patch_of(hf(t, i)); p.valid()) patches.push_back(p.v);  // face i holds x
            }
        }
        for (auto* v : {&arcs, &patches, &blocks}) {
            std::sort(v->begin(), v->end());
            v->erase(std::unique(v->begin(), v->end()), v->end());
        }
    }
};

/// Whether every element of the sorted sets a ∩ b is in the sorted set `at_e`.
bool common_within(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b,
                   const std::vector<std::uint32_t>& at_e) {
    std::vector<std::uint32_t> both;
    std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
    return std::includes(at_e.begin(), at_e.end(), both.begin(), both.end());
}

/// Whether every boundary face and every feature-patch face at v that survives the collapse of (v, w)
/// (those without w) has w in its plane up to a relative 1e-10: the domain's surface and the feature
/// surfaces then keep their shape when v moves onto w.
bool kept_faces_stay_flat(const TetMesh& m, const Embedding& emb, const std::vector<Tet>& star, Vert v, Vert w) {
    const Complex& cx = emb.complex();
    const Vec3 pv = m.pos(v), pw = m.pos(w);
    for (const Tet t : star) {
        const int lv = m.local_vert(t, v), lw = m.local_vert(t, w);
        for (int lf = 0; lf < 4; ++lf) {
            if (lf == lv || (lw >= 0 && lf != lw)) continue;  // faces through w vanish
            const HalfFace h = hf(t, lf);
            const Patch p = emb.patch_of(h);
            if (m.opp(h).valid() && !(p.valid() && (cx.patch_flags[p.v] & flag_feature))) continue;
            Vec3 q[2];
            int k = 0;
            for (int i = 0; i < 4; ++i)
                if (i != lf && i != lv) q[k++] = m.pos(m.vert(t, i));
            const Vec3 a = q[0] - pv, b = q[1] - pv, c = pw - pv;
            if (std::abs(a.cross(b).dot(c)) > 1e-10 * a.norm() * b.norm() * c.norm()) return false;
        }
    }
    return true;
}

/// The moving end of a merge, gathered once for every candidate target: its star, the cells at it, its
/// star's corners and the sliver floor (a quarter of min(its shape now, the de-refinement floor)).
struct MergeSource {
    Vert from;
    std::vector<Tet> star;
    CellsAt at;
    StarCorners sc;
    double floor_q = 0;
};

/// The shape half of a merge source (star, corners, floor); the cells come from gather_source_cells.
void gather_source_shape(const TetMesh& m, Vert from, MergeSource& src) {
    src.from = from;
    m.vert_star(from, src.star);
    src.sc.gather(m, src.star, from);
    src.floor_q = std::min(star_quality(m, src.sc, Vert{}), 1e-2) / 4;
}

/// The cell half: the cells at `from` and the kept-curve rules on them. Pre: gather_source_shape.
ShiftRefusal gather_source_cells(const TetMesh& m, const Embedding& emb, ShiftStats& st, MergeSource& src) {
    const Complex& cx = emb.complex();
    src.at.gather(m, emb, src.star, src.from);
    for (const std::uint32_t a : src.at.arcs)
        if (cx.arc_flags[a] & kCurve) return refused(st, NodeMergeRefusal::curve, ShiftRefusal::fixed_cell);
    for (const std::uint32_t p : src.at.patches)  // critical patches (boundary, feature): the flatness test
        if (cx.patch_flags[p] & flag_singular) return refused(st, NodeMergeRefusal::curve, ShiftRefusal::fixed_cell);
    return ShiftRefusal::none;
}

/// The target-independent merge rules for moving `from` (node `kept` on it, if any): kept curves
/// (features, singularities, critical links) and singular patches at `from` never move. none (and `src`
/// filled), or the refusal (counted in st).
ShiftRefusal prepare_source(const TetMesh& m, const Embedding& emb, Vert from, Node kept, ShiftStats& st,
                            MergeSource& src) {
    const Complex& cx = emb.complex();
    if (kept.valid() && (cx.node_flags[kept.v] & kCurve)) return refused(st, NodeMergeRefusal::curve, ShiftRefusal::fixed_cell);
    gather_source_shape(m, from, src);
    return gather_source_cells(m, emb, st, src);
}

/// The rules of node_merge (shift.hpp) that depend on the target, for collapsing the edge (from, to) of
/// arc a0 (invalid: an edge on no arc) from onto `to`. Every boundary or feature-surface face at `from`
/// must stay in its plane (`to` in it, up to rounding). No pinch: a cell whose closure holds both ends must
/// contain e (else they merge inside it without an edge between them); the cells at e are a0, the patches
/// of faces at e, the blocks of its ring. No sliver: from's star moved onto `to` no worse than the floor,
/// nor than `stop` (a better candidate's). none, or the refusal (counted in st); `quality` (optional)
/// gets the worst shape of the moved star.
ShiftRefusal check_target(const TetMesh& m, const Embedding& emb, const MergeSource& src, Arc a0, Vert to, ShiftStats& st,
                          double stop = -1e300, double* quality = nullptr, bool shape = true) {
    const Vert from = src.from;
    if (!kept_faces_stay_flat(m, emb, src.star, from, to))
        return refused(st, NodeMergeRefusal::not_flat, ShiftRefusal::fixed_cell);
    std::vector<Tet> star_to;
    m.vert_star(to, star_to);
    CellsAt at_to, at_e;
    at_to.gather(m, emb, star_to, to);
    if (a0.valid()) at_e.arcs.push_back(a0.v);
    for (const Tet t : src.star) {
        const int lf = m.local_vert(t, from), lt = m.local_vert(t, to);
        if (lt < 0) continue;
        if (emb.block_of(t).valid()) at_e.blocks.push_back(emb.block_of(t).v);
        for (int i = 0; i < 4; ++i)
            if (i != lf && i != lt && emb.patch_of(hf(t, i)).valid()) at_e.patches.push_back(emb.patch_of(hf(t, i)).v);
    }
    for (auto* x : {&at_e.patches, &at_e.blocks}) {
        std::sort(x->begin(), x->end());
        x->erase(std::unique(x->begin(), x->end()), x->end());
    }
    if (!common_within(src.at.arcs, at_to.arcs, at_e.arcs) || !common_within(src.at.patches, at_to.patches, at_e.patches) ||
        !common_within(src.at.blocks, at_to.blocks, at_e.blocks))
        return refused(st, NodeMergeRefusal::pinch, ShiftRefusal::overlap);
    if (!shape) return ShiftRefusal::none;
    const double bar = std::max(src.floor_q, stop);
    const double q = star_quality(m, src.sc, to, bar);
    if (q < bar) return refused(st, NodeMergeRefusal::sliver, ShiftRefusal::overlap);
    if (quality) *quality = q;
    return ShiftRefusal::none;
}

/// Both stages of the merge rules for moving `from` (node `kept` on it) onto `to` along a0's edge.
ShiftRefusal check_merge(const TetMesh& m, const Embedding& emb, Arc a0, Vert from, Vert to, Node kept, ShiftStats& st) {
    MergeSource src;
    const ShiftRefusal why = prepare_source(m, emb, from, kept, st, src);
    return why != ShiftRefusal::none ? why : check_target(m, emb, src, a0, to, st);
}

// ---- the merge at an inner point of e --------------------------------------------------------------
//
// Why: the plain merge puts the merged vertex at an end of e, and where one end's star would invert there
// (a sliver refusal) the arc collapse falls back to NODEARCPATCHSHIFT, whose refinement around the node
// makes the next step's merge fail again: the compounding of issue 4. The collapse's topology is the same
// for every point of e, and any point in the kernels of both ends' links keeps every tet positive — the
// ends themselves are the two extremes. (Relocating the slivers' free corners first was tried: on
// fuzz_collapse --seed 1 --only 5, 51 of 54 refused merges had no free corner on their inverted tets — they
// are the node's arc and patch vertices — and it rescued none.)

/// Worst shape of the star gathered in sc with its centre at p, the tets holding `skip` left out (they
/// vanish with the edge); the scan ends once below `stop`.
double star_quality_at(const StarCorners& sc, Vert skip, const Vec3& p, double stop) {
    double worst = 1e300;
    for (std::size_t k = 0; k < sc.ids.size() && worst >= stop; ++k) {
        const auto& id = sc.ids[k];
        if (id[0] == skip || id[1] == skip || id[2] == skip || id[3] == skip) continue;
        std::array<Vec3, 4> q = sc.pos[k];
        q[sc.lv[k]] = p;
        worst = std::min(worst, tet_quality(q[0], q[1], q[2], q[3]));
    }
    return worst;
}

/// Where w goes before v collapses onto it: the point, w's chart coordinates there (one chart), and what
/// to restore if the collapse is refused.
struct InnerPoint {
    Vert w;
    Vec3 p, uvw, old_pos;
    std::vector<Tet> star_w;
    std::vector<Vec3> old_uvw;  ///< w's corner in each tet of star_w
    void undo(TetMesh& m) const {
        m.vert_pos[w.v] = old_pos;
        for (std::size_t i = 0; i < star_w.size(); ++i) m.tet_uvw[4 * star_w[i].v + m.local_vert(star_w[i], w)] = old_uvw[i];
    }
};

/// Whether a merge of v and w may put the merged vertex off the line of e: neither end on the boundary
/// or on a feature surface (their planes would have to hold the point).
bool free_to_leave_line(const TetMesh& m, const Complex& cx, const MergeSource& sv, const MergeSource& sw) {
    if (m.is_boundary(sv.from) || m.is_boundary(sw.from)) return false;
    for (const MergeSource* x : {&sv, &sw})
        for (const std::uint32_t p : x->at.patches)
            if (cx.patch_flags[p] & flag_feature) return false;
    return true;
}

/// Plans the merge of e = (v, w) of arc a0 (node n at v; `other` at w, or invalid) with the merged vertex
/// at a point p other than the two ends: the rules of both plain directions but the shape (no kept curve
/// at either end, every boundary and feature-surface face at either end keeping the other end in its
/// plane — so every point of e too —, no pinch), and both stars with their centre at p no worse than the
/// lower sliver floor of the two ends. p: the best of e's inner sixteenths (midpoint first); where
/// neither end is on the boundary or a feature surface, then a pattern search off the line (the worst
/// tet's volume gradient, the axes; halving steps), inside star(w). star(w) must be one chart: w's
/// coordinates at p come from e's chart segment on the line (remesh::chart_on_segment), else from the
/// affine chart map of the tet of star(w) holding p (remesh::chart_point_in); star(w) is then checked
/// exactly positive at p in space and chart, and collapse_edge checks v's moved tets when the caller
/// commits. Whether such a point exists. Cost O(|star(v)| + |star(w)|) per candidate point.
bool plan_inner_merge(const TetMesh& m, const Embedding& emb, Arc a0, Vert v, Vert w, Node n, Node other, Edge e,
                      InnerPoint& out) {
    ShiftStats scratch;  // the plain tries counted the refusals
    MergeSource sv, sw;
    if (prepare_source(m, emb, v, n, scratch, sv) != ShiftRefusal::none ||
        prepare_source(m, emb, w, other, scratch, sw) != ShiftRefusal::none ||
        check_target(m, emb, sv, a0, w, scratch, -1e300, nullptr, false) != ShiftRefusal::none ||
        check_target(m, emb, sw, a0, v, scratch, -1e300, nullptr, false) != ShiftRefusal::none ||
        !remesh::one_chart(m, sw.star))
        return false;
    const double bar = std::min(sv.floor_q, sw.floor_q);
    const Vec3 pv = m.pos(v), pw = m.pos(w);
    auto shape = [&](const Vec3& p, double stop) {
        return std::min(star_quality_at(sv.sc, w, p, stop), star_quality_at(sw.sc, v, p, stop));
    };
    // on the line: the midpoint first, then outwards in sixteenths (the first of equals wins)
    double best_q = -1e300, best_s = 0.5;
    for (int k = 0; k < 15; ++k) {
        const double s = (8 + (k % 2 ? -1 : 1) * ((k + 1) / 2)) / 16.0;
        const double q = shape(pw + s * (pv - pw), best_q);
        if (q > best_q) best_q = q, best_s = s;
    }
    const Tet t0 = tet_of(m.edge_hf[e.v]);
    const Vec3 uw = m.tet_uvw[4 * t0.v + m.local_vert(t0, w)], uv = m.tet_uvw[4 * t0.v + m.local_vert(t0, v)];
    Vec3 p = pw + best_s * (pv - pw), u = remesh::chart_on_segment(uw, uv, best_s);
    if (best_q < bar) {
        if (!free_to_leave_line(m, emb.complex(), sv, sw)) return false;
        // off the line: the star(w) tet that holds a point charts it
        std::vector<std::pair<std::array<Vec3, 4>, std::array<Vec3, 4>>> cells;
        for (const Tet t : sw.star) {
            std::array<Vec3, 4> x, c;
            for (int i = 0; i < 4; ++i) x[i] = m.pos(m.vert(t, i)), c[i] = m.tet_uvw[4 * t.v + i];
            cells.emplace_back(x, c);
        }
        auto chart_at = [&](const Vec3& q, Vec3& cu) {
            for (const auto& [x, c] : cells)
                if (remesh::chart_point_in(x, c, q, cu)) return true;
            return false;
        };
        const double len = (pv - pw).norm();
        double q = best_q, step = 0.25 * len;
        // on past the floor while it gains: a point just above it would leave the next operator a sliver
        for (int it = 0; it < 60 && step > 1e-3 * len; ++it) {
            Vec3 best_p = p;
            double best = q;
            for (int k = 0; k < 6; ++k) {
                Vec3 d = Vec3::Zero();
                d[k / 2] = k % 2 ? -step : step;
                const double qc = shape(p + d, best);
                Vec3 cu;
                if (qc > best && chart_at(p + d, cu)) best = qc, best_p = p + d;
            }
            if (best > q) p = best_p, q = best;
            else step *= 0.5;
        }
        if (q < bar || !chart_at(p, u)) return false;
    }
    out.w = w;
    out.p = p;
    out.uvw = u;
    out.old_pos = pw;
    out.star_w = sw.star;
    out.old_uvw.clear();
    for (const Tet t : sw.star) {
        std::array<Vec3, 4> x, c;
        for (int i = 0; i < 4; ++i) x[i] = m.pos(m.vert(t, i)), c[i] = m.tet_uvw[4 * t.v + i];
        const int lw = m.local_vert(t, w);
        out.old_uvw.push_back(c[lw]);
        x[lw] = out.p, c[lw] = out.uvw;
        if (orient3d(x[0], x[1], x[2], x[3]) <= 0 || orient3d(c[0], c[1], c[2], c[3]) <= 0) return false;
    }
    return true;
}

/// Collapses e from `from` onto `to` under the embedding's node-merge permission; the node tags are the
/// caller's. Whether the mesh took it (a refusal changes nothing).
bool collapse_merging(TetMesh& m, Embedding& emb, Edge e, Vert from) {
    emb.permit_node_merge(e, from);
    const bool ok = collapse_edge(m, e, from, /*charts_positive=*/true).ok();
    emb.clear_node_merge();
    return ok;
}

/// Moves src.from (no node) onto the best of `to` (its neighbours; the first of equals) by a collapse
/// that keeps the embedding valid on its own (check_merge's rules, the embedding's veto). Pre:
/// gather_source_shape(src.from). Whether it did.
bool merge_onto_best(TetMesh& m, const Embedding& emb, const std::vector<Vert>& to, MergeSource& src,
                     ShiftStats& scratch) {
    const Vert v = src.from;
    bool cells = false;
    Vert best;
    Edge best_e;
    double best_q = -1e300;
    for (const Vert w : to) {
        // the shape first: it is what refuses nearly every candidate, and it is cheap on gathered corners
        const double bar = std::max(src.floor_q, best_q);
        if (star_quality(m, src.sc, w, bar) < bar) continue;
        if (!cells && gather_source_cells(m, emb, scratch, src) != ShiftRefusal::none) return false;
        cells = true;
        const Edge e = m.find_edge(v, w);
        double q = 0;
        if (e.valid() && check_target(m, emb, src, emb.arc_of(e), w, scratch, best_q, &q) == ShiftRefusal::none &&
            q > best_q)
            best = w, best_e = e, best_q = q;
    }
    return best.valid() && collapse_edge(m, best_e, v, /*charts_positive=*/true).ok();
}

}  // namespace

std::uint32_t shrink_pillow_patch(TetMesh& m, Embedding& emb, Patch p, Arc moving, ShiftStats& st) {
    const Complex& cx = emb.complex();
    if (!p.valid() || p.v >= cx.n_patches() || !moving.valid() || moving.v >= cx.n_arcs()) return 0;
    if (cx.arc_flags[moving.v] & kCurve) return 0;
    ShiftStats scratch;  // the shrink's refusals are no node-merge refusals
    MergeSource src;
    std::uint32_t merged = 0;
    std::vector<HalfFace> faces;
    std::vector<Vert> verts, to, path;
    std::vector<Edge> edges;
    // each pass takes p's interior vertices onto their neighbours in p, then the moving arc's inner
    // vertices along it; every success removes faces of p, so the passes end
    for (int pass = 0; pass < 3; ++pass) {
        const std::uint32_t before = merged;
        emb.patch_halffaces(m, p, faces);
        verts.clear();
        for (const HalfFace h : faces)
            for (const Vert v : m.hf_verts(h)) verts.push_back(v);
        std::sort(verts.begin(), verts.end());
        verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
        for (const Vert v : verts) {
            if (!m.alive(v) || emb.on_arc(v) || emb.node_of(v).valid()) continue;
            // v's neighbours across p's faces (v is inside p: every patch face at v is p's)
            gather_source_shape(m, v, src);
            to.clear();
            for (const Tet t : src.star) {
                const int lv = m.local_vert(t, v);
                for (int lf = 0; lf < 4; ++lf) {
                    if (lf == lv || !emb.patch_of(hf(t, lf)).valid()) continue;
                    for (int i = 0; i < 4; ++i)
                        if (i != lf && i != lv) to.push_back(m.vert(t, i));
                }
            }
            std::sort(to.begin(), to.end());
            to.erase(std::unique(to.begin(), to.end()), to.end());
            if (merge_onto_best(m, emb, to, src, scratch)) ++merged;
        }
        // the moving arc: an inner vertex goes to one of its two neighbours along the arc (the path
        // loses that vertex, the rest stays in order)
        if (!emb.arc_path(m, moving, edges, path)) break;
        for (std::size_t i = 1; i + 1 < path.size();) {
            to.assign({path[i - 1], path[i + 1]});
            gather_source_shape(m, path[i], src);
            if (merge_onto_best(m, emb, to, src, scratch)) {
                ++merged;
                path.erase(path.begin() + static_cast<std::ptrdiff_t>(i));
            } else {
                ++i;
            }
        }
        if (merged == before) break;
    }
    st.patch_merges += merged;
    return merged;
}

std::uint32_t shrink_arc(TetMesh& m, Embedding& emb, Arc a, ShiftStats& st) {
    const Complex& cx = emb.complex();
    if (!a.valid() || a.v >= cx.n_arcs() || (cx.arc_flags[a.v] & kCurve)) return 0;
    ShiftStats scratch;  // the shrink's refusals are no node-merge refusals
    MergeSource src;
    std::vector<Edge> edges;
    std::vector<Vert> path, to;
    std::uint32_t merged = 0;
    if (!emb.arc_path(m, a, edges, path)) return 0;
    // an inner vertex goes to one of its two neighbours along the arc (the path loses it, the rest stays
    // in order); the ends are nodes and never move
    for (std::size_t i = 1; i + 1 < path.size();) {
        to.assign({path[i - 1], path[i + 1]});
        gather_source_shape(m, path[i], src);
        bool ok = merge_onto_best(m, emb, to, src, scratch);
        // else at an inner point of an edge to a neighbour that is no node (it slides there)
        for (const Vert y : to) {
            if (ok || emb.node_of(y).valid()) continue;
            const Edge e = m.find_edge(path[i], y);
            InnerPoint ip;
            if (!e.valid() || !plan_inner_merge(m, emb, a, path[i], y, Node{}, Node{}, e, ip)) continue;
            remesh::place_vertex(m, ip.star_w, y, ip.p, ip.uvw);
            ok = collapse_edge(m, e, path[i], /*charts_positive=*/true).ok();
            if (!ok) ip.undo(m);
        }
        if (ok) {
            ++merged;
            path.erase(path.begin() + static_cast<std::ptrdiff_t>(i));
        } else {
            ++i;
        }
    }
    if (merged > 0) emb.refresh_arc_ends(m, a);
    st.arc_merges += merged;
    return merged;
}

ShiftRefusal node_merge(TetMesh& m, Embedding& emb, Node n, Edge e, ShiftStats& st) {
    const Complex& cx = emb.complex();
    if (!n.valid() || n.v >= cx.n_nodes() || !m.alive(e)) return ShiftRefusal::bad_id;
    const Vert v = emb.node_vert(n);
    if (!v.valid() || (m.edge_v(e, 0) != v && m.edge_v(e, 1) != v)) return ShiftRefusal::not_incident;
    const Vert w = m.edge_v(e, 0) == v ? m.edge_v(e, 1) : m.edge_v(e, 0);
    const Arc a0 = emb.arc_of(e);
    if (!a0.valid()) return ShiftRefusal::not_supported;
    if (cx.arc_node[a0.v][0] == cx.arc_node[a0.v][1]) return ShiftRefusal::not_supported;  // a loop
    const int end0 = cx.arc_node[a0.v][0] == n ? 0 : cx.arc_node[a0.v][1] == n ? 1 : -1;
    if (end0 < 0 || (end0 == 0 ? emb.arc_first(a0) : emb.arc_last(a0)) != e) return ShiftRefusal::not_incident;
    // onto: the arc's last edge, w holds its other node, and the two nodes merge there
    const Node other = emb.node_of(w);
    const bool onto = other.valid();
    if (onto && cx.arc_node[a0.v][1 - end0] != other) return ShiftRefusal::not_supported;
    if (cx.arc_flags[a0.v] & kCurve) return refused(st, NodeMergeRefusal::curve, ShiftRefusal::fixed_cell);
    auto done = [&] {
        if (onto) emb.set_arc_ends(a0, Edge{}, Edge{});
        else emb.refresh_arc_ends(m, a0);
        ++st.node_merges;
        return ShiftRefusal::none;
    };
    // v onto w: the node moves. It goes to w first, so the collapse's anchor repairs find n's arcs in star(w).
    auto v_onto_w = [&] {
        if (onto) emb.tags().vert[v.v] = NONE, emb.set_node_vert(n, w);
        else emb.move_node(n, w);
        if (collapse_merging(m, emb, e, v)) {
            if (onto) emb.set_node_vert(n, Vert{});  // the connectivity update merges n into `other`
            return true;
        }
        emb.move_node(n, v);  // w's tag: cleared if it was n's, else (onto) the other node's stays
        return false;
    };
    const std::uint64_t slivers = st.merge_refused[static_cast<int>(NodeMergeRefusal::sliver)];
    ShiftRefusal why = check_merge(m, emb, a0, v, w, n, st);
    if (why == ShiftRefusal::none) {
        if (v_onto_w()) return done();
        why = refused(st, NodeMergeRefusal::mesh, ShiftRefusal::overlap);
    }
    // w onto v: the arc vertex (onto: the other node) comes to the node, which stays
    if (check_merge(m, emb, a0, w, v, other, st) == ShiftRefusal::none) {
        if (onto) emb.tags().vert[w.v] = NONE, emb.set_node_vert(other, v);
        if (collapse_merging(m, emb, e, w)) {
            if (onto) emb.tags().vert[v.v] = other.v, emb.set_node_vert(n, Vert{});
            return done();
        }
        if (onto) emb.tags().vert[w.v] = other.v, emb.set_node_vert(other, w);
        why = refused(st, NodeMergeRefusal::mesh, ShiftRefusal::overlap);
    }
    // an end's star would invert: the merged vertex at an inner point of e (w slides there, v onto it)
    if (st.merge_refused[static_cast<int>(NodeMergeRefusal::sliver)] == slivers) return why;
    InnerPoint ip;
    if (!plan_inner_merge(m, emb, a0, v, w, n, other, e, ip)) return why;
    remesh::place_vertex(m, ip.star_w, w, ip.p, ip.uvw);
    if (v_onto_w()) {
        ++st.merges_inside;
        return done();
    }
    ip.undo(m);
    return refused(st, NodeMergeRefusal::mesh, ShiftRefusal::overlap);
}

}  // namespace hexc
