#include "build/build_complex.hpp"

#include "build/split_blocks.hpp"
#include "complex/critical.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/str.hpp"
#include "param/charts.hpp"
#include "param/singular.hpp"

namespace hexc {

namespace {

constexpr const char* kAxisName[3] = {"u", "v", "w"};

[[noreturn]] void fail(const std::string& msg) { throw BuildError(msg); }

std::string uvw_str(const Vec3Q& x) { return to_string(x); }

/// "tet 17 face 2 (vertices 1 2 3)": names a face by the half-face the builder looked at.
std::string face_str(const TetMesh& m, HalfFace h) { return face_name(m, h); }

std::string edge_str(const TetMesh& m, Edge e) { return edge_name(m, e); }

bool live_hf(const TetMesh& m, HalfFace h) { return h.valid() && m.alive(tet_of(h)); }

/// Per block axis: -1 at the box's low plane, +1 at its high plane, 0 strictly inside.
std::array<int, 3> box_side(const Vec3Q& x, const Vec3Q& lo, const Vec3Q& hi) {
    std::array<int, 3> s{};
    for (int k = 0; k < 3; ++k) s[k] = x[k] == lo[k] ? -1 : x[k] == hi[k] ? 1 : 0;
    return s;
}

/// The two axes other than `a`, lower first.
std::array<int, 2> other_axes(int a) { return {a == 0 ? 1 : 0, a == 2 ? 1 : 2}; }

/// One mesh edge on a patch boundary, directed along halfpatch 0's cycle, with its ends in block 0's chart.
struct BoundaryEdge {
    Vert from, to;
    Edge e;
    Vec3Q from_uvw, to_uvw;
};

Vec3Q minus(const Vec3Q& a, const Vec3Q& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

/// Axis-aligned direction of d, or Dir::none when d is zero or spans more than one axis.
Dir axis_dir(const Vec3Q& d) {
    Dir out = Dir::none;
    for (int k = 0; k < 3; ++k) {
        if (sgn(d[k]) == 0) continue;
        if (out != Dir::none) return Dir::none;
        out = make_dir(k, sgn(d[k]) < 0);
    }
    return out;
}

/// Sign of det(q1-q0, q2-q0, q3-q0), exact. The doubles d (q rounded) decide when the determinant is
/// far from zero: each coordinate is off by at most half an ulp of the largest magnitude M, so the
/// differences are off by < 3 ε M and the determinant by < ~250 ε M³; evaluating it in double adds
/// < ~250 ε M³ more. Below the (generous) bound 4096 ε M³ the rationals decide. Cost: O(1); rational arithmetic only for near-flat tets.
int orient_exact(const Vec3Q* q, const Vec3* d) {
    double big = 0.0;
    for (int i = 0; i < 4; ++i) big = std::max(big, d[i].cwiseAbs().maxCoeff());
    const double det = det3(d[0], d[1], d[2], d[3]);
    if (std::isfinite(det) && std::abs(det) > 4096 * std::numeric_limits<double>::epsilon() * big * big * big)
        return det > 0 ? 1 : -1;
    std::array<Vec3Q, 3> e;
    for (int i = 0; i < 3; ++i) e[i] = minus(q[i + 1], q[0]);
    const mpq_class x = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                        e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                        e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
    return sgn(x);
}

/// A toroidal or self-adjacent block found by the builder, with where to cut it (split_blocks.hpp).
struct SplitRequest : BuildError {
    using BuildError::BuildError;
    bool toroidal = false;
    bool vertex_only = false;  ///< self-adjacent only at vertices (arcs, nodes): no wall has the block on both sides
    Block block;
    std::vector<Tet> tets;
    SplitPlan plan;
};

class Builder {
public:
    /// `owned`: exact charts moved in (then in.exact_uvw is ignored), or empty.
    Builder(Model& md, const BuildInput& in, std::vector<Vec3Q> owned, bool split)
        : md_(md), m_(md.mesh), cx_(md.cx), emb_(md.emb), in_(in), uvw_(std::move(owned)), split_(split) {}

    void run() {
        mark_walls();
        mark_features();
        load_charts();
        check_tet_charts();
        find_transitions_and_singularities();
        make_features_consistent();
        count_edge_walls();
        check_singular_edges_on_walls();
        flood_blocks();
        check_wall_sides();
        check_vertex_charts();
        for (std::uint32_t b = 0; b < cx_.n_blocks(); ++b) classify_block(Block{b});
        mark_junction_arc_edges();
        index_vertex_arc_edges();
        make_nodes();
        check_arc_edge_sectors();
        check_node_sectors();
        make_arcs();
        make_patches();
        for (std::uint32_t p = 0; p < cx_.n_patches(); ++p) set_patch_transition(Patch{p});
        for (std::uint32_t p = 0; p < cx_.n_patches(); ++p) make_patch_cycle(Patch{p});
        for (std::uint32_t b = 0; b < cx_.n_blocks(); ++b) make_block_frame(Block{b});
        embed();
        write_block_charts();
    }

    /// The exact block charts (4 per tet slot), moved out after run() (after a SplitRequest: the charts,
    /// each tet flooded so far in its block's chart).
    std::vector<Vec3Q> take_block_uvw() { return std::move(uvw_); }
    [[nodiscard]] const std::vector<Edge>& feature_edges() const { return feature_edges_; }
    [[nodiscard]] const std::vector<Vert>& feature_verts() const { return feature_verts_; }
    [[nodiscard]] std::uint32_t n_derived_edges() const { return n_derived_edges_; }
    [[nodiscard]] std::uint32_t n_derived_verts() const { return n_derived_verts_; }

private:
    // ---------------------------------------------------------------- charts
    /// uvw of corner lv of t in its block's chart (exact). Before flood_blocks: the tet's own chart.
    [[nodiscard]] const Vec3Q& block_uvw(Tet t, int lv) const { return uvw_[4 * t.v + lv]; }

    // ---------------------------------------------------------------- step 1: input
    void mark_face_wall(HalfFace h) {
        hf_wall_[h.v] = 1;
        if (m_.opp(h).valid()) hf_wall_[m_.opp(h).v] = 1;
    }

    /// Post: hf_wall_ marks both half-faces of every given wall and every boundary half-face.
    void mark_walls() {
        hf_wall_.assign(4 * std::size_t{m_.tet_capacity()}, 0);
        for (std::size_t i = 0; i < in_.walls.size(); ++i) {
            const HalfFace h = in_.walls[i];
            if (!live_hf(m_, h)) fail(str("wall ", i, ": half-face ", h.v, " is not a half-face of a live tet"));
            mark_face_wall(h);
        }
        for (std::size_t i = 0; i < in_.wall_triangles.size(); ++i) {
            const auto& q = in_.wall_triangles[i];
            const std::string name = str("wall face ", i, " (vertices ", q[0].v, ' ', q[1].v, ' ', q[2].v, ')');
            for (const Vert v : q)
                if (!m_.alive(v)) fail(str(name, ": vertex ", v.v, " is not a live vertex"));
            const HalfFace h = find_face(m_, q[0], q[1], q[2]);
            if (!h.valid()) fail(str(name, " is not a mesh face"));
            mark_face_wall(h);
        }
        for (std::uint32_t t = 0; t < m_.tet_capacity(); ++t)
            if (m_.alive(Tet{t}))
                for (int lf = 0; lf < 4; ++lf)
                    if (m_.is_boundary(hf(Tet{t}, lf))) hf_wall_[4 * t + lf] = 1;
    }

    /// Post: per-element feature marks; every feature id names a live element.
    void mark_features() {
        vert_feature_.assign(m_.vert_capacity(), 0);
        edge_feature_.assign(m_.edge_capacity(), 0);
        hf_feature_.assign(4 * std::size_t{m_.tet_capacity()}, 0);
        for (std::size_t i = 0; i < in_.feature_verts.size(); ++i) {
            const Vert v = in_.feature_verts[i];
            if (!m_.alive(v)) fail(str("feature vertex ", i, ": ", v.v, " is not a live vertex"));
            vert_feature_[v.v] = 1;
        }
        for (std::size_t i = 0; i < in_.feature_edges.size(); ++i) {
            const Edge e = in_.feature_edges[i];
            if (!m_.alive(e)) fail(str("feature edge ", i, ": ", e.v, " is not a live edge"));
            edge_feature_[e.v] = 1;
        }
        for (std::size_t i = 0; i < in_.feature_faces.size(); ++i) {
            const HalfFace h = in_.feature_faces[i];
            if (!live_hf(m_, h)) fail(str("feature face ", i, ": half-face ", h.v, " is not a half-face of a live tet"));
            if (!hf_wall_[h.v]) fail(str("feature face ", i, ", ", face_str(m_, h), ", is not a wall"));
            hf_feature_[h.v] = 1;
            if (m_.opp(h).valid()) hf_feature_[m_.opp(h).v] = 1;
        }
    }

    // ---------------------------------------------------------------- step 2: charts
    /// Post: uvw_ holds the exact charts (moved in, given, or tet_uvw's doubles as rationals).
    void load_charts() {
        try {
            exact_given_ = !uvw_.empty() || !in_.exact_uvw.empty();
            if (uvw_.empty()) uvw_ = exact_charts(m_, in_.exact_uvw);
            else if (uvw_.size() != 4 * std::size_t{m_.tet_capacity()})
                fail(str("exact charts: ", uvw_.size(), " corner values for ", m_.tet_capacity(), " tet slots (4 per tet expected)"));
        } catch (const ParamError& e) {
            fail(e.what());
        }
        tet_moved_.assign(m_.tet_capacity(), 0);
    }

    /// Post: every tet is strictly positive in its exact chart, so face normals have a well-defined outside.
    void check_tet_charts() const {
        for (std::uint32_t t = 0; t < m_.tet_capacity(); ++t) {
            if (!m_.alive(Tet{t})) continue;
            const int o = orient_exact(&uvw_[4 * t], &m_.tet_uvw[4 * t]);
            if (o <= 0) fail(str("tet ", t, ": its chart is ", o == 0 ? "flat" : "inverted", " (UVW volume ", o == 0 ? "0" : "< 0", ")"));
        }
    }

    /// Post: tr_ holds every face transition (exact), sing_ every singular edge (REFERENCE-NOTES §2.2, §2.3).
    void find_transitions_and_singularities() {
        try {
            tr_ = face_transitions(m_, uvw_);
            sing_ = find_singular_edges(m_, uvw_, tr_);
        } catch (const ParamError& e) {
            fail(str(e.what(), exact_given_ ? "" : " [no exact charts were given, so tet_uvw's doubles were taken as exact: "
                                                   "rational charts rounded to double do not fit; pass BuildInput::exact_uvw]"));
        }
    }

    // ---------------------------------------------------------------- step 2b: feature consistency
    /// Post: the derived feature marks of REFERENCE-NOTES §1.1 are added (the reference's
    /// makeFeaturesConsistent; the rules are written out at make_features_consistent in the header), and
    /// feature_edges_/feature_verts_ list every feature edge and vertex, given or derived, by increasing id.
    void make_features_consistent() {
        derive_feature_edges();
        derive_feature_verts();
        feature_edges_.clear();
        feature_verts_.clear();
        for (std::uint32_t e = 0; e < m_.edge_capacity(); ++e)
            if (edge_feature_[e] && m_.alive(Edge{e})) feature_edges_.push_back(Edge{e});
        for (std::uint32_t v = 0; v < m_.vert_capacity(); ++v)
            if (vert_feature_[v] && m_.alive(Vert{v})) feature_verts_.push_back(Vert{v});
    }

    /// The axis along which the three corners of half-face h agree in its tet's own chart, or -1 when
    /// there is not exactly one (the face is not axis-aligned; the block classification reports that).
    [[nodiscard]] int face_normal_axis(HalfFace h) const {
        const Tet t = tet_of(h);
        const auto& f = local::face_vert[lf_of(h)];
        const Vec3Q &p0 = uvw_[4 * t.v + f[0]], &p1 = uvw_[4 * t.v + f[1]], &p2 = uvw_[4 * t.v + f[2]];
        int n = 0, a = -1;
        for (int k = 0; k < 3; ++k)
            if (p0[k] == p1[k] && p1[k] == p2[k]) ++n, a = k;
        return n == 1 ? a : -1;
    }

    /// Axis of rotation r applied to axis a (-1 stays -1).
    [[nodiscard]] static int rotated_axis(RotId r, int a) {
        if (a < 0) return -1;
        int out = -1;
        (void)rot_axis(r, a, false, out);
        return out;
    }

    /// Post: an edge on a number of feature faces other than 0 and 2 is a feature edge, and so is one whose
    /// two feature faces have different normal axes. The axes are compared in the chart of the first tet of
    /// the edge's ring: each face's axis is carried there by the rotations of the face transitions passed
    /// on the way round (in ring order, so around a singular edge the comparison is that walk's).
    void derive_feature_edges() {
        std::vector<std::uint32_t> n_ff(m_.edge_capacity(), 0);
        for (std::uint32_t h = 0; h < 4 * m_.tet_capacity(); ++h) {
            const HalfFace x{h};
            if (!m_.alive(tet_of(x)) || !hf_feature_[h] || (m_.opp(x).valid() && m_.opp(x).v < h)) continue;
            for (const std::uint8_t k : local::face_edge[lf_of(x)]) ++n_ff[m_.edge(tet_of(x), k).v];
        }
        for (std::uint32_t e = 0; e < m_.edge_capacity(); ++e) {
            if (!m_.alive(Edge{e}) || edge_feature_[e] || n_ff[e] == 0) continue;
            if (n_ff[e] != 2 || feature_face_axes_differ(Edge{e})) {
                edge_feature_[e] = 1;
                ++n_derived_edges_;
            }
        }
    }

    /// Whether the two feature faces at e have different normal axes (see derive_feature_edges).
    /// Pre: e is on exactly two feature faces.
    [[nodiscard]] bool feature_face_axes_differ(Edge e) {
        m_.edge_ring(e, ring_);
        std::array<int, 2> ax{-1, -1};
        int found = 0;
        RotId to_first = kRotIdentity;  // rotation from the current ring tet's chart to the first one's
        auto visit = [&](HalfFace h) {
            if (hf_feature_[h.v] && found < 2) ax[found++] = rotated_axis(to_first, face_normal_axis(h));
        };
        visit(hf(ring_.front().t, ring_.front().ld));  // the face before the ring (open ring: boundary)
        for (std::size_t i = 0; i < ring_.size(); ++i) {
            const HalfFace h = hf(ring_[i].t, ring_[i].lc);  // shared with the next ring tet
            if (i + 1 < ring_.size() || m_.is_boundary(h)) visit(h);
            if (m_.is_boundary(h)) break;
            to_first = rot_chain(rot_inverse(tr_.at(h).rot), to_first);
        }
        return found == 2 && ax[0] != ax[1];
    }

    /// Post: a vertex on a number of feature edges other than 0 and 2 is a feature vertex; one on exactly 2
    /// is one when (i) it also has exactly 2 singular edges that are no feature edges (a singular curve
    /// crossing the feature curve), (ii) the two feature edges do not continue each other (directions
    /// other than d and -d, compared in one chart), or (iii) it has feature faces and their normal axes
    /// together with the curve's axis span only one axis (the curve pierces a feature surface). (iii)
    /// without feature faces, which the reference also marks, is not applied: see the header.
    void derive_feature_verts() {
        std::vector<std::uint32_t> n_fe(m_.vert_capacity(), 0);
        for (std::uint32_t e = 0; e < m_.edge_capacity(); ++e)
            if (edge_feature_[e] && m_.alive(Edge{e}))
                for (int i = 0; i < 2; ++i) ++n_fe[m_.edge_v(Edge{e}, i).v];
        for (std::uint32_t v = 0; v < m_.vert_capacity(); ++v) {
            if (!m_.alive(Vert{v}) || vert_feature_[v] || n_fe[v] == 0) continue;
            if (n_fe[v] != 2 || feature_curve_breaks_at(Vert{v})) {
                vert_feature_[v] = 1;
                ++n_derived_verts_;
            }
        }
    }

    /// Singular in the reference's sense (IS_SINGULAR): an interior edge with non-trivial holonomy, or a
    /// concave (270°) boundary edge. Convex 90° boundary edges are domain creases, not singularities.
    [[nodiscard]] bool reference_singular(Edge e) const {
        return sing_.interior_singular(e) || (sing_.edge_boundary[e.v] && sing_.index(e) > 0);
    }

    /// Rules (i)-(iii) of derive_feature_verts at v. Pre: v is on exactly two feature edges.
    /// Directions and normals are carried into the chart of v's first star tet by a breadth-first walk
    /// across the star's interior faces (increasing tet ids), composing the transitions' rotations.
    [[nodiscard]] bool feature_curve_breaks_at(Vert v) {
        std::vector<Tet> star;
        m_.vert_star(v, star);
        std::sort(star.begin(), star.end());
        std::vector<RotId> to_seed(star.size(), 255);
        std::vector<std::size_t> queue{0};
        to_seed[0] = kRotIdentity;
        for (std::size_t q = 0; q < queue.size(); ++q) {
            const Tet t = star[queue[q]];
            const int lv = m_.local_vert(t, v);
            for (int lf = 0; lf < 4; ++lf) {
                const HalfFace h = hf(t, lf);
                if (lf == lv || m_.is_boundary(h)) continue;
                const auto j = static_cast<std::size_t>(std::lower_bound(star.begin(), star.end(), tet_of(m_.opp(h))) - star.begin());
                if (to_seed[j] != 255) continue;
                to_seed[j] = rot_chain(rot_inverse(tr_.at(h).rot), to_seed[queue[q]]);
                queue.push_back(j);
            }
        }
        for (RotId& r : to_seed)
            if (r == 255) r = kRotIdentity;  // a star not connected through its faces (non-manifold): own chart
        std::vector<Edge> feature_edges, singular_edges;
        std::vector<Dir> dirs;
        std::uint8_t face_axes = 0;
        for (std::size_t i = 0; i < star.size(); ++i) {
            const Tet t = star[i];
            const int lv = m_.local_vert(t, v);
            for (int lo = 0; lo < 4; ++lo) {
                if (lo == lv) continue;
                const Edge e = m_.edge(t, local::edge_of[lv][lo]);
                if (edge_feature_[e.v] && std::find(feature_edges.begin(), feature_edges.end(), e) == feature_edges.end()) {
                    feature_edges.push_back(e);
                    const Dir d = axis_dir(minus(uvw_[4 * t.v + lo], uvw_[4 * t.v + lv]));
                    dirs.push_back(d == Dir::none ? d : rotate(to_seed[i], d));
                }
                if (!edge_feature_[e.v] && reference_singular(e) &&
                    std::find(singular_edges.begin(), singular_edges.end(), e) == singular_edges.end())
                    singular_edges.push_back(e);
            }
            for (int lf = 0; lf < 4; ++lf)
                if (lf != lv && hf_feature_[hf(t, lf).v])
                    if (const int a = rotated_axis(to_seed[i], face_normal_axis(hf(t, lf))); a >= 0) face_axes |= 1 << a;
        }
        if (singular_edges.size() == 2) return true;                                                // (i)
        if (dirs.size() != 2 || dirs[0] == Dir::none || dirs[1] != flip(dirs[0])) return true;       // (ii)
        return face_axes != 0 && (face_axes | 1 << axis(dirs[0])) == (1 << axis(dirs[0]));           // (iii)
    }

    // ---------------------------------------------------------------- step 3: wall faces per edge
    /// Post: edge_walls_[e] = number of wall faces containing e; an interior edge on exactly one wall face is
    /// refused, because there the wall ends inside a block.
    void count_edge_walls() {
        edge_walls_.assign(m_.edge_capacity(), 0);
        for (std::uint32_t h = 0; h < 4 * m_.tet_capacity(); ++h) {
            const HalfFace x{h};
            if (!m_.alive(tet_of(x)) || !hf_wall_[h] || (m_.opp(x).valid() && m_.opp(x).v < h)) continue;
            for (const std::uint8_t k : local::face_edge[lf_of(x)]) ++edge_walls_[m_.edge(tet_of(x), k).v];
        }
        for (std::uint32_t e = 0; e < m_.edge_capacity(); ++e)
            if (m_.alive(Edge{e}) && edge_walls_[e] == 1)
                fail(str(edge_str(m_, Edge{e}), ": on exactly one wall face (a wall ends inside a block: dangling wall)"));
    }

    /// Post: every interior singular edge lies on walls. Walls emanate from every singular edge, so one on
    /// no wall lies inside a block, whose chart would then not close up around it.
    void check_singular_edges_on_walls() const {
        for (std::uint32_t e = 0; e < m_.edge_capacity(); ++e)
            if (m_.alive(Edge{e}) && sing_.singular(Edge{e}) && edge_walls_[e] == 0)
                fail(str(edge_str(m_, Edge{e}), ": a singular edge (valence ", sing_.index(Edge{e}) + 4,
                         ") on no wall: it lies inside a block"));
    }

    // ---------------------------------------------------------------- step 4: blocks
    /// Post: tet_block_, block_tets_ (increasing ids), block_walls_ (wall half-faces of the block's tets,
    /// increasing). Blocks are numbered by their smallest tet.
    void flood_blocks() {
        tet_block_.assign(m_.tet_capacity(), Block{});
        std::vector<Tet> queue;
        for (std::uint32_t s = 0; s < m_.tet_capacity(); ++s) {
            if (!m_.alive(Tet{s}) || tet_block_[s].valid()) continue;
            const Block b = cx_.add_block();
            HalfFace seam;  // the first non-wall face of the block whose two sides disagree
            queue.assign(1, Tet{s});
            tet_block_[s] = b;
            for (std::size_t i = 0; i < queue.size(); ++i)
                for (int lf = 0; lf < 4; ++lf) {
                    const HalfFace h = hf(queue[i], lf);
                    if (hf_wall_[h.v]) continue;
                    const Tet u = tet_of(m_.opp(h));
                    if (tet_block_[u.v].valid()) {
                        if (!seam.valid() && !same_face_uvw(m_, uvw_, h, tet_of(h), u)) seam = h;
                        continue;
                    }
                    tet_block_[u.v] = b;
                    express_in_block_chart(h);
                    queue.push_back(u);
                }
            std::sort(queue.begin(), queue.end());
            if (seam.valid()) report_toroidal(b, seam, queue);
            std::vector<HalfFace> walls;
            for (const Tet t : queue)
                for (int lf = 0; lf < 4; ++lf)
                    if (hf_wall_[hf(t, lf).v]) walls.push_back(hf(t, lf));
            block_tets_.push_back(queue);
            block_walls_.push_back(std::move(walls));
        }
        hf_dir_.assign(4 * std::size_t{m_.tet_capacity()}, Dir::none);
        edge_arc_mark_.assign(m_.edge_capacity(), 0);
    }

    /// Re-expresses the tet across h (just reached by the flood) in the chart of h's tet, which is already
    /// its block's: the transition from its own chart to the block's is the one across the face, inverted
    /// (REFERENCE-NOTES §2.4 step 2). Exact; O(1), no arithmetic across identity faces.
    void express_in_block_chart(HalfFace h) {
        const HalfFace o = m_.opp(h);
        const Tet u = tet_of(o);
        if (same_face_uvw(m_, uvw_, h, u, tet_of(h))) return;
        const auto own = face_uvw(m_, uvw_, h, u), block = face_uvw(m_, uvw_, h, tet_of(h));
        const auto tr = fit_transition(own, block);
        if (!tr) fail(str(face_str(m_, o), ": no cube rotation + translation maps its chart to the block chart"));
        for (int i = 0; i < 4; ++i) uvw_[4 * u.v + i] = map_point(*tr, uvw_[4 * u.v + i]);
        tet_moved_[u.v] = 1;
    }

    /// The block charts on both sides of the non-wall face h (both tets in block b, flooded) disagree: the
    /// chart continued through the block does not close up, a non-trivial holonomy inside the block, which
    /// makes it toroidal (REFERENCE-NOTES §2.4 step 3). Throws the split request when the holonomy is a
    /// translation along one axis that its rotation fixes (then iso-surfaces of that axis cut the block),
    /// else BuildError.
    [[noreturn]] void report_toroidal(Block b, HalfFace h, const std::vector<Tet>& tets) const {
        const Tet t = tet_of(h), u = tet_of(m_.opp(h));
        const auto x = face_uvw(m_, uvw_, h, t), y = face_uvw(m_, uvw_, h, u);
        const auto tr = fit_transition(x, y);
        const std::string what = str("toroidal block ", b.v, ": its chart does not close up across ", face_str(m_, h), " (tets ",
                                     t.v, " and ", u.v, " of the block are related by ",
                                     tr ? to_string(*tr) : std::string("no cube transition"), ", not the identity)");
        int ax = -1;
        if (tr) {
            for (int k = 0; k < 3; ++k) {
                int img = -1;
                const bool neg = rot_axis(tr->rot, k, false, img);
                const bool fixed = img == k && !neg;
                const bool moved = tr->shift[k] != 0;
                if (fixed && moved) ax = ax < 0 ? k : 3;  // 3: more than one candidate
            }
        }
        if (ax < 0 || ax > 2)
            fail(str(what, ": it cannot be split by iso-surfaces (the holonomy is no translation along one axis that its "
                           "rotation fixes: the loop turns in the chart, or shifts along two axes, so no family of "
                           "iso-planes of one axis is carried onto itself round the loop)"));
        if (!split_) fail(str(what, ": toroidal blocks are split only with BuildOptions::split_blocks"));
        SplitRequest r(what);
        r.toroidal = true;
        r.block = b;
        r.tets = tets;
        r.plan.axis = ax;
        r.plan.period = abs(tr->shift[ax]);
        throw r;
    }

    /// Post: within each block, a vertex has one uvw in the block chart. With the chart closing across
    /// every inner face this fails only where the block reaches a vertex through two sectors that the
    /// block's tets do not connect (a block touching itself at the vertex) or at a non-manifold vertex.
    void check_vertex_charts() const {
        std::vector<Tet> first(m_.vert_capacity());
        for (std::uint32_t b = 0; b < cx_.n_blocks(); ++b)
            for (const Tet t : block_tets_[b])
                for (int i = 0; i < 4; ++i) {
                    const Vert v = m_.vert(t, i);
                    const Tet f = first[v.v];
                    if (!f.valid() || tet_block_[f.v] != Block{b}) {
                        first[v.v] = t;
                        continue;
                    }
                    const Vec3Q &x = block_uvw(f, m_.local_vert(f, v)), &y = block_uvw(t, i);
                    if (x == y) continue;
                    int ax = 0;
                    for (int k = 1; k < 3; ++k)
                        if (abs(x[k] - y[k]) > abs(x[ax] - y[ax])) ax = k;
                    report_self_adjacent(Block{b}, true,
                                         str("block ", b, ": vertex ", v.v, " has uvw ", uvw_str(x), " in tet ", f.v, " but ",
                                             uvw_str(y), " in tet ", t.v, " of the block chart (the block touches itself at the vertex)"),
                                         ax, x[ax], y[ax]);
                }
    }

    /// Post: every interior wall separates two different blocks. A block on both sides is a wall ending
    /// inside the block, or a block touching itself through a patch: neither has a cuboid chart here.
    /// The cut goes along the axis where the face's corners, seen from the two sides in the block chart,
    /// are farthest apart (a plane strictly between them separates the sides); the face's normal axis is
    /// not always one, e.g. a screw-shaped block touching itself across a wall along its loop axis,
    /// where the turn about the centre line keeps the normal coordinate of the corners on that line.
    void check_wall_sides() const {
        for (std::uint32_t b = 0; b < cx_.n_blocks(); ++b)
            for (const HalfFace h : block_walls_[b]) {
                const HalfFace o = m_.opp(h);
                if (!o.valid() || tet_block_[tet_of(o).v] != Block{b}) continue;
                const std::string what = str("wall ", face_str(m_, h), ": block ", b, " on both sides");
                const auto gap = separating_gap(h);
                if (!gap && same_face_uvw(m_, uvw_, h, tet_of(h), tet_of(o)))
                    fail(str(what, ", with the same block chart on both (the block wraps round without its chart shifting: "
                             "it is no cuboid, and no iso-surface separates the two sides)"));
                if (!gap)
                    fail(str(what, ": the two sides' corners overlap along every axis of the block chart (no iso-plane "
                             "separates them)"));
                report_self_adjacent(Block{b}, false, what, gap->axis, gap->lo, gap->hi);
            }
    }

    /// An open interval (lo, hi) along `axis` between the two sides of a face.
    struct Gap {
        int axis = -1;
        mpq_class lo, hi;
    };

    /// The widest gap between the corner values of interior face h seen from h's tet and from the tet
    /// across (both block charts), over the three axes; ties to the face's normal axis, then the lower
    /// axis. None when the two sides' ranges overlap along every axis. O(1).
    [[nodiscard]] std::optional<Gap> separating_gap(HalfFace h) const {
        const Tet t = tet_of(h), u = tet_of(m_.opp(h));
        const auto& fv = local::face_vert[lf_of(h)];
        const int normal = face_normal_axis(h);
        std::optional<Gap> best;
        for (int step = 0; step < 4; ++step) {
            const int k = step == 0 ? normal : step - 1;
            if (k < 0 || (step > 0 && k == normal)) continue;
            std::array<mpq_class, 3> a, c;
            for (int i = 0; i < 3; ++i) {
                a[i] = block_uvw(t, fv[i])[k];
                c[i] = uvw_at(u, m_.vert(t, fv[i]))[k];
            }
            const auto [alo, ahi] = std::minmax_element(a.begin(), a.end());
            const auto [clo, chi] = std::minmax_element(c.begin(), c.end());
            Gap g{k, *ahi, *clo};
            if (*chi < *alo) g = Gap{k, *chi, *alo};
            else if (!(*ahi < *clo)) continue;
            if (!best || g.hi - g.lo > best->hi - best->lo) best = g;
        }
        return best;
    }

    /// A self-adjacent block b, whose chart puts the same place at x and at y along axis ax: throws the
    /// split request (cut at an iso-value strictly between them), or BuildError when splitting is off.
    /// `vertex_only`: found by check_vertex_charts (every wall separates two blocks).
    [[noreturn]] void report_self_adjacent(Block b, bool vertex_only, const std::string& what, int ax, const mpq_class& x,
                                           const mpq_class& y) const {
        if (!split_) fail(str(what, ": a self-adjacent block, split only with BuildOptions::split_blocks"));
        SplitRequest r(what);
        r.toroidal = false;
        r.vertex_only = vertex_only;
        r.block = b;
        r.tets = block_tets_[b.v];
        r.plan.axis = ax;
        r.plan.lo = std::min(x, y);
        r.plan.hi = std::max(x, y);
        throw r;
    }

    // ---------------------------------------------------------------- step 5: block classification
    /// The next wall half-face around local edge k of h's face, rotating away from h through the tets on
    /// h's side (REFERENCE-NOTES adjacentHfOnWall). Pre: h is a wall half-face. Post: a wall half-face of a
    /// tet in h's block containing the same edge. O(ring).
    [[nodiscard]] HalfFace adjacent_wall_hf(HalfFace h, int k) const {
        Tet t = tet_of(h);
        int lf = lf_of(h);
        const Edge e = m_.edge(t, k);
        for (std::uint32_t steps = 0; steps <= m_.tet_capacity(); ++steps) {
            const auto& ef = local::edge_face[k];
            const HalfFace g = hf(t, ef[0] == lf ? ef[1] : ef[0]);
            if (hf_wall_[g.v]) return g;
            const HalfFace o = m_.opp(g);
            t = tet_of(o);
            lf = lf_of(o);
            k = m_.local_edge(t, e);
        }
        fail(str(edge_str(m_, e), ": no wall found rotating around it from ", face_str(m_, h)));
    }

    /// Outward normal of wall half-face h in its block's chart. Pre: the tet is positive in UVW.
    /// Post: the axis along which the face's three corners agree, signed by which side the tet lies on.
    [[nodiscard]] Dir wall_normal(Block b, HalfFace h) const {
        const Tet t = tet_of(h);
        const auto& f = local::face_vert[lf_of(h)];
        const Vec3Q &p0 = block_uvw(t, f[0]), &p1 = block_uvw(t, f[1]), &p2 = block_uvw(t, f[2]);
        int n = 0, axis = -1;
        for (int k = 0; k < 3; ++k)
            if (p0[k] == p1[k] && p1[k] == p2[k]) ++n, axis = k;
        if (n != 1)
            fail(str("block ", b.v, ": wall ", face_str(m_, h), " is not axis-aligned in the block's chart (corners ",
                     uvw_str(p0), ' ', uvw_str(p1), ' ', uvw_str(p2), ')'));
        return make_dir(axis, block_uvw(t, lf_of(h))[axis] > p0[axis]);
    }

    /// Post: hf_dir_ for b's wall half-faces, block_lo_/hi_ (its UVW box), the block-edge edges marked as arc
    /// edges. Refuses a block that is not a cuboid: a wall off its side of the box, a missing side, fewer
    /// than 12 block edges or 8 corners.
    void classify_block(Block b) {
        Vec3Q lo = block_uvw(block_tets_[b.v].front(), 0), hi = lo;
        for (const Tet t : block_tets_[b.v])
            for (int i = 0; i < 4; ++i)
                for (int k = 0; k < 3; ++k) {
                    const mpq_class& x = block_uvw(t, i)[k];
                    if (x < lo[k]) lo[k] = x;
                    if (x > hi[k]) hi[k] = x;
                }
        block_lo_.push_back(lo);
        block_hi_.push_back(hi);
        std::array<bool, 6> side{};
        for (const HalfFace h : block_walls_[b.v]) {
            const Dir d = wall_normal(b, h);
            hf_dir_[h.v] = d;
            const int a = axis(d);
            const mpq_class& at = block_uvw(tet_of(h), local::face_vert[lf_of(h)][0])[a];
            if (at != (negative(d) ? lo[a] : hi[a]))
                fail(str("block ", b.v, ": wall ", face_str(m_, h), " with outward normal ", to_string(d), " lies at ",
                         kAxisName[a], " = ", at, ", inside the block's box ", uvw_str(lo), " - ", uvw_str(hi),
                         " (the block is not a cuboid)"));
            side[static_cast<int>(d)] = true;
        }
        const auto n_sides = std::count(side.begin(), side.end(), true);
        if (n_sides != 6) {
            std::string missing;
            for (int d = 0; d < 6; ++d)
                if (!side[d]) missing += str(' ', to_string(static_cast<Dir>(d)));
            fail(str("block ", b.v, ": ", n_sides, " sides, expected 6 (missing", missing, ")"));
        }
        find_block_edges(b);
        count_block_corners(b);
    }

    /// Post: edges where two wall half-faces of b with different normals meet are arc edges; all 12 block
    /// edges of the box occur.
    void find_block_edges(Block b) {
        std::array<bool, 12> seen{};
        for (const HalfFace h : block_walls_[b.v]) {
            const Dir d = hf_dir_[h.v];
            for (const std::uint8_t k : local::face_edge[lf_of(h)]) {
                const Dir d2 = hf_dir_[adjacent_wall_hf(h, k).v];
                if (d2 == d) continue;
                const Edge e = m_.edge(tet_of(h), k);
                if (d2 == flip(d))
                    fail(str("block ", b.v, ": walls with opposite normals ", to_string(d), " and ", to_string(d2), " meet at ",
                             edge_str(m_, e), " (the block is not a cuboid)"));
                edge_arc_mark_[e.v] = 1;
                const int a = 3 - axis(d) - axis(d2);
                const auto oth = other_axes(a);
                const bool hi_lo = !negative(axis(d) == oth[0] ? d : d2), hi_hi = !negative(axis(d) == oth[1] ? d : d2);
                seen[block_edge_index(a, hi_lo, hi_hi)] = true;
            }
        }
        const auto n = std::count(seen.begin(), seen.end(), true);
        if (n != 12) fail(str("block ", b.v, ": ", n, " edges, expected 12"));
    }

    /// Post: exactly one vertex of b at each of the box's 8 corners.
    void count_block_corners(Block b) const {
        std::array<Vert, 8> corner;
        const Vec3Q &lo = block_lo_[b.v], &hi = block_hi_[b.v];
        for (const Tet t : block_tets_[b.v])
            for (int i = 0; i < 4; ++i) {
                const auto s = box_side(block_uvw(t, i), lo, hi);
                if (s[0] == 0 || s[1] == 0 || s[2] == 0) continue;
                const int c = (s[0] > 0) | (s[1] > 0) << 1 | (s[2] > 0) << 2;
                const Vert v = m_.vert(t, i);
                if (corner[c].valid() && corner[c] != v)
                    fail(str("block ", b.v, ": corner ", c, " is both vertex ", corner[c].v, " and vertex ", v.v,
                             " (the chart is not injective)"));
                corner[c] = v;
            }
        const auto n = std::count_if(corner.begin(), corner.end(), [](Vert v) { return v.valid(); });
        if (n != 8) fail(str("block ", b.v, ": ", n, " corners, expected 8"));
    }

    // ---------------------------------------------------------------- step 6: arc edges and nodes
    /// Post: edges on more than two wall faces (a wall ending on another: T-junction arcs; where several
    /// walls meet at a singular edge) are arc edges; every feature edge and every singular edge is one.
    void mark_junction_arc_edges() {
        for (std::uint32_t e = 0; e < m_.edge_capacity(); ++e)
            if (m_.alive(Edge{e}) && edge_walls_[e] > 2) edge_arc_mark_[e] = 1;
        for (std::uint32_t e = 0; e < m_.edge_capacity(); ++e)
            if (m_.alive(Edge{e}) && sing_.singular(Edge{e}) && !edge_arc_mark_[e])
                fail(str("singular ", edge_str(m_, Edge{e}), " (index ", sing_.index(Edge{e}), ") is not on an arc (on ",
                         edge_walls_[e], " walls, and no block edge)"));
        for (const Edge e : feature_edges_)
            if (!edge_arc_mark_[e.v])
                fail(str("feature ", edge_str(m_, e), " is not on an arc (neither a block edge nor on more than two walls)"));
    }

    /// Post: vert_arc_begin_/vert_arc_edge_ list the arc edges at each vertex (CSR, increasing edge ids).
    void index_vertex_arc_edges() {
        vert_arc_begin_.assign(m_.vert_capacity() + 1, 0);
        for (std::uint32_t e = 0; e < m_.edge_capacity(); ++e)
            if (edge_arc_mark_[e] && m_.alive(Edge{e}))
                for (int i = 0; i < 2; ++i) ++vert_arc_begin_[m_.edge_v(Edge{e}, i).v + 1];
        for (std::size_t v = 0; v < m_.vert_capacity(); ++v) vert_arc_begin_[v + 1] += vert_arc_begin_[v];
        vert_arc_edge_.assign(vert_arc_begin_.back(), Edge{});
        std::vector<std::uint32_t> fill(vert_arc_begin_.begin(), vert_arc_begin_.end() - 1);
        for (std::uint32_t e = 0; e < m_.edge_capacity(); ++e)
            if (edge_arc_mark_[e] && m_.alive(Edge{e}))
                for (int i = 0; i < 2; ++i) vert_arc_edge_[fill[m_.edge_v(Edge{e}, i).v]++] = Edge{e};
    }

    [[nodiscard]] std::uint32_t n_arc_edges(Vert v) const { return vert_arc_begin_[v.v + 1] - vert_arc_begin_[v.v]; }

    /// Interior singular edges at v (the singular arc edges through v).
    [[nodiscard]] std::uint32_t n_singular_edges(Vert v) const {
        std::uint32_t n = 0;
        for (std::uint32_t i = vert_arc_begin_[v.v]; i < vert_arc_begin_[v.v + 1]; ++i)
            n += interior_singular(vert_arc_edge_[i]);
        return n;
    }

    /// Singular and not on the boundary: the edges whose arcs get flag_singular. Boundary edges at 90° or
    /// 270° are creases of the domain, which mark_critical finds from the patches (complex/critical.hpp).
    [[nodiscard]] bool interior_singular(Edge e) const { return sing_.interior_singular(e); }

    /// Post: nodes (vertices on more than two arc edges, feature vertices, and singular vertices: where a
    /// singular curve ends or branches, i.e. not 0 or 2 singular edges) numbered by vertex id.
    /// Refuses a vertex on exactly one arc edge (an arc that ends nowhere) and a feature vertex on none.
    void make_nodes() {
        vert_node_.assign(m_.vert_capacity(), Node{});
        for (std::uint32_t v = 0; v < m_.vert_capacity(); ++v) {
            if (!m_.alive(Vert{v})) continue;
            const std::uint32_t n = n_arc_edges(Vert{v});
            if (n == 1)
                fail(str("vertex ", v, ": one arc edge (", edge_str(m_, vert_arc_edge_[vert_arc_begin_[v]]),
                         "): an arc ends without a node (dangling wall)"));
            if (vert_feature_[v] && n == 0) fail(str("feature vertex ", v, " is on no arc"));
            const std::uint32_t ns = n_singular_edges(Vert{v});
            if (n <= 2 && !vert_feature_[v] && (ns == 0 || ns == 2)) continue;
            std::uint8_t flags = vert_feature_[v] ? flag_feature : 0;
            if (m_.is_boundary(Vert{v})) flags |= flag_boundary;
            vert_node_[v] = cx_.add_node(flags);
            node_vert_.push_back(Vert{v});
        }
    }

    // ---------------------------------------------------------------- step 7: self-adjacency
    /// Post: around every arc edge, each block occupies one sector between walls. A block touching itself
    /// along an arc with two chart values there was cut already (check_vertex_charts: its vertices have
    /// two uvw); what reaches here has one chart value in both sectors, so the block's chart is not
    /// injective and no iso-plane separates the sectors. A cuboid block (classify_block passed) with
    /// positive tets cannot do that (its chart covers its box once), so this is a guard, refused by name.
    void check_arc_edge_sectors() {
        for (std::uint32_t e = 0; e < m_.edge_capacity(); ++e) {
            if (!edge_arc_mark_[e] || !m_.alive(Edge{e})) continue;
            m_.edge_ring(Edge{e}, ring_);
            const std::size_t n = ring_.size();
            std::size_t i0 = 0;
            while (i0 < n && !hf_wall_[hf(ring_[i0].t, ring_[i0].ld).v]) ++i0;
            sector_blocks_.clear();
            for (std::size_t j = 0; j < n; ++j) {
                const RingTet& r = ring_[(i0 + j) % n];
                if (hf_wall_[hf(r.t, r.ld).v]) sector_blocks_.push_back(tet_block_[r.t.v]);
            }
            if (const Block b = repeated(sector_blocks_); b.valid())
                fail(str(edge_str(m_, Edge{e}), ": block ", b.v,
                         " lies in two sectors around this arc edge with the same block chart in both (a block touching "
                         "itself through an arc where no iso-plane separates the two sides: not supported)"));
        }
    }

    /// Post: at every node, each block occupies one sector of the vertex star (tets connected through
    /// non-wall faces at the vertex). As for arcs: a block touching itself at a node with two chart values
    /// there was cut already; one chart value in two sectors is refused (a guard, see above).
    void check_node_sectors() {
        std::vector<Tet> star;
        std::vector<int> comp;
        std::vector<std::size_t> queue;
        for (const Vert v : node_vert_) {
            m_.vert_star(v, star);
            std::sort(star.begin(), star.end());
            comp.assign(star.size(), -1);
            sector_blocks_.clear();
            for (std::size_t s = 0; s < star.size(); ++s) {
                if (comp[s] >= 0) continue;
                comp[s] = static_cast<int>(sector_blocks_.size());
                sector_blocks_.push_back(tet_block_[star[s].v]);
                queue.assign(1, s);
                for (std::size_t q = 0; q < queue.size(); ++q) {
                    const Tet t = star[queue[q]];
                    const int lv = m_.local_vert(t, v);
                    for (int lf = 0; lf < 4; ++lf) {
                        if (lf == lv || hf_wall_[hf(t, lf).v]) continue;
                        const Tet u = tet_of(m_.opp(hf(t, lf)));
                        const auto it = std::lower_bound(star.begin(), star.end(), u);
                        const auto j = static_cast<std::size_t>(it - star.begin());
                        if (comp[j] < 0) comp[j] = comp[s], queue.push_back(j);
                    }
                }
            }
            if (const Block b = repeated(sector_blocks_); b.valid())
                fail(str("vertex ", v.v, " (node ", vert_node_[v.v].v, "): block ", b.v,
                         " lies in two sectors around the node with the same block chart in both (a block touching itself "
                         "through a node where no iso-plane separates the two sides: not supported)"));
        }
    }

    /// A value occurring twice in xs (sorted in place), or NONE.
    static Block repeated(std::vector<Block>& xs) {
        std::sort(xs.begin(), xs.end());
        const auto it = std::adjacent_find(xs.begin(), xs.end());
        return it == xs.end() ? Block{} : *it;
    }

    // ---------------------------------------------------------------- step 8: arcs
    /// The arc edge at non-node v other than `from`. Pre: v is on exactly two arc edges, one being `from`.
    [[nodiscard]] Edge other_arc_edge(Vert v, Edge from) const {
        const Edge a = vert_arc_edge_[vert_arc_begin_[v.v]], b = vert_arc_edge_[vert_arc_begin_[v.v] + 1];
        return a == from ? b : a;
    }
    [[nodiscard]] Vert other_end(Edge e, Vert v) const { return m_.edge_v(e, 0) == v ? m_.edge_v(e, 1) : m_.edge_v(e, 0); }

    /// The arc edges from v (leaving along e) up to the first node, and that node's vertex.
    /// Refuses a chain that comes back to e without a node (a closed arc: toroidal blocks only).
    std::pair<std::vector<Edge>, Vert> walk_to_node(Edge e, Vert v) const {
        std::vector<Edge> chain;
        Edge cur = e;
        while (!vert_node_[v.v].valid()) {
            cur = other_arc_edge(v, cur);
            if (cur == e)
                fail(str(edge_str(m_, e), ": on a closed arc without a node (a toroidal block?): not supported yet"));
            chain.push_back(cur);
            v = other_end(cur, v);
        }
        return {chain, v};
    }

    /// Post: every arc edge has its arc (edge_arc_) and direction (edge_fwd_: the arc runs edge_v 0 -> 1);
    /// arcs are numbered by their smallest edge and run along it; flags and parametric lengths set.
    void make_arcs() {
        edge_arc_.assign(m_.edge_capacity(), Arc{});
        edge_fwd_.assign(m_.edge_capacity(), 0);
        for (std::uint32_t s = 0; s < m_.edge_capacity(); ++s) {
            const Edge e{s};
            if (!edge_arc_mark_[s] || !m_.alive(e) || edge_arc_[s].valid()) continue;
            auto [back, v0] = walk_to_node(e, m_.edge_v(e, 0));
            auto [fwd, v1] = walk_to_node(e, m_.edge_v(e, 1));
            std::vector<Edge> chain(back.rbegin(), back.rend());
            chain.push_back(e);
            chain.insert(chain.end(), fwd.begin(), fwd.end());
            const Arc a = cx_.add_arc(vert_node_[v0.v], vert_node_[v1.v]);
            Vert at = v0;
            double len = 0.0;
            for (const Edge x : chain) {
                edge_arc_[x.v] = a;
                edge_fwd_[x.v] = m_.edge_v(x, 0) == at;
                at = other_end(x, at);
                len += edge_uvw_length(x);
            }
            cx_.arc_param_length[a.v] = len;
            cx_.arc_flags[a.v] = arc_flags(a, chain);
            arc_edges_.push_back(std::move(chain));
        }
    }

    /// Length of e in the chart of a tet containing it (charts differ by rigid maps at most; a measurement,
    /// so the doubles of tet_uvw, which still hold the input charts).
    [[nodiscard]] double edge_uvw_length(Edge e) const {
        const Tet t = tet_of(m_.edge_hf[e.v]);
        const Vec3* u = &m_.tet_uvw[4 * t.v];
        return (u[m_.local_vert(t, m_.edge_v(e, 1))] - u[m_.local_vert(t, m_.edge_v(e, 0))]).norm();
    }

    /// boundary: the arc lies on the mesh boundary; feature: its edges are feature edges (all or none;
    /// since the consistency rules make every end of a feature curve a node, a mixed arc means a bug);
    /// singular: its edges are interior singular edges (all or none).
    [[nodiscard]] std::uint8_t arc_flags(Arc a, const std::vector<Edge>& chain) const {
        const Edge e0 = chain.front();
        std::uint8_t f = m_.is_boundary(e0) ? flag_boundary : 0;
        for (const Edge x : chain) {
            if (edge_feature_[x.v] != edge_feature_[e0.v])
                fail(str("arc ", a.v, ": ", edge_str(m_, edge_feature_[x.v] ? x : e0), " is a feature edge but ",
                         edge_str(m_, edge_feature_[x.v] ? e0 : x), " is not"));
            if (interior_singular(x) != interior_singular(e0) || (interior_singular(x) && sing_.index(x) != sing_.index(e0)))
                fail(str("arc ", a.v, ": ", edge_str(m_, x), " has singularity index ", sing_.index(x), " but ",
                         edge_str(m_, e0), " has ", sing_.index(e0), " (a singular curve changes without a node)"));
        }
        if (edge_feature_[e0.v]) f |= flag_feature;
        if (interior_singular(e0)) f |= flag_singular;
        return f;
    }

    // ---------------------------------------------------------------- step 9: patches
    /// Post: every wall half-face has its halfpatch (hf_patch_); patches are numbered block by block, then by
    /// smallest half-face; halfpatch 0 faces the block seen first, the lower id.
    void make_patches() {
        hf_patch_.assign(4 * std::size_t{m_.tet_capacity()}, HalfPatch{});
        for (std::uint32_t b = 0; b < cx_.n_blocks(); ++b)
            for (const HalfFace h : block_walls_[b])
                if (hf_patch_[h.v].v == NONE) flood_patch(h, Block{b});
    }

    void set_patch(HalfFace h, HalfPatch hp) {
        hf_patch_[h.v] = hp;
        if (m_.opp(h).valid()) hf_patch_[m_.opp(h).v] = hp.opp();
    }

    /// Floods one patch from wall half-face h0 of block b across non-arc edges, staying on b's side.
    void flood_patch(HalfFace h0, Block b) {
        const HalfFace o = m_.opp(h0);
        const Block b1 = o.valid() ? tet_block_[tet_of(o).v] : Block{};
        const Patch p = cx_.add_patch({}, b, b1);
        const HalfPatch hp(p, 0);
        std::vector<HalfFace> queue{h0};
        set_patch(h0, hp);
        for (std::size_t i = 0; i < queue.size(); ++i) {
            const HalfFace h = queue[i];
            for (const std::uint8_t k : local::face_edge[lf_of(h)]) {
                if (edge_arc_mark_[m_.edge(tet_of(h), k).v]) continue;
                const HalfFace g = adjacent_wall_hf(h, k);
                if (hf_patch_[g.v] == hp) continue;
                if (hf_patch_[g.v].v != NONE)
                    fail(str("patch ", p.v, ": ", face_str(m_, g), " is reached from both sides across non-arc edges"));
                set_patch(g, hp);
                queue.push_back(g);
            }
        }
        std::sort(queue.begin(), queue.end());
        std::uint8_t flags = b1.valid() ? 0 : flag_boundary;
        for (const HalfFace h : queue)
            if (hf_feature_[h.v] != hf_feature_[h0.v])
                fail(str("patch ", p.v, ": ", face_str(m_, hf_feature_[h.v] ? h : h0), " is a feature face but ",
                         face_str(m_, hf_feature_[h.v] ? h0 : h), " is not"));
        if (hf_feature_[h0.v]) flags |= flag_feature;
        cx_.patch_flags[p.v] = flags;
        patch_hfs_.push_back(std::move(queue));
    }

    /// The arc edges of halfpatch 2p's half-faces, directed by each face's outward cycle (so the cycle's
    /// right-hand normal points out of block 0), with their ends in block 0's chart. Refuses an arc edge
    /// with the patch on both sides (a slit: the patch touches itself through an arc).
    [[nodiscard]] std::vector<BoundaryEdge> patch_boundary_edges(Patch p) const {
        std::vector<BoundaryEdge> out;
        for (const HalfFace h : patch_hfs_[p.v]) {
            const Tet t = tet_of(h);
            const auto& f = local::face_vert[lf_of(h)];
            for (int i = 0; i < 3; ++i) {
                const int a = f[i], c = f[(i + 1) % 3];
                const Edge e = m_.edge(t, local::edge_of[a][c]);
                if (edge_arc_mark_[e.v]) out.push_back({m_.vert(t, a), m_.vert(t, c), e, block_uvw(t, a), block_uvw(t, c)});
            }
        }
        std::sort(out.begin(), out.end(), [](const BoundaryEdge& x, const BoundaryEdge& y) { return x.e < y.e; });
        for (std::size_t i = 1; i < out.size(); ++i)
            if (out[i].e == out[i - 1].e)
                fail(str("patch ", p.v, ": ", edge_str(m_, out[i].e),
                         " has the patch on both sides (a patch touching itself through an arc: not supported yet)"));
        return out;
    }

    /// Post: patch_rotation[p] is the rotation of the transition from block 0's chart to block 1's, the
    /// same at every face of the patch (exact, on the block charts). Refuses faces that disagree: then the
    /// charts around a non-arc edge of the patch do not close up (a singular edge inside the patch).
    void set_patch_transition(Patch p) {
        if (!cx_.patch_block[p.v][1].valid()) return;
        const auto& hfs = patch_hfs_[p.v];
        std::optional<Transition> first;
        for (const HalfFace h : hfs) {
            const Tet t = tet_of(h), u = tet_of(m_.opp(h));
            if (first && first->is_identity() && same_face_uvw(m_, uvw_, h, t, u)) continue;
            const auto x = face_uvw(m_, uvw_, h, t), y = face_uvw(m_, uvw_, h, u);
            const auto tr = fit_transition(x, y);
            if (!tr) fail(str("patch ", p.v, ": no cube rotation + translation relates the block charts at ", face_str(m_, h)));
            if (!first) first = tr;
            else if (*tr != *first)
                fail(str("patch ", p.v, ": the block charts are related by ", to_string(*first), " at ", face_str(m_, hfs.front()),
                         " but by ", to_string(*tr), " at ", face_str(m_, h), " (the charts do not close up inside the patch)"));
        }
        cx_.patch_rotation[p.v] = first->rot;
    }

    /// Post: patch_arcs[p] (halfpatch 0's cycle, starting at the corner with the least in-plane
    /// coordinates), patch_side_begin/dir (4 runs of equal direction in block 0's chart).
    void make_patch_cycle(Patch p) {
        std::vector<BoundaryEdge> be = patch_boundary_edges(p);
        std::sort(be.begin(), be.end(), [](const BoundaryEdge& x, const BoundaryEdge& y) { return x.from < y.from; });
        for (std::size_t i = 1; i < be.size(); ++i)
            if (be[i].from == be[i - 1].from)
                fail(str("patch ", p.v, ": its boundary passes vertex ", be[i].from.v, " twice (not a disk)"));
        const auto oth = other_axes(axis(hf_dir_[patch_hfs_[p.v].front().v]));
        std::size_t start = 0;
        for (std::size_t i = 1; i < be.size(); ++i) {
            const Vec3Q &x = be[i].from_uvw, &y = be[start].from_uvw;
            if (std::pair(x[oth[0]], x[oth[1]]) < std::pair(y[oth[0]], y[oth[1]])) start = i;
        }
        std::vector<BoundaryEdge> loop;
        for (std::size_t i = start;;) {
            loop.push_back(be[i]);
            const auto it = std::lower_bound(be.begin(), be.end(), be[i].to,
                                             [](const BoundaryEdge& x, Vert v) { return x.from < v; });
            if (it == be.end() || it->from != be[i].to)
                fail(str("patch ", p.v, ": its boundary is not closed at vertex ", be[i].to.v));
            i = static_cast<std::size_t>(it - be.begin());
            if (i == start) break;
        }
        if (loop.size() != be.size())
            fail(str("patch ", p.v, ": ", be.size(), " boundary edges but the loop from vertex ", be[start].from.v, " has ",
                     loop.size(), " (several boundary loops: an annular patch, toroidal blocks only; not supported yet)"));
        std::vector<HalfArc> cycle;
        std::vector<Dir> dir;
        split_into_halfarcs(p, loop, cycle, dir);
        set_patch_sides(p, cycle, dir);
    }

    /// Post: the loop of boundary edges cut at nodes into halfarcs, each with its direction in block 0's chart.
    /// Refuses a loop that does not start at a node and an arc that bends.
    void split_into_halfarcs(Patch p, const std::vector<BoundaryEdge>& loop, std::vector<HalfArc>& cycle,
                             std::vector<Dir>& dir) const {
        if (!vert_node_[loop.front().from.v].valid())
            fail(str("patch ", p.v, ": corner vertex ", loop.front().from.v, " is not a node"));
        for (std::size_t i = 0; i < loop.size(); ++i) {
            const BoundaryEdge& x = loop[i];
            const Dir d = axis_dir(minus(x.to_uvw, x.from_uvw));
            const HalfArc ha(edge_arc_[x.e.v], (m_.edge_v(x.e, 0) == x.from) != static_cast<bool>(edge_fwd_[x.e.v]));
            if (d == Dir::none)
                fail(str("patch ", p.v, ": arc edge ", edge_str(m_, x.e), " is not axis-aligned in block ",
                         cx_.patch_block[p.v][0].v, "'s chart"));
            if (vert_node_[x.from.v].valid()) {
                cycle.push_back(ha);
                dir.push_back(d);
            } else if (cycle.back() != ha || dir.back() != d) {
                fail(str("patch ", p.v, ": arc ", ha.arc().v, " bends at vertex ", x.from.v, " without a node"));
            }
        }
    }

    /// Post: patch_arcs, patch_side_begin, patch_side_dir of p. Refuses anything but 4 sides.
    void set_patch_sides(Patch p, std::vector<HalfArc>& cycle, const std::vector<Dir>& dir) {
        std::vector<std::size_t> begin;
        for (std::size_t i = 0; i < dir.size(); ++i)
            if (dir[i] != dir[(i + dir.size() - 1) % dir.size()]) begin.push_back(i);
        if (begin.size() != 4 || begin[0] != 0)
            fail(str("patch ", p.v, ": ", begin.size(), " sides, expected 4"));
        if (cycle.size() > 255) fail(str("patch ", p.v, ": ", cycle.size(), " arcs on its boundary (at most 255 supported)"));
        for (int k = 0; k < 4; ++k) {
            cx_.patch_side_begin[p.v][k] = static_cast<std::uint8_t>(begin[k]);
            cx_.patch_side_dir[p.v][k] = dir[begin[k]];
        }
        cx_.patch_arcs[p.v] = std::move(cycle);
    }

    // ---------------------------------------------------------------- step 10: block frames
    /// An element of b's boundary seen from a tet of b (the tet's chart is b's chart).
    template <class Cell>
    struct Seen {
        Cell cell;
        Tet t;
        Edge e;  ///< for arcs: an edge of the arc in t
        bool operator<(const Seen& o) const { return cell < o.cell; }
    };
    using EdgeArcs = std::array<std::vector<std::pair<mpq_class, HalfArc>>, 12>;
    using EdgeNodes = std::array<std::vector<std::pair<mpq_class, Node>>, 12>;

    /// Post: block_patches, block_frame and block_flags of b, from b's wall half-faces in b's chart.
    void make_block_frame(Block b) {
        BlockFrame& f = cx_.block_frame[b.v];
        auto& hps = cx_.block_patches[b.v];
        std::vector<Seen<Arc>> arcs;
        std::vector<Seen<Node>> nodes;
        for (const HalfFace h : block_walls_[b.v]) {
            hps.push_back(hf_patch_[h.v]);
            f.side_patches[static_cast<int>(hf_dir_[h.v])].push_back(hf_patch_[h.v].patch());
            const Tet t = tet_of(h);
            for (const std::uint8_t k : local::face_edge[lf_of(h)]) {
                const Edge e = m_.edge(t, k);
                if (edge_arc_mark_[e.v]) arcs.push_back({edge_arc_[e.v], t, e});
            }
            for (const std::uint8_t lv : local::face_vert[lf_of(h)])
                if (const Node n = vert_node_[m_.vert(t, lv).v]; n.valid()) nodes.push_back({n, t, Edge{}});
        }
        sort_unique(hps);
        for (auto& s : f.side_patches) sort_unique(s);
        std::stable_sort(arcs.begin(), arcs.end());
        arcs.erase(std::unique(arcs.begin(), arcs.end(), [](const auto& x, const auto& y) { return x.cell == y.cell; }), arcs.end());
        std::stable_sort(nodes.begin(), nodes.end());
        nodes.erase(std::unique(nodes.begin(), nodes.end(), [](const auto& x, const auto& y) { return x.cell == y.cell; }), nodes.end());
        EdgeArcs edge_arcs;
        EdgeNodes edge_nodes;
        for (const auto& a : arcs) place_arc(b, a, edge_arcs);
        for (const auto& n : nodes) place_node(b, n, edge_nodes);
        for (int i = 0; i < 12; ++i) {
            std::sort(edge_arcs[i].begin(), edge_arcs[i].end());
            std::sort(edge_nodes[i].begin(), edge_nodes[i].end());
            for (const auto& x : edge_arcs[i]) f.edge_arcs[i].push_back(x.second);
            for (const auto& x : edge_nodes[i]) f.edge_nodes[i].push_back(x.second);
            check_edge_chain(b, i);
        }
        std::uint8_t flags = 0;
        for (const HalfPatch hp : hps)
            if (cx_.is_boundary(hp.patch())) flags |= flag_boundary;
        cx_.block_flags[b.v] = flags;
    }

    template <class T>
    static void sort_unique(std::vector<T>& xs) {
        std::sort(xs.begin(), xs.end());
        xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
    }

    [[nodiscard]] const Vec3Q& uvw_at(Tet t, Vert v) const { return block_uvw(t, m_.local_vert(t, v)); }

    /// Files arc a of b's boundary under the block edge it runs along (with its position and direction
    /// along the edge's axis) or under the side it lies inside (a T-junction arc). Pre: a.e is an edge of
    /// the arc in tet a.t of b; the arc is straight, so one edge tells its line and direction.
    void place_arc(Block b, const Seen<Arc>& a, EdgeArcs& edge_arcs) {
        const Edge e = a.e;
        const bool fwd = edge_fwd_[e.v];
        const Vec3Q &p0 = uvw_at(a.t, m_.edge_v(e, fwd ? 0 : 1)), &p1 = uvw_at(a.t, m_.edge_v(e, fwd ? 1 : 0));
        const Dir d = axis_dir(minus(p1, p0));
        if (d == Dir::none)
            fail(str("arc ", a.cell.v, ": ", edge_str(m_, e), " is not axis-aligned in block ", b.v, "'s chart"));
        const int ax = axis(d);
        const auto s = box_side(p0, block_lo_[b.v], block_hi_[b.v]);
        const auto oth = other_axes(ax);
        BlockFrame& f = cx_.block_frame[b.v];
        if (s[oth[0]] != 0 && s[oth[1]] != 0) {
            edge_arcs[block_edge_index(ax, s[oth[0]] > 0, s[oth[1]] > 0)].push_back(
                {std::min(p0[ax], p1[ax]), HalfArc(a.cell, negative(d))});
        } else if (s[oth[0]] != 0 || s[oth[1]] != 0) {
            const int sa = s[oth[0]] != 0 ? oth[0] : oth[1];
            f.side_arcs[static_cast<int>(make_dir(sa, s[sa] < 0))].push_back(a.cell);
        } else {
            fail(str("arc ", a.cell.v, " of block ", b.v, " lies on no side of the block's box"));
        }
    }

    /// Files node n of b's boundary as a corner (by bits), a T-node inside a block edge (with its position
    /// along the edge), or a node inside a side.
    void place_node(Block b, const Seen<Node>& n, EdgeNodes& edge_nodes) {
        const Vec3Q& x = uvw_at(n.t, node_vert_[n.cell.v]);
        const auto s = box_side(x, block_lo_[b.v], block_hi_[b.v]);
        BlockFrame& f = cx_.block_frame[b.v];
        const int n_ext = (s[0] != 0) + (s[1] != 0) + (s[2] != 0);
        if (n_ext == 3) {
            f.corner[(s[0] > 0) | (s[1] > 0) << 1 | (s[2] > 0) << 2] = n.cell;
        } else if (n_ext == 2) {
            const int ax = s[0] == 0 ? 0 : s[1] == 0 ? 1 : 2;
            const auto oth = other_axes(ax);
            edge_nodes[block_edge_index(ax, s[oth[0]] > 0, s[oth[1]] > 0)].push_back({x[ax], n.cell});
        } else if (n_ext == 1) {
            const int sa = s[0] != 0 ? 0 : s[1] != 0 ? 1 : 2;
            f.side_nodes[static_cast<int>(make_dir(sa, s[sa] < 0))].push_back(n.cell);
        } else {
            fail(str("node ", n.cell.v, " of block ", b.v, " lies on no side of the block's box"));
        }
    }

    /// Post: block edge i's arcs chain from its low corner to its high corner. Refuses a gap or a missing
    /// corner node.
    void check_edge_chain(Block b, int i) const {
        const BlockFrame& f = cx_.block_frame[b.v];
        const int ax = i / 4;
        const auto oth = other_axes(ax);
        const int base = ((i >> 1) & 1) << oth[0] | (i & 1) << oth[1];
        const Node lo = f.corner[base], hi = f.corner[base | 1 << ax];
        if (!lo.valid() || !hi.valid()) fail(str("block ", b.v, ": a corner of block edge ", i, " is not a node"));
        Node at = lo;
        for (const HalfArc h : f.edge_arcs[i]) {
            if (cx_.halfarc_from(h) != at)
                fail(str("block ", b.v, ": the arcs of block edge ", i, " do not chain (arc ", h.arc().v, ")"));
            at = cx_.halfarc_to(h);
        }
        if (at != hi || f.edge_arcs[i].empty())
            fail(str("block ", b.v, ": the arcs of block edge ", i, " do not reach from corner ", base, " to corner ",
                     base | 1 << ax));
    }

    // ---------------------------------------------------------------- step 11: embedding
    void embed() {
        cx_.rebuild_incidence();
        mark_critical(cx_);
        emb_.fit_cells();
        for (std::uint32_t t = 0; t < m_.tet_capacity(); ++t)
            if (m_.alive(Tet{t})) emb_.set_block(Tet{t}, tet_block_[t]);
        for (std::uint32_t p = 0; p < cx_.n_patches(); ++p)
            for (const HalfFace h : patch_hfs_[p]) emb_.set_halfpatch(m_, h, HalfPatch(Patch{p}, 0));
        for (std::uint32_t a = 0; a < cx_.n_arcs(); ++a)
            for (const Edge e : arc_edges_[a]) emb_.set_arc(e, Arc{a});
        for (std::uint32_t n = 0; n < cx_.n_nodes(); ++n) emb_.set_node(node_vert_[n], Node{n});
        emb_.rebuild(m_);
    }

    /// Post: tet_uvw holds each tet's block chart (the exact values rounded to nearest), so every block
    /// lives in one chart in the model too; tets already in their block's chart keep their doubles.
    void write_block_charts() {
        for (std::uint32_t t = 0; t < m_.tet_capacity(); ++t)
            if (tet_moved_[t])
                for (int i = 0; i < 4; ++i) md_.mesh.tet_uvw[4 * t + i] = round_to_double(uvw_[4 * t + i]);
    }

    Model& md_;
    const TetMesh& m_;
    Complex& cx_;
    Embedding& emb_;
    const BuildInput& in_;

    std::vector<std::uint8_t> hf_wall_, hf_feature_, edge_feature_, vert_feature_;  // per element marks
    std::vector<Edge> feature_edges_;  // given and derived, increasing
    std::vector<Vert> feature_verts_;
    std::uint32_t n_derived_edges_ = 0, n_derived_verts_ = 0;
    std::vector<std::uint32_t> edge_walls_;                                        // wall faces per edge
    std::vector<Block> tet_block_;
    std::vector<std::vector<Tet>> block_tets_;
    std::vector<std::vector<HalfFace>> block_walls_;  // wall half-faces of the block's tets, increasing
    std::vector<Vec3Q> block_lo_, block_hi_;           // the block's UVW box (block chart)
    std::vector<Dir> hf_dir_;                          // outward normal of a wall half-face in its block
    std::vector<std::uint8_t> edge_arc_mark_;
    std::vector<std::uint32_t> vert_arc_begin_;        // CSR: arc edges per vertex
    std::vector<Edge> vert_arc_edge_;
    std::vector<Node> vert_node_;
    std::vector<Vert> node_vert_;
    std::vector<Arc> edge_arc_;
    std::vector<std::uint8_t> edge_fwd_;               // the arc runs edge_v 0 -> 1
    std::vector<std::vector<Edge>> arc_edges_;         // in arc order
    std::vector<HalfPatch> hf_patch_;
    std::vector<std::vector<HalfFace>> patch_hfs_;     // halfpatch 0's half-faces, increasing
    std::vector<RingTet> ring_;
    std::vector<Block> sector_blocks_;
    std::vector<Vec3Q> uvw_;              // 4 per tet: the exact chart; the block chart after flood_blocks
    std::vector<std::uint8_t> tet_moved_;  // the tet's block chart is not its own chart
    bool exact_given_ = false;
    bool split_ = false;  // report toroidal / self-adjacent blocks as SplitRequest
    FaceTransitions tr_;
    SingularEdges sing_;
};

}  // namespace

HalfFace find_face(const TetMesh& m, Vert a, Vert b, Vert c) {
    if (a == b || b == c || a == c) return HalfFace{};
    const Edge e = m.find_edge(a, b);
    if (!e.valid()) return HalfFace{};
    std::vector<RingTet> ring;
    m.edge_ring(e, ring);
    for (const RingTet& r : ring) {
        const int lc = m.local_vert(r.t, c);
        if (lc < 0) continue;
        return hf(r.t, lc == r.lc ? r.ld : r.lc);
    }
    return HalfFace{};
}

namespace {

/// The model's mesh, charts, walls and features as arrays (live elements only, vertices renumbered in
/// order; the identity when nothing is dead). Walls: the input's plus the split walls so far.
SeamlessArrays to_arrays(const TetMesh& m, std::vector<Vec3Q> uvw, const BuildInput& in, const std::vector<Tet>& block) {
    SeamlessArrays a;
    std::vector<std::uint32_t> vid(m.vert_capacity(), NONE);
    for (std::uint32_t v = 0; v < m.vert_capacity(); ++v)
        if (m.alive(Vert{v})) vid[v] = static_cast<std::uint32_t>(a.pos.size()), a.pos.push_back(m.pos(Vert{v}));
    std::vector<std::uint8_t> in_block(m.tet_capacity(), 0);
    for (const Tet t : block) in_block[t.v] = 1;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        if (!m.alive(Tet{t})) continue;
        std::array<std::uint32_t, 4> q{};
        for (int i = 0; i < 4; ++i) q[i] = vid[m.vert(Tet{t}, i).v], a.uvw.push_back(std::move(uvw[4 * t + i]));
        a.tets.push_back(q);
        a.in_block.push_back(in_block[t]);
    }
    auto tri = [&](HalfFace h) {
        const auto v = m.hf_verts(h);
        return std::array<std::uint32_t, 3>{vid[v[0].v], vid[v[1].v], vid[v[2].v]};
    };
    for (const HalfFace h : in.walls) a.walls.push_back(tri(h));
    for (const auto& q : in.wall_triangles) a.walls.push_back({vid[q[0].v], vid[q[1].v], vid[q[2].v]});
    for (const Vert v : in.feature_verts) a.feature_verts.push_back(vid[v.v]);
    for (const Edge e : in.feature_edges) a.feature_edges.push_back({vid[m.edge_v(e, 0).v], vid[m.edge_v(e, 1).v]});
    for (const HalfFace h : in.feature_faces) a.feature_faces.push_back(tri(h));
    return a;
}

/// The input of the next build round: the mesh rebuilt from the arrays (tet_uvw = the exact charts
/// rounded), walls as triangles, features looked up in the new mesh.
struct Round {
    TetMesh mesh;
    std::vector<Vec3Q> uvw;
    std::vector<std::array<Vert, 3>> walls;
    std::vector<Vert> fv;
    std::vector<Edge> fe;
    std::vector<HalfFace> ff;
    BuildInput in;
};

void from_arrays(SeamlessArrays& a, Round& r) {
    std::vector<Vec3> d(a.uvw.size());
    for (std::size_t i = 0; i < a.uvw.size(); ++i) d[i] = round_to_double(a.uvw[i]);
    try {
        r.mesh = TetMesh::from_arrays(a.pos, a.tets, d);
    } catch (const MeshError& e) {
        throw BuildError(str("splitting a block made an invalid tet mesh: ", e.what()));
    }
    r.uvw = std::move(a.uvw);
    r.walls.clear();
    for (const auto& w : a.walls) r.walls.push_back({Vert{w[0]}, Vert{w[1]}, Vert{w[2]}});
    r.fv.clear();
    for (const auto v : a.feature_verts) r.fv.push_back(Vert{v});
    r.fe.clear();
    for (const auto& e : a.feature_edges) r.fe.push_back(r.mesh.find_edge(Vert{e[0]}, Vert{e[1]}));
    r.ff.clear();
    for (const auto& f : a.feature_faces) r.ff.push_back(find_face(r.mesh, Vert{f[0]}, Vert{f[1]}, Vert{f[2]}));
    r.in = BuildInput{};
    r.in.wall_triangles = r.walls;
    r.in.feature_verts = r.fv;
    r.in.feature_edges = r.fe;
    r.in.feature_faces = r.ff;
}

}  // namespace

std::unique_ptr<Model> build_complex(TetMesh mesh, const BuildInput& in, const BuildOptions& opt) {
    return build_complex(std::move(mesh), {}, in, opt);
}

std::unique_ptr<Model> build_complex(TetMesh mesh, std::vector<Vec3Q> exact_uvw, const BuildInput& in, const BuildOptions& opt) {
    BuildStats stats;
    Round round;  // after the first split: the rebuilt input
    const BuildInput* cur = &in;
    for (;;) {
        auto md = make_model(std::move(mesh));
        Builder builder(*md, *cur, std::move(exact_uvw), opt.split_blocks);
        try {
            builder.run();
        } catch (const SplitRequest& r) {
            if (stats.toroidal_splits + stats.self_adjacent_splits >= opt.max_splits)
                throw BuildError(str(r.what(), ": still there after ", opt.max_splits, " splits (BuildOptions::max_splits)"));
            std::vector<Vec3Q> charts = builder.take_block_uvw();
            if (charts.empty()) charts = exact_charts(md->mesh, cur->exact_uvw);
            SeamlessArrays a = to_arrays(md->mesh, std::move(charts), *cur, r.tets);
            SplitResult res;
            try {
                res = split_at_iso_value(a, r.plan, choose_iso_value(a, r.plan));
            } catch (const std::runtime_error& e) {
                throw BuildError(str(r.what(), ": splitting it failed: ", e.what()));
            }
            ++(r.toroidal ? stats.toroidal_splits : stats.self_adjacent_splits);
            if (r.vertex_only) ++stats.vertex_contact_splits;
            stats.edges_split += res.edges_split;
            stats.walls_added += res.walls_added;
            stats.splits.push_back(str(r.toroidal ? "toroidal" : "self-adjacent", " block ", r.block.v,
                                       r.vertex_only ? " (touching itself at vertices only)" : "", ": ",
                                       "uvw"[r.plan.axis], " = ", res.iso, r.toroidal ? str(" mod ", r.plan.period) : std::string(),
                                       ", ", res.edges_split, " edges split, ", res.walls_added, " wall faces added"));
            from_arrays(a, round);
            mesh = std::move(round.mesh);
            exact_uvw = std::move(round.uvw);
            cur = &round.in;
            continue;
        }
        stats.derived_feature_edges = builder.n_derived_edges();
        stats.derived_feature_verts = builder.n_derived_verts();
        if (opt.stats) *opt.stats = stats;
        if (opt.block_uvw) *opt.block_uvw = builder.take_block_uvw();
        md->feature_verts = builder.feature_verts();
        md->feature_edges = builder.feature_edges();
        md->feature_faces.assign(cur->feature_faces.begin(), cur->feature_faces.end());
        md->mesh.listener = opt.attach_embedding ? &md->emb : nullptr;  // NB: never a listener of another model
        return md;
    }
}

}  // namespace hexc
