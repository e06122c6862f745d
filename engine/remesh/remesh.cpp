#include "remesh/remesh.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <stdexcept>

#include "mesh/ops.hpp"

namespace hexc::remesh {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

/// The six dihedral angles (degrees) of (p0..p3), via the outward face normals: the angle at the edge
/// shared by faces k and l is pi minus the angle between their normals.
template <class F>
void for_dihedrals(const std::array<Vec3, 4>& p, F&& f) {
    std::array<Vec3, 4> n;
    for (int k = 0; k < 4; ++k) {
        const auto& fv = local::face_vert[k];
        n[k] = (p[fv[1]] - p[fv[0]]).cross(p[fv[2]] - p[fv[0]]);
    }
    for (int k = 0; k < 4; ++k)
        for (int l = k + 1; l < 4; ++l) {
            const double nk = n[k].norm(), nl = n[l].norm();
            if (!(nk > 0 && nl > 0)) {
                f(0.0);
                continue;
            }
            const double c = std::clamp(n[k].dot(n[l]) / (nk * nl), -1.0, 1.0);
            f(180.0 - std::acos(c) * kDeg);
        }
}

/// The smallest dihedral angle is the one whose outward normals are closest to opposite: the smallest
/// cosine between two unit face normals, c, gives it as 180° - acos(c). The candidate loop compares c
/// (monotone in the angle) and takes one acos per candidate instead of one per tet. -1 (0°) when flat.
/// Face `known` (when >= 0) takes the unit normal nk instead of computing it (a moving tet's fixed face).
double normal_cos(const std::array<Vec3, 4>& p, int known, const Vec3& nk) {
    std::array<Vec3, 4> n;
    for (int k = 0; k < 4; ++k) {
        if (k == known) {
            n[k] = nk;
            continue;
        }
        const auto& fv = local::face_vert[k];
        n[k] = (p[fv[1]] - p[fv[0]]).cross(p[fv[2]] - p[fv[0]]);
        const double l = n[k].norm();
        if (!(l > 0)) return -1;
        n[k] /= l;
    }
    double c = 1;
    for (int k = 0; k < 4; ++k)
        for (int l = k + 1; l < 4; ++l) c = std::min(c, n[k].dot(n[l]));
    return std::clamp(c, -1.0, 1.0);
}

double min_normal_cos4(const std::array<Vec3, 4>& p) { return normal_cos(p, -1, Vec3::Zero()); }

double angle_of_cos(double c) { return 180.0 - std::acos(c) * kDeg; }
double cos_of_angle(double a) { return std::cos((180.0 - a) / kDeg); }

double min_dihedral4(const std::array<Vec3, 4>& p) { return angle_of_cos(min_normal_cos4(p)); }

std::array<Vec3, 4> corners(const TetMesh& m, Tet t) {
    return {m.pos(m.vert(t, 0)), m.pos(m.vert(t, 1)), m.pos(m.vert(t, 2)), m.pos(m.vert(t, 3))};
}

std::array<Vec3, 4> charts(const TetMesh& m, Tet t) {
    const Vec3* u = &m.tet_uvw[4 * t.v];
    return {u[0], u[1], u[2], u[3]};
}

bool positive4(const std::array<Vec3, 4>& p) { return orient3d(p[0], p[1], p[2], p[3]) > 0; }

/// det(p1 - p0, p2 - p0, p3 - p0) in doubles: the cheap orientation filter of the candidate loop (the
/// exact orient3d decides for the candidate that wins).
double volume6(const std::array<Vec3, 4>& p) { return (p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0])); }

/// The largest cosine of the tet's twelve face angles (the smallest face angle is its acos); 1 when two
/// corners coincide. Cosines, not angles: the candidate loop only compares.
double max_face_cos(const std::array<Vec3, 4>& p) {
    Vec3 u[4][4];
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) {
            const Vec3 d = p[j] - p[i];
            const double n = d.norm();
            if (!(n > 0)) return 1;
            u[i][j] = d / n;
            u[j][i] = -u[i][j];
        }
    double c = -1;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            for (int k = j + 1; k < 4; ++k)
                if (j != i && k != i) c = std::max(c, u[i][j].dot(u[i][k]));
    return c;
}

/// One chart coordinate equal up to rounding (as same_chart_point): an iso-line's or iso-plane's constant.
bool same_coordinate(double a, double b) { return std::abs(a - b) <= 1e-9 * (1.0 + std::abs(a)); }

/// Barycentric coordinates of p in the tet x by Cramer's rule; false when the tet is flat in doubles.
bool bary_tet(const std::array<Vec3, 4>& x, const Vec3& p, std::array<double, 4>& b) {
    const double v = volume6(x);
    if (!(std::abs(v) > 0)) return false;
    for (int i = 0; i < 4; ++i) {
        std::array<Vec3, 4> y = x;
        y[i] = p;
        b[i] = volume6(y) / v;
    }
    return std::isfinite(b[0] + b[1] + b[2] + b[3]);
}

/// The gain an operation must bring to the worst angle it touches (degrees): 2% of it, at most 0.1°.
/// Smaller steps would be committed, re-queued and retried for almost nothing (the old loop's main cost).
double required_gain(double before) { return std::max(1e-9, std::min(0.1, 0.02 * before)); }

/// One tet around a vertex that moves (its star, or the children of a split that is being planned): the
/// corners and chart coordinates, the moving one at `slot`.
struct MovingTet {
    std::array<Vec3, 4> x, u;
    int slot;
    // what does not move, computed once (the candidate loop evaluates the tet many times)
    std::array<int, 3> o{};      ///< the fixed corners' local indices
    Vec3 fixed_normal;           ///< unit normal of the face opposite the moving corner (min_normal_cos4's)
    std::array<Vec3, 3> e;       ///< unit edges o[0]->o[1], o[0]->o[2], o[1]->o[2]
    bool flat = false;           ///< the fixed face is degenerate: every position is flat
};

MovingTet moving_tet(const std::array<Vec3, 4>& x, const std::array<Vec3, 4>& u, int slot) {
    MovingTet t{x, u, slot, {}, Vec3::Zero(), {}, false};
    int n = 0;
    for (int i = 0; i < 4; ++i)
        if (i != slot) t.o[n++] = i;
    const auto& fv = local::face_vert[slot];
    const Vec3 nf = (x[fv[1]] - x[fv[0]]).cross(x[fv[2]] - x[fv[0]]);
    const double l = nf.norm();
    t.flat = !(l > 0);
    t.fixed_normal = t.flat ? Vec3::Zero() : Vec3(nf / l);
    const std::array<std::pair<int, int>, 3> pairs{{{0, 1}, {0, 2}, {1, 2}}};
    for (int k = 0; k < 3; ++k) {
        const Vec3 d = x[t.o[pairs[k].second]] - x[t.o[pairs[k].first]];
        const double dl = d.norm();
        t.flat = t.flat || !(dl > 0);
        t.e[k] = dl > 0 ? Vec3(d / dl) : Vec3::Zero();
    }
    return t;
}

/// min_normal_cos4 of t with its moving corner at p (bit-identical; the fixed face's normal reused).
double moved_normal_cos(const MovingTet& t, const Vec3& p) {
    if (t.flat) return -1;
    std::array<Vec3, 4> x = t.x;
    x[t.slot] = p;
    return normal_cos(x, t.slot, t.fixed_normal);
}

/// The largest cosine of the face angles of t's three faces at its moving corner p (the fixed face's
/// angles are old ones, under every cap by construction).
double moved_face_cos(const MovingTet& t, const Vec3& p) {
    std::array<Vec3, 3> up;
    for (int a = 0; a < 3; ++a) {
        const Vec3 d = t.x[t.o[a]] - p;
        const double n = d.norm();
        if (!(n > 0)) return 1;
        up[a] = d / n;
    }
    const std::array<std::pair<int, int>, 3> pairs{{{0, 1}, {0, 2}, {1, 2}}};
    double c = -1;
    for (int k = 0; k < 3; ++k) {
        const auto [a, b] = pairs[k];
        c = std::max({c, up[a].dot(up[b]), -up[a].dot(t.e[k]), up[b].dot(t.e[k])});
    }
    return c;
}

/// Where a moving vertex may go, keeping its cell (paper App. A.3: a vertex shift inside its cell's image).
///   interior: anywhere inside one of the old tets `cells` (charted by that tet);
///   patch:    onto a point of one of the old patch triangles `fan` (the patch's iso-coordinate kept);
///   segment:  along one of the segments `segs` (an arc's edges; the edge of a split on the boundary or
///             on an arc), the coordinates constant along the segment kept exactly.
struct Domain {
    enum class Kind { interior, patch, segment } kind = Kind::interior;
    std::vector<std::pair<std::array<Vec3, 4>, std::array<Vec3, 4>>> cells;
    struct Tri {
        std::array<Vec3, 3> x, u;
    };
    std::vector<Tri> fan;
    int iso = -1;
    double iso_value = 0;
    Vec3 normal = Vec3::Zero();  ///< the fan's area-weighted normal: the patch's tangent plane at the vertex
    struct Seg {
        Vec3 a, b, ua, ub;
        double lo, hi;  ///< the allowed parameters along a -> b
    };
    std::vector<Seg> segs;
    /// Adds a patch triangle; the normal sums them, each turned to the side of the first.
    void add_tri(const Tri& f) {
        Vec3 n = (f.x[1] - f.x[0]).cross(f.x[2] - f.x[0]);
        if (!fan.empty() && n.dot(normal) < 0) n = -n;
        normal += n;
        fan.push_back(f);
    }
    /// Ends a patch domain: the unit normal and the chart coordinate that is constant (= w0's) on every
    /// fan corner, the patch's iso-plane. False when there is none (not one chart) or the fan is flat.
    bool finish_patch(const Vec3& w0) {
        if (fan.empty() || !(normal.norm() > 0)) return false;
        normal.normalize();
        for (int k = 0; k < 3 && iso < 0; ++k) {
            bool same = true;
            for (const auto& f : fan)
                for (const Vec3& u : f.u) same = same && same_coordinate(u[k], w0[k]);
            if (same) iso = k, iso_value = w0[k];
        }
        return iso >= 0;
    }
    void clear(Kind k) {
        kind = k;
        cells.clear();
        fan.clear();
        segs.clear();
        iso = -1;
        normal = Vec3::Zero();
    }
};

/// The greedy loop's state: queue, buffers, counters.
class Remesher {
public:
    Remesher(TetMesh& m, const Embedding& emb, const RemeshOptions& opt, RemeshStats& st)
        : m_(m), emb_(emb), opt_(opt), st_(st) {
        const double c = std::cos(opt.target_min_dihedral / kDeg);
        target_face_cos_ = opt.keep_face_angle ? c : 1;
    }

    void run();

private:
    struct Key {
        double q;
        std::uint32_t t, gen;
        bool operator>(const Key& o) const { return q != o.q ? q > o.q : t > o.t; }
    };
    /// The tet's smallest dihedral angle, cached per tet slot until invalidate(t): a relocation, collapse,
    /// split or flip invalidates every tet whose corners it moves or whose row it rewrites.
    double qual(Tet t) {
        if (t.v >= qc_.size()) grow();
        fresh(t);
        if (std::isnan(qc_[t.v])) qc_[t.v] = min_dihedral4(corners(m_, t));
        return qc_[t.v];
    }
    /// The largest cosine of the tet's face angles, cached like qual() (computed only for tets an
    /// operation touches: most tets are above the target and never asked).
    double face_cos(Tet t) {
        if (t.v >= qc_.size()) grow();
        fresh(t);
        if (std::isnan(fc_[t.v])) fc_[t.v] = max_face_cos(corners(m_, t));
        return fc_[t.v];
    }
    /// Forgets the cached values of a slot that was freed and reused since.
    void fresh(Tet t) {
        if (qgen_[t.v] != m_.tet_gen[t.v]) {
            qc_[t.v] = fc_[t.v] = std::nan("");
            qgen_[t.v] = m_.tet_gen[t.v];
        }
    }
    void grow() {
        if (qc_.size() < m_.tet_capacity()) {
            qc_.resize(m_.tet_capacity(), std::nan(""));
            fc_.resize(m_.tet_capacity(), std::nan(""));
            qgen_.resize(m_.tet_capacity(), 0);
            tries_.resize(m_.tet_capacity(), 0);
            tries_gen_.resize(m_.tet_capacity(), 0);
        }
    }
    void invalidate(Tet t) {
        if (t.v < qc_.size()) qc_[t.v] = fc_[t.v] = std::nan("");
    }
    void push(Tet t) {
        const double q = qual(t);
        if (q < opt_.target_min_dihedral) heap_.push({q, t.v, m_.tet_gen[t.v]});
    }
    void push_star(Vert v) {
        m_.vert_star(v, star_);
        for (const Tet t : star_) push_changed(t);
    }
    /// Queues t after an operation changed it, and marks its corners' stars as changed (stamp_): a
    /// relocation that failed at a vertex is not tried again until its star changes.
    void push_changed(Tet t) {
        for (int i = 0; i < 4; ++i) {
            const Vert v = m_.vert(t, i);
            if (v.v >= stamp_.size()) stamp_.resize(m_.vert_capacity(), 0), failed_at_.resize(m_.vert_capacity(), 0);
            ++stamp_[v.v];
        }
        push(t);
    }
    /// The stars of e's ends as they are now: a change to any tet around e changes it.
    [[nodiscard]] std::array<std::uint32_t, 3> edge_key(Edge e) {
        const Vert a = m_.edge_v(e, 0), b = m_.edge_v(e, 1);
        if (std::max(a.v, b.v) >= stamp_.size()) stamp_.resize(m_.vert_capacity(), 0), failed_at_.resize(m_.vert_capacity(), 0);
        return {a.v, b.v, stamp_[a.v] + stamp_[b.v] + 1};
    }
    /// Whether relocating v failed before and its star has not changed since.
    bool failed_before(Vert v) const { return v.v < failed_at_.size() && failed_at_[v.v] == stamp_[v.v] + 1; }
    void note_failure(Vert v) {
        if (v.v >= stamp_.size()) stamp_.resize(m_.vert_capacity(), 0), failed_at_.resize(m_.vert_capacity(), 0);
        failed_at_[v.v] = stamp_[v.v] + 1;
    }
    void committed(const char* what) {
        if (opt_.after_op) opt_.after_op(what);
    }
    /// The face-angle floor of an operation as a cosine cap: no new face angle below the smallest old one
    /// it replaces or the target, whichever is smaller (so the minimum face angle never drops either).
    [[nodiscard]] double face_cap(double old_max_cos) const { return std::max(old_max_cos, target_face_cos_); }
    /// Whether the popped tet may be worked on once more (opt.max_tries per tet slot and generation).
    bool take_try(Tet t);
    bool improve(Tet t);
    /// Relocation of v for the popped tet of quality `level`: refused at once when v's star holds a worse
    /// tet (it was popped before and stayed, so it is locked: the star's minimum cannot rise).
    bool try_relocate(Vert v, double level);
    bool try_flip_23(HalfFace h);
    bool try_flip_32(Edge e);
    bool try_collapse(Edge e, Vert from);
    bool try_split(Edge e);
    /// try_split's work, without the cache of failures: plans the split and commits it when it pays.
    bool plan_split(Edge e);
    /// Whether the tets of `tets` agree on the chart coordinates of every shared vertex.
    bool one_chart(const std::vector<Tet>& tets);
    /// Whether moving boundary vertex v (star in star_) to p keeps every boundary face at v in its plane
    /// (faces containing `keep` are skipped: a collapse onto keep frees them), so the domain keeps its shape.
    bool keeps_boundary(Vert v, const Vec3& p, Vert keep = Vert{}) const;

    // ---- the moving vertex (mv_, dom_): relocation of a corner, or the new vertex of a split
    /// The smallest dihedral angle of mv_ with the moving corner at p, or -1 when a tet turns flat or
    /// inverted (doubles), a face angle falls under the cap, or an angle is <= floor (the candidate
    /// cannot win: stop early, and move that tet to the front so the next candidate meets it first).
    double eval(const Vec3& p, double floor, double cap, int* worst);
    /// Snaps p into the domain: the point itself or its projection, and its chart coordinates.
    bool snap(const Vec3& p, Vec3& q, Vec3& w) const;
    /// Exact: every tet of mv_ strictly positive in XYZ and in the chart with the moving corner at (p, w).
    bool exact_positive(const Vec3& p, const Vec3& w) const;
    /// The gradient (degrees per length) of mv_[i]'s smallest dihedral angle in its moving corner at p,
    /// projected onto the domain's directions (one per segment, or the patch's tangent plane).
    void directions(int i, const Vec3& p, std::vector<Vec3>& out) const;
    /// Greedy ascent of the worst angle of mv_ from (p0, q0): the neighbour average (`centre`), then up to
    /// opt.ascent_steps steps along the worst tet's gradient, each with ten halvings from a step of at
    /// most scale / 2. Each accepted point is snapped, strictly better and exactly positive. Whether it
    /// moved; the best point found in (p, w, q). Where two tets pull the vertex apart the ascent stops.
    bool ascend(const Vec3& p0, double q0, double cap, const Vec3& centre, double scale, Vec3& p, Vec3& w,
                double& q);
    bool boundary_ok(const Vec3& p) const { return !mv_boundary_ || keeps_boundary(mv_vert_, p); }

    TetMesh& m_;
    const Embedding& emb_;
    const RemeshOptions& opt_;
    RemeshStats& st_;
    double target_face_cos_ = 1;
    std::priority_queue<Key, std::vector<Key>, std::greater<>> heap_;
    std::vector<Tet> star_, star2_, both_;
    std::vector<RingTet> ring_;
    std::vector<double> qc_, fc_, sq_;
    std::vector<std::uint32_t> qgen_, tries_gen_;
    std::vector<std::uint8_t> tries_;
    std::vector<std::uint32_t> stamp_, failed_at_;  ///< per vertex slot: changes of its star; stamp + 1 of a failed relocation
    std::vector<std::array<std::uint32_t, 3>> split_failed_;  ///< per edge slot: edge_key() of a failed split
    std::vector<MovingTet> mv_;
    std::vector<int> order_;
    Domain dom_;
    Vert mv_vert_;
    bool mv_boundary_ = false;
    std::vector<Vec3> dirs_;
};

bool Remesher::take_try(Tet t) {
    grow();
    if (tries_gen_[t.v] != m_.tet_gen[t.v]) tries_gen_[t.v] = m_.tet_gen[t.v], tries_[t.v] = 0;
    if (tries_[t.v] >= opt_.max_tries) return false;
    ++tries_[t.v];
    return true;
}

bool Remesher::one_chart(const std::vector<Tet>& tets) {
    if (remesh::one_chart(m_, tets)) return true;
    ++st_.chart_refusals;
    return false;
}

bool Remesher::keeps_boundary(Vert v, const Vec3& p, Vert keep) const {
    const Vec3 d = p - m_.pos(v);
    for (const Tet t : star_) {
        const int lv = m_.local_vert(t, v);
        for (int lf = 0; lf < 4; ++lf) {
            if (lf == lv || !m_.is_boundary(hf(t, lf))) continue;
            const auto f = m_.hf_verts(hf(t, lf));
            if (keep.valid() && (f[0] == keep || f[1] == keep || f[2] == keep)) continue;
            const Vec3 n = (m_.pos(f[1]) - m_.pos(f[0])).cross(m_.pos(f[2]) - m_.pos(f[0]));
            // within 1e-9 rad of the face's plane: exact for planar sides, refused on curved ones
            if (!(std::abs(n.dot(d)) <= 1e-9 * n.norm() * d.norm())) return false;
        }
    }
    return true;
}

double Remesher::eval(const Vec3& p, double floor, double cap, int* worst) {
    const double floor_c = floor < 0 ? -2 : cos_of_angle(std::min(floor, 180.0));
    double c = 2;
    for (std::size_t k = 0; k < order_.size(); ++k) {
        const int i = order_[k];
        const MovingTet& t = mv_[i];
        std::array<Vec3, 4> x = t.x;
        x[t.slot] = p;
        const double a = volume6(x) > 0 ? moved_normal_cos(t, p) : -2;
        if (a <= floor_c || a == -1 || moved_face_cos(t, p) > cap) {
            std::swap(order_[0], order_[k]);  // the tet that refused comes first next time
            return -1;
        }
        if (a < c) {
            c = a;
            if (worst) *worst = i;
        }
    }
    return c > 1 ? 180 : angle_of_cos(c);
}

bool Remesher::snap(const Vec3& p, Vec3& q, Vec3& w) const {
    switch (dom_.kind) {
        case Domain::Kind::interior:
            for (const auto& [x, u] : dom_.cells) {
                if (!chart_point_in(x, u, p, w)) continue;
                q = p;
                return true;
            }
            return false;
        case Domain::Kind::patch:
            for (const auto& f : dom_.fan) {
                const Vec3 e1 = f.x[1] - f.x[0], e2 = f.x[2] - f.x[0], r = p - f.x[0];
                const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2);
                const double den = d11 * d22 - d12 * d12;
                if (!(den > 0)) continue;
                const double y = (d22 * r.dot(e1) - d12 * r.dot(e2)) / den, z = (d11 * r.dot(e2) - d12 * r.dot(e1)) / den;
                const double x = 1 - y - z;
                if (x < 0 || y < 0 || z < 0) continue;
                q = x * f.x[0] + y * f.x[1] + z * f.x[2];
                w = x * f.u[0] + y * f.u[1] + z * f.u[2];
                w[dom_.iso] = dom_.iso_value;
                return true;
            }
            return false;
        case Domain::Kind::segment: {
            // the segment nearest p, at the clamped projection's parameter
            double best = std::numeric_limits<double>::infinity();
            for (const auto& sg : dom_.segs) {
                const Vec3 d = sg.b - sg.a;
                const double s = std::clamp((p - sg.a).dot(d) / d.squaredNorm(), sg.lo, sg.hi);
                if (!std::isfinite(s)) continue;
                const Vec3 x = sg.a + s * d;
                const double dist = (x - p).squaredNorm();
                if (!(dist < best)) continue;
                best = dist;
                q = x;
                w = chart_on_segment(sg.ua, sg.ub, s);
            }
            return std::isfinite(best);
        }
    }
    return false;
}

bool Remesher::exact_positive(const Vec3& p, const Vec3& w) const {
    for (const MovingTet& t : mv_) {
        std::array<Vec3, 4> x = t.x, u = t.u;
        x[t.slot] = p;
        u[t.slot] = w;
        if (!positive4(x) || !positive4(u)) return false;
    }
    return true;
}

void Remesher::directions(int i, const Vec3& p, std::vector<Vec3>& out) const {
    std::array<Vec3, 4> x = mv_[i].x;
    const int s = mv_[i].slot;
    x[s] = p;
    double len = 0;
    for (int k = 0; k < 4; ++k)
        if (k != s) len = std::max(len, (x[k] - p).norm());
    const double h = 1e-7 * len, q0 = min_dihedral4(x);
    Vec3 g;
    for (int k = 0; k < 3; ++k) {
        x[s] = p;
        x[s][k] += h;
        g[k] = (min_dihedral4(x) - q0) / h;
    }
    out.clear();
    if (!g.allFinite()) return;
    switch (dom_.kind) {
        case Domain::Kind::interior: out.push_back(g); break;
        case Domain::Kind::patch: out.push_back(g - g.dot(dom_.normal) * dom_.normal); break;
        case Domain::Kind::segment:
            for (const auto& sg : dom_.segs) {
                const Vec3 d = (sg.b - sg.a).normalized();
                const double gd = g.dot(d);
                out.push_back(gd * d);
            }
            break;
    }
}

bool Remesher::ascend(const Vec3& p0, double q0, double cap, const Vec3& centre, double scale, Vec3& p, Vec3& w,
                      double& q) {
    p = p0;
    q = q0;
    bool moved = false;
    // accepts x (snapped) when it is strictly better and exactly valid; returns the worst tet's index
    int worst = -1;
    auto accept = [&](const Vec3& x) {
        Vec3 y = x, wy;
        int wi = -1;
        double a = -1;
        // an interior point is its own snap: the cheap quality test first, the cell search after
        if (dom_.kind == Domain::Kind::interior) {
            if (y == p || (a = eval(y, q + 1e-9, cap, &wi)) < 0 || !snap(x, y, wy)) return false;
        } else {
            if (!snap(x, y, wy) || y == p || (a = eval(y, q + 1e-9, cap, &wi)) < 0) return false;
        }
        if (!boundary_ok(y) || !exact_positive(y, wy)) return false;
        p = y, w = wy, q = a, worst = wi, moved = true;
        return true;
    };
    // the neighbour average first: cheap and often most of the gain for a vertex in a regular star
    for (const double alpha : {1.0, 0.5})
        if (accept(p0 + alpha * (centre - p0))) break;
    if (worst < 0) (void)eval(p, -1, 2, &worst);
    // then steepest ascent of the worst tet's angle, a few steps
    for (int it = 0; it < opt_.ascent_steps && worst >= 0; ++it) {
        directions(worst, p, dirs_);
        bool stepped = false;
        for (const Vec3& g : dirs_) {
            const double gn = g.norm();
            if (!(gn > 0)) continue;
            // the step that would reach the target at the current slope, at most half the star's scale
            double s = std::min(0.5 * scale, (opt_.target_min_dihedral - q) / gn + 1e-3 * scale);
            // ten halvings: a sliver next to a node may improve only within 1e-3 of the first step
            for (int b = 0; b < 10 && !stepped; ++b, s *= 0.5) stepped = accept(p + s * (g / gn));
            if (stepped) break;
        }
        if (!stepped) break;
    }
    return moved;
}

bool Remesher::try_relocate(Vert v, double level) {
    if (emb_.node_of(v).valid()) return false;  // nodes never move
    if (failed_before(v)) return false;  // the same star, the same (deterministic) failure
    m_.vert_star(v, star_);
    for (const Tet t : star_)
        if (qual(t) < level) return false;
    const Vec3 p0 = m_.pos(v);
    // the star as moving tets, worst first; the face-angle cap from the star's old faces
    mv_.clear();
    double before = 180, old_cos = -1, scale = 0;
    for (const Tet t : star_) {
        const int lv = m_.local_vert(t, v);
        mv_.push_back(moving_tet(corners(m_, t), charts(m_, t), lv));
        before = std::min(before, qual(t));
        old_cos = std::max(old_cos, face_cos(t));
    }
    order_.resize(mv_.size());
    for (std::size_t i = 0; i < mv_.size(); ++i) order_[i] = int(i);
    sq_.resize(star_.size());
    for (std::size_t i = 0; i < star_.size(); ++i) sq_[i] = qc_[star_[i].v];  // fresh: qual() ran above
    std::sort(order_.begin(), order_.end(), [&](int a, int b) { return sq_[a] < sq_[b] || (sq_[a] == sq_[b] && a < b); });
    // the neighbour average over the star's corners (a neighbour counts once per tet it shares with v:
    // a weighted Laplacian, without the neighbour search)
    Vec3 centre = Vec3::Zero();
    for (const MovingTet& t : mv_)
        for (int i = 0; i < 4; ++i)
            if (i != t.slot) {
                centre += t.x[i];
                scale += (t.x[i] - p0).norm();
            }
    centre /= 3.0 * double(mv_.size());
    scale /= 3.0 * double(mv_.size());
    mv_vert_ = v;
    mv_boundary_ = m_.is_boundary(v);
    if (emb_.on_arc(v)) {
        // along one of its two arc edges (the arc is an iso-line of the chart: its constant coordinates stay)
        dom_.clear(Domain::Kind::segment);
        for (std::size_t i = 0; i < star_.size(); ++i) {
            const Tet t = star_[i];
            for (int k = 0; k < 6; ++k) {
                const Edge e = m_.edge(t, k);
                if (!emb_.arc_of(e).valid() || (m_.edge_v(e, 0) != v && m_.edge_v(e, 1) != v)) continue;
                const Vert o = m_.edge_v(e, 0) == v ? m_.edge_v(e, 1) : m_.edge_v(e, 0);
                const Vec3 po = m_.pos(o);
                bool known = false;
                for (const auto& sg : dom_.segs) known = known || sg.b == po;
                if (known) continue;
                dom_.segs.push_back({p0, po, m_.tet_uvw[4 * t.v + m_.local_vert(t, v)],
                                     m_.tet_uvw[4 * t.v + m_.local_vert(t, o)], 0.0, 0.9});
            }
        }
        if (dom_.segs.size() != 2) {
            note_failure(v);
            return false;
        }
        centre = 0.5 * (dom_.segs[0].b + dom_.segs[1].b);  // the arc's own Laplacian target
    } else if (emb_.on_patch(v)) {
        // onto a point of the old patch fan (its faces lie in one iso-plane of the chart, which is kept)
        dom_.clear(Domain::Kind::patch);
        for (std::size_t i = 0; i < star_.size(); ++i) {
            const Tet t = star_[i];
            const int lv = m_.local_vert(t, v);
            for (int lf = 0; lf < 4; ++lf) {
                if (lf == lv || !emb_.halfpatch_of(hf(t, lf)).valid()) continue;
                Domain::Tri f;
                const auto& fv = local::face_vert[lf];
                for (int j = 0; j < 3; ++j) f.x[j] = mv_[i].x[fv[j]], f.u[j] = mv_[i].u[fv[j]];
                // each patch face twice at most (from both sides): keep one
                bool known = false;
                for (const auto& g : dom_.fan)
                    known = known || (std::is_permutation(g.x.begin(), g.x.end(), f.x.begin()));
                if (!known) dom_.add_tri(f);
            }
        }
        if (!dom_.finish_patch(mv_[0].u[mv_[0].slot])) {
            note_failure(v);
            return false;
        }
    } else {
        // interior: anywhere inside the old star, charted by the tet that contains the point
        dom_.clear(Domain::Kind::interior);
        for (const MovingTet& t : mv_) dom_.cells.emplace_back(t.x, t.u);
    }
    Vec3 p = p0, w = Vec3::Zero();
    double q = before;
    if (!ascend(p0, before, face_cap(old_cos), centre, scale, p, w, q) || !(q >= before + required_gain(before)) ||
        !one_chart(star_)) {
        note_failure(v);
        return false;
    }
    place_vertex(m_, star_, v, p, w);
    for (const Tet t : star_) invalidate(t);
    ++st_.relocations;
    committed("relocate");
    for (const Tet t : star_) push_changed(t);
    return true;
}

bool Remesher::try_flip_23(HalfFace h) {
    const HalfFace o = m_.opp(h);
    if (!o.valid()) return false;
    const Tet t0 = tet_of(h), t1 = tet_of(o);
    const auto f = m_.hf_verts(h);
    const Vert d = m_.vert(t0, lf_of(h)), e = m_.vert(t1, lf_of(o));
    const double before = std::min(qual(t0), qual(t1));
    const double cap = face_cap(std::max(face_cos(t0), face_cos(t1)));
    double after = 180;
    for (int k = 0; k < 3; ++k) {
        const std::array<Vec3, 4> x{m_.pos(f[k]), m_.pos(f[(k + 1) % 3]), m_.pos(d), m_.pos(e)};
        after = std::min(after, min_dihedral4(x));
        if (!(after >= before + required_gain(before)) || max_face_cos(x) > cap) return false;
    }
    if (can_flip_23(m_, h) != Refusal::none) return false;
    invalidate(t0);
    invalidate(t1);
    const FlipResult r = flip_23(m_, h);
    ++st_.flips_23;
    committed("flip_23");
    for (int i = 0; i < r.n_tets; ++i) push_changed(r.tets[i]);
    return true;
}

bool Remesher::try_flip_32(Edge e) {
    if (m_.is_boundary(e)) return false;
    m_.edge_ring(e, ring_);
    if (ring_.size() != 3) return false;
    const Vert a = m_.edge_v(e, 0), b = m_.edge_v(e, 1);
    std::array<Vec3, 3> c;
    double before = 180, old_cos = -1;
    for (int i = 0; i < 3; ++i) {
        c[i] = m_.pos(m_.vert(ring_[i].t, ring_[i].lc));
        before = std::min(before, qual(ring_[i].t));
        old_cos = std::max(old_cos, face_cos(ring_[i].t));
    }
    const std::array<Vec3, 4> x{c[0], c[1], c[2], m_.pos(b)}, y{c[0], c[2], c[1], m_.pos(a)};
    const double after = std::min(min_dihedral4(x), min_dihedral4(y));
    if (!(after >= before + required_gain(before))) return false;
    const double cap = face_cap(old_cos);
    if (max_face_cos(x) > cap || max_face_cos(y) > cap || can_flip_32(m_, e) != Refusal::none) return false;
    for (const RingTet& r : ring_) invalidate(r.t);
    const FlipResult r = flip_32(m_, e);
    ++st_.flips_32;
    committed("flip_32");
    for (int i = 0; i < r.n_tets; ++i) push_changed(r.tets[i]);
    return true;
}

bool Remesher::try_collapse(Edge e, Vert from) {
    // the embedding's cheap refusals first (Embedding::allow_collapse has the full rule): a node never
    // moves, an arc vertex only along its arc, a patch vertex only inside its patch
    if (emb_.node_of(from).valid()) return false;
    if (emb_.on_arc(from) && !emb_.arc_of(e).valid()) return false;
    if (emb_.on_patch(from) && !emb_.on_arc(from) && !emb_.on_patch(e)) return false;
    const Vert to = m_.edge_v(e, 0) == from ? m_.edge_v(e, 1) : m_.edge_v(e, 0);
    m_.vert_star(from, star_);
    // geometry first (cheap, usually refuses), then the one-chart condition and the chart orientations
    double before = 180, after = 180, old_cos = -1;
    const Vec3 pt = m_.pos(to);
    for (const Tet t : star_) before = std::min(before, qual(t));
    const double gain = required_gain(before);
    for (const Tet t : star_) {
        if (m_.local_vert(t, to) >= 0) continue;  // a ring tet: freed
        std::array<Vec3, 4> x = corners(m_, t);
        old_cos = std::max(old_cos, face_cos(t));
        x[m_.local_vert(t, from)] = pt;
        after = std::min(after, min_dihedral4(x));
        if (!(after >= before + gain)) return false;
    }
    for (const Tet t : star_) {
        if (m_.local_vert(t, to) >= 0) continue;
        std::array<Vec3, 4> x = corners(m_, t);
        x[m_.local_vert(t, from)] = pt;
        if (max_face_cos(x) > face_cap(old_cos)) return false;
    }
    if (m_.is_boundary(from) && !keeps_boundary(from, pt, to)) return false;
    m_.vert_star(to, star2_);
    both_ = star_;
    for (const Tet t : star2_)
        if (std::find(both_.begin(), both_.end(), t) == both_.end()) both_.push_back(t);
    if (!one_chart(both_)) return false;
    const Tet any_to = star2_.front();
    const Vec3 wt = m_.tet_uvw[4 * any_to.v + m_.local_vert(any_to, to)];
    for (const Tet t : star_) {
        if (m_.local_vert(t, to) >= 0) continue;
        std::array<Vec3, 4> x = corners(m_, t), u = charts(m_, t);
        const int lv = m_.local_vert(t, from);
        x[lv] = pt;
        u[lv] = wt;
        if (!positive4(x) || !positive4(u)) return false;
    }
    if (can_collapse_edge(m_, e, from) != Refusal::none) return false;
    for (const Tet t : star_) invalidate(t);
    (void)collapse_edge(m_, e, from);
    ++st_.collapses;
    committed("collapse_edge");
    push_star(to);
    return true;
}

bool Remesher::try_split(Edge e) {
    // Split-then-relocate: the new vertex starts at the midpoint and moves inside the edge's cell (along
    // the edge when it is an arc edge or on the boundary, on the patch when it is a patch edge, anywhere
    // in the ring otherwise) by the same ascent as a relocation, planned on the children before anything
    // is committed. This is what can help a sliver whose four corners are all constrained.
    const auto key = edge_key(e);
    if (e.v < split_failed_.size() && split_failed_[e.v] == key) return false;  // the same ring, the same failure
    if (!plan_split(e)) {
        if (e.v >= split_failed_.size()) split_failed_.resize(e.v + 1, {0, 0, 0});
        split_failed_[e.v] = key;
        return false;
    }
    return true;
}

bool Remesher::plan_split(Edge e) {
    m_.edge_ring(e, ring_);
    const Vert va = m_.edge_v(e, 0), vb = m_.edge_v(e, 1);
    const Vec3 a = m_.pos(va), b = m_.pos(vb), mid = 0.5 * (a + b);
    mv_.clear();
    double before = 180, old_cos = -1;
    for (const RingTet& r : ring_) {
        const auto x = corners(m_, r.t), u = charts(m_, r.t);
        before = std::min(before, qual(r.t));
        old_cos = std::max(old_cos, face_cos(r.t));
        mv_.push_back(moving_tet(x, u, r.la));  // the child containing b
        mv_.push_back(moving_tet(x, u, r.lb));  // the child containing a
    }
    order_.resize(mv_.size());
    for (std::size_t i = 0; i < mv_.size(); ++i) order_[i] = int(i);
    const double cap = face_cap(old_cos);
    // a split adds tets (which are queued in turn): it must pay more than the other operations, a
    // quarter of the worst angle or the way to the target
    const double gain = std::max(required_gain(before), std::min(0.25 * before, opt_.target_min_dihedral - before));
    int worst = -1;
    const double at_mid = eval(mid, -1, cap, &worst);
    const bool boundary = m_.is_boundary(e);
    const bool arc = emb_.arc_of(e).valid(), patch = !arc && emb_.on_patch(e);
    Vec3 p = mid, w = Vec3::Zero();
    double q = at_mid;
    if (opt_.relocate) {
        const RingTet& r0 = ring_.front();
        const Vec3 ua = m_.tet_uvw[4 * r0.t.v + r0.la], ub = m_.tet_uvw[4 * r0.t.v + r0.lb];
        if (arc || boundary) {
            dom_.clear(Domain::Kind::segment);
            dom_.segs.push_back({a, b, ua, ub, 0.05, 0.95});
        } else if (patch) {
            dom_.clear(Domain::Kind::patch);
            for (const RingTet& r : ring_)
                for (const int lf : {int(r.lc), int(r.ld)}) {  // the faces (a, b, d) and (a, b, c)
                    if (!emb_.halfpatch_of(hf(r.t, lf)).valid()) continue;
                    Domain::Tri f;
                    const auto& fv = local::face_vert[lf];
                    const auto x = corners(m_, r.t), u = charts(m_, r.t);
                    for (int j = 0; j < 3; ++j) f.x[j] = x[fv[j]], f.u[j] = u[fv[j]];
                    dom_.add_tri(f);
                }
            if (!dom_.finish_patch(ua)) return false;
        } else {
            dom_.clear(Domain::Kind::interior);
            for (const RingTet& r : ring_) dom_.cells.emplace_back(corners(m_, r.t), charts(m_, r.t));
        }
        mv_vert_ = Vert{};
        mv_boundary_ = false;  // the segment domain keeps a boundary edge's point on the edge
        // the ascent starts from the midpoint when it is valid, else from the best point it finds from there
        Vec3 centre = mid;
        const double scale = 0.5 * (b - a).norm();
        Vec3 pa = mid, wa = Vec3::Zero();
        double qa = 0;
        if (ascend(mid, std::max(at_mid, 0.0), cap, centre, scale, pa, wa, qa)) p = pa, w = wa, q = qa;
    }
    if (!(q >= before + gain)) return false;
    if (can_split_edge(m_, e, 0.5) != Refusal::none) return false;
    for (const RingTet& x : ring_) invalidate(x.t);
    const SplitEdgeResult r = split_edge(m_, e, 0.5);
    ++st_.splits;
    committed("split_edge");
    if (p != mid) {
        // the planned move of the new vertex, checked exactly on the children above
        m_.vert_star(r.v, star_);
        if (one_chart(star_)) {
            place_vertex(m_, star_, r.v, p, w);
            for (const Tet t : star_) invalidate(t);
            ++st_.relocations;
            ++st_.split_moves;
            committed("relocate");
        }
    }
    push_star(r.v);
    return true;
}

bool Remesher::improve(Tet t) {
    if (opt_.relocate) {
        // corners by how fast the tet's worst angle rises when they move (a node never moves): the
        // corner with the steepest gradient first
        const auto x = corners(m_, t);
        double len = 0;
        for (int k = 0; k < 6; ++k)
            len = std::max(len, (x[local::edge_vert[k][0]] - x[local::edge_vert[k][1]]).norm());
        const double q0 = min_dihedral4(x), h = 1e-7 * len;
        std::array<std::pair<double, int>, 4> by{};
        int n = 0;
        for (int i = 0; i < 4; ++i) {
            if (emb_.node_of(m_.vert(t, i)).valid()) continue;
            Vec3 g;
            for (int k = 0; k < 3; ++k) {
                auto y = x;
                y[i][k] += h;
                g[k] = (min_dihedral4(y) - q0) / h;
            }
            by[n++] = {-g.squaredNorm(), i};
        }
        for (int j = 1; j < n; ++j)  // insertion sort of at most four
            for (int k = j; k > 0 && by[k] < by[k - 1]; --k) std::swap(by[k], by[k - 1]);
        for (int j = 0; j < n; ++j)
            if (try_relocate(m_.vert(t, by[j].second), q0)) return true;
    }
    if (opt_.flip) {
        for (int lf = 0; lf < 4; ++lf)
            if (try_flip_23(hf(t, lf))) return true;
        for (int k = 0; k < 6; ++k)
            if (try_flip_32(m_.edge(t, k))) return true;
    }
    // edges by length: collapses try the shortest (needles and caps), splits the longest
    std::array<std::pair<double, int>, 6> len;
    for (int k = 0; k < 6; ++k) {
        const Edge e = m_.edge(t, k);
        len[k] = {(m_.pos(m_.edge_v(e, 0)) - m_.pos(m_.edge_v(e, 1))).squaredNorm(), k};
    }
    std::sort(len.begin(), len.end());
    if (opt_.collapse) {
        // only edges clearly shorter than the longest (a needle's or a cap's): a sliver's four long edges
        // do not collapse into anything better, and each try costs two stars
        for (int j = 0; j < 3 && len[j].first < 0.25 * len[5].first; ++j) {
            const Edge e = m_.edge(t, len[j].second);
            if (try_collapse(e, m_.edge_v(e, 0)) || try_collapse(e, m_.edge_v(e, 1))) return true;
        }
    }
    if (opt_.split) {
        for (int j = 5; j >= 4; --j)
            if (try_split(m_.edge(t, len[j].second))) return true;
    }
    return false;
}

void Remesher::run() {
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t max_ops = opt_.max_ops ? opt_.max_ops : 4ull * m_.n_tets();
    for (std::uint32_t i = 0; i < m_.tet_capacity(); ++i)
        if (m_.alive(Tet{i})) push(Tet{i});
    while (!heap_.empty()) {
        const Key k = heap_.top();
        heap_.pop();
        const Tet t{k.t};
        if (!m_.alive(t) || m_.tet_gen[t.v] != k.gen) continue;
        const double q = qual(t);
        if (q != k.q) {  // a corner moved since it was queued: queue it again under its current quality
            push(t);
            continue;
        }
        if (!take_try(t)) continue;  // tried often enough: locked, or not worth more
        ++st_.pops;
        if (st_.ops() >= max_ops ||
            (opt_.max_seconds > 0 && (st_.pops & 63) == 0 &&
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > opt_.max_seconds)) {
            st_.budget_hit = true;
            break;
        }
        (void)improve(t);
    }
}

}  // namespace

bool one_chart(const TetMesh& m, const std::vector<Tet>& tets) {
    // every corner as (vertex, corner slot), sorted: the first tet's value represents the vertex
    thread_local std::vector<std::pair<std::uint32_t, std::uint32_t>> keys;
    keys.clear();
    for (const Tet t : tets)
        for (int i = 0; i < 4; ++i) keys.emplace_back(m.vert(t, i).v, 4 * t.v + i);
    std::sort(keys.begin(), keys.end());
    std::uint32_t rep = 0;
    for (std::size_t k = 0; k < keys.size(); ++k) {
        if (k == 0 || keys[k].first != keys[k - 1].first) {
            rep = keys[k].second;
            continue;
        }
        if (!same_chart_point(m.tet_uvw[rep], m.tet_uvw[keys[k].second])) return false;
    }
    return true;
}

bool chart_point_in(const std::array<Vec3, 4>& x, const std::array<Vec3, 4>& u, const Vec3& p, Vec3& w) {
    std::array<double, 4> b;
    if (!bary_tet(x, p, b) || b[0] < 0 || b[1] < 0 || b[2] < 0 || b[3] < 0) return false;
    w = b[0] * u[0] + b[1] * u[1] + b[2] * u[2] + b[3] * u[3];
    return true;
}

Vec3 chart_on_segment(const Vec3& ua, const Vec3& ub, double s) {
    Vec3 w = (1 - s) * ua + s * ub;
    for (int k = 0; k < 3; ++k)
        if (same_coordinate(ua[k], ub[k])) w[k] = ua[k];
    return w;
}

void place_vertex(TetMesh& m, const std::vector<Tet>& star, Vert v, const Vec3& p, const Vec3& w) {
    m.vert_pos[v.v] = p;
    for (const Tet t : star) m.tet_uvw[4 * t.v + m.local_vert(t, v)] = w;
}

double min_dihedral(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) { return min_dihedral4({a, b, c, d}); }

Quality measure(const TetMesh& m) {
    Quality q;
    double sum = 0, face_cos = -1;
    std::uint64_t n = 0;
    for (std::uint32_t i = 0; i < m.tet_capacity(); ++i) {
        const Tet t{i};
        if (!m.alive(t)) continue;
        ++q.tets;
        const auto p = corners(m, t);
        for_dihedrals(p, [&](double a) {
            q.min_dihedral = std::min(q.min_dihedral, a);
            sum += a;
            ++n;
        });
        face_cos = std::max(face_cos, max_face_cos(p));  // the smallest face angle: one acos at the end
    }
    if (q.tets) q.min_face_angle = std::acos(std::clamp(face_cos, -1.0, 1.0)) * kDeg;
    q.avg_dihedral = n ? sum / double(n) : 0;
    return q;
}

RemeshStats remesh(TetMesh& m, const Embedding& emb, const RemeshOptions& opt) {
    // without a listener the embedding's tags would not follow the flips, collapses and splits
    if (!m.listener) throw std::invalid_argument("remesh: the mesh has no listener (attach the embedding)");
    RemeshStats st;
    const auto t0 = std::chrono::steady_clock::now();
    st.before = measure(m);
    Remesher(m, emb, opt, st).run();
    st.after = measure(m);
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return st;
}

}  // namespace hexc::remesh
