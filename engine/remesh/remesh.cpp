#include "remesh/remesh.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <queue>
#include <stdexcept>

#include <Eigen/Dense>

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

/// The smallest dihedral angle is the one whose outward normals are closest to opposite: one acos for the
/// smallest normal cosine instead of six (this is the greedy loop's inner function).
double min_dihedral4(const std::array<Vec3, 4>& p) {
    std::array<Vec3, 4> n;
    for (int k = 0; k < 4; ++k) {
        const auto& fv = local::face_vert[k];
        n[k] = (p[fv[1]] - p[fv[0]]).cross(p[fv[2]] - p[fv[0]]);
        const double l = n[k].norm();
        if (!(l > 0)) return 0;
        n[k] /= l;
    }
    double c = 1;
    for (int k = 0; k < 4; ++k)
        for (int l = k + 1; l < 4; ++l) c = std::min(c, n[k].dot(n[l]));
    return 180.0 - std::acos(std::clamp(c, -1.0, 1.0)) * kDeg;
}

std::array<Vec3, 4> corners(const TetMesh& m, Tet t) {
    return {m.pos(m.vert(t, 0)), m.pos(m.vert(t, 1)), m.pos(m.vert(t, 2)), m.pos(m.vert(t, 3))};
}

double quality(const TetMesh& m, Tet t) { return min_dihedral4(corners(m, t)); }

bool positive4(const std::array<Vec3, 4>& p) { return orient3d(p[0], p[1], p[2], p[3]) > 0; }

/// The greedy loop's state: queue, buffers, counters.
class Remesher {
public:
    Remesher(TetMesh& m, const Embedding& emb, const RemeshOptions& opt, RemeshStats& st)
        : m_(m), emb_(emb), opt_(opt), st_(st) {}

    void run();

private:
    struct Key {
        double q;
        std::uint32_t t, gen;
        bool operator>(const Key& o) const { return q != o.q ? q > o.q : t > o.t; }
    };
    /// The tet's smallest dihedral angle, cached per (id, generation) until invalidate(t): a relocation,
    /// collapse, split or flip invalidates every tet whose corners it moves or whose row it rewrites.
    double qual(Tet t) {
        if (t.v >= qc_.size()) {
            qc_.resize(m_.tet_capacity(), std::nan(""));
            qgen_.resize(m_.tet_capacity(), 0);
        }
        if (qgen_[t.v] != m_.tet_gen[t.v] || std::isnan(qc_[t.v])) {
            qc_[t.v] = quality(m_, t);
            qgen_[t.v] = m_.tet_gen[t.v];
        }
        return qc_[t.v];
    }
    void invalidate(Tet t) {
        if (t.v < qc_.size()) qc_[t.v] = std::nan("");
    }
    void push(Tet t) {
        const double q = qual(t);
        if (q < opt_.target_min_dihedral) heap_.push({q, t.v, m_.tet_gen[t.v]});
    }
    void push_star(Vert v) {
        m_.vert_star(v, star_);
        for (const Tet t : star_) push(t);
    }
    void committed(const char* what) {
        if (opt_.after_op) opt_.after_op(what);
    }
    bool improve(Tet t);
    bool try_relocate(Vert v);
    bool try_flip_23(HalfFace h);
    bool try_flip_32(Edge e);
    bool try_collapse(Edge e, Vert from);
    bool try_split(Edge e);
    /// Whether the tets of `tets` agree on the chart coordinates of every shared vertex; fills chart_.
    bool one_chart(const std::vector<Tet>& tets);
    const Vec3& chart(Vert v) const;
    /// Evaluates moving v (star in star_) to (p, w): the star's new minimum dihedral angle, or -1 when a
    /// tet would not be strictly positive in XYZ or in the chart or when some tet's angle is <= floor
    /// (the candidate cannot win: stop early).
    double moved_quality(Vert v, const Vec3& p, const Vec3& w, double floor) const;
    /// Whether moving boundary vertex v (star in star_) to p keeps every boundary face at v in its plane
    /// (faces containing `keep` are skipped: a collapse onto keep frees them), so the domain keeps its shape.
    bool keeps_boundary(Vert v, const Vec3& p, Vert keep = Vert{}) const;
    void add_candidate(const Vec3& p, const Vec3& w) { cand_.emplace_back(p, w); }

    TetMesh& m_;
    const Embedding& emb_;
    const RemeshOptions& opt_;
    RemeshStats& st_;
    std::priority_queue<Key, std::vector<Key>, std::greater<>> heap_;
    std::vector<Tet> star_, star2_, both_;
    std::vector<RingTet> ring_;
    std::vector<std::pair<Vert, Vec3>> chart_;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> keys_;
    std::vector<std::pair<Vec3, Vec3>> cand_;
    std::vector<Vert> nb_;
    std::vector<Vec3> targets_;
    std::vector<double> qc_;
    std::vector<std::uint32_t> qgen_;
    std::vector<std::array<Vert, 3>> fan_;
};

bool Remesher::one_chart(const std::vector<Tet>& tets) {
    // every corner as (vertex, corner slot), sorted: the first tet's value represents the vertex
    keys_.clear();
    for (const Tet t : tets)
        for (int i = 0; i < 4; ++i) keys_.emplace_back(m_.vert(t, i).v, 4 * t.v + i);
    std::sort(keys_.begin(), keys_.end());
    chart_.clear();
    for (const auto& [v, slot] : keys_) {
        const Vec3& w = m_.tet_uvw[slot];
        if (!chart_.empty() && chart_.back().first.v == v) {
            if (!same_chart_point(chart_.back().second, w)) {
                ++st_.chart_refusals;
                return false;
            }
            continue;
        }
        chart_.emplace_back(Vert{v}, w);
    }
    return true;
}

const Vec3& Remesher::chart(Vert v) const {
    return std::lower_bound(chart_.begin(), chart_.end(), v, [](const auto& e, Vert x) { return e.first.v < x.v; })->second;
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

double Remesher::moved_quality(Vert v, const Vec3& p, const Vec3& w, double floor) const {
    if (m_.is_boundary(v) && !keeps_boundary(v, p)) return -1;
    double q = 180;
    // quality first (cheap, usually decides), orientation only for a candidate that could win
    for (const Tet t : star_) {
        std::array<Vec3, 4> x = corners(m_, t);
        x[m_.local_vert(t, v)] = p;
        q = std::min(q, min_dihedral4(x));
        if (q <= floor) return -1;
    }
    for (const Tet t : star_) {
        std::array<Vec3, 4> x = corners(m_, t), u;
        for (int i = 0; i < 4; ++i) u[i] = m_.tet_uvw[4 * t.v + i];
        const int lv = m_.local_vert(t, v);
        x[lv] = p;
        u[lv] = w;
        if (!positive4(x) || !positive4(u)) return -1;
    }
    return q;
}

/// One chart coordinate equal up to rounding (as same_chart_point): an iso-line's or iso-plane's constant.
bool same_coordinate(double a, double b) { return std::abs(a - b) <= 1e-9 * (1.0 + std::abs(a)); }

/// Barycentric coordinates of p in the tet (a, b, c, d); false when singular.
bool bary_tet(const std::array<Vec3, 4>& x, const Vec3& p, Eigen::Vector4d& b) {
    Eigen::Matrix3d A;
    A << x[1] - x[0], x[2] - x[0], x[3] - x[0];
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(A);
    if (!lu.isInvertible()) return false;
    const Vec3 y = lu.solve(p - x[0]);
    b << 1 - y.sum(), y[0], y[1], y[2];
    return b.allFinite();
}

bool Remesher::try_relocate(Vert v) {
    if (emb_.node_of(v).valid()) return false;  // nodes never move
    m_.vert_star(v, star_);
    if (!one_chart(star_)) return false;
    double before = 180;
    Tet worst = star_.front(), second = star_.front();
    double q2 = 180;
    for (const Tet t : star_) {
        const double q = qual(t);
        if (q < before) {
            second = worst, q2 = before;
            before = q, worst = t;
        } else if (q < q2) {
            second = t, q2 = q;
        }
    }
    const Vec3 p0 = m_.pos(v), w0 = chart(v);
    // XYZ targets: towards the average of the neighbours, and towards the apex over the worst tet's
    // opposite face at the height of a regular tet; each in a few steps
    m_.vert_neighbors(v, nb_);
    Vec3 c = Vec3::Zero();
    for (const Vert x : nb_) c += m_.pos(x);
    c /= double(nb_.size());
    targets_.clear();
    for (const double alpha : {1.0, 0.5, 0.25}) targets_.push_back(p0 + alpha * (c - p0));
    for (const Tet bad : {worst, second}) {
        const auto f = m_.hf_verts(hf(bad, m_.local_vert(bad, v)));  // outward: v lies behind it
        const Vec3 fc = (m_.pos(f[0]) + m_.pos(f[1]) + m_.pos(f[2])) / 3.0;
        const Vec3 nrm = (m_.pos(f[2]) - m_.pos(f[0])).cross(m_.pos(f[1]) - m_.pos(f[0]));  // towards v's side
        const double edge = ((m_.pos(f[1]) - m_.pos(f[0])).norm() + (m_.pos(f[2]) - m_.pos(f[1])).norm() +
                             (m_.pos(f[0]) - m_.pos(f[2])).norm()) / 3.0;
        if (nrm.norm() > 0) {
            const Vec3 apex = fc + nrm.normalized() * (edge * std::sqrt(2.0 / 3.0));
            for (const double alpha : {0.5, 0.2, 0.05, 0.01}) targets_.push_back(p0 + alpha * (apex - p0));
        }
    }
    cand_.clear();
    if (emb_.on_arc(v)) {
        // along one of its two arc edges (the arc is an iso-line of the chart: its constant coordinates stay)
        Vert ends[2];
        int n = 0;
        for (const Tet t : star_)
            for (int k = 0; k < 6; ++k) {
                const Edge e = m_.edge(t, k);
                if (!emb_.arc_of(e).valid() || (m_.edge_v(e, 0) != v && m_.edge_v(e, 1) != v)) continue;
                const Vert o = m_.edge_v(e, 0) == v ? m_.edge_v(e, 1) : m_.edge_v(e, 0);
                if (n < 2 && (n == 0 || ends[0] != o)) ends[n++] = o;
                else if (n == 2 && ends[0] != o && ends[1] != o) return false;
            }
        if (n != 2) return false;
        // the midpoint of the two arc neighbours is the arc's own Laplacian target
        targets_.push_back(0.5 * (m_.pos(ends[0]) + m_.pos(ends[1])));
        for (const Vec3& target : targets_)
            for (const Vert o : ends) {
                const Vec3 d = m_.pos(o) - p0;
                const double s = std::min(0.9, (target - p0).dot(d) / d.squaredNorm());
                if (!(s > 0)) continue;
                const Vec3 wo = chart(o);
                Vec3 w = (1 - s) * w0 + s * wo;
                for (int k = 0; k < 3; ++k)
                    if (same_coordinate(w0[k], wo[k])) w[k] = w0[k];
                add_candidate((1 - s) * p0 + s * m_.pos(o), w);
            }
    } else if (emb_.on_patch(v)) {
        // onto a point of the old patch fan (its faces lie in one iso-plane of the chart, which is kept)
        fan_.clear();
        for (const Tet t : star_) {
            const int lv = m_.local_vert(t, v);
            for (int lf = 0; lf < 4; ++lf) {
                if (lf == lv || !emb_.halfpatch_of(hf(t, lf)).valid()) continue;
                auto f = m_.hf_verts(hf(t, lf));
                std::sort(f.begin(), f.end(), [](Vert p, Vert q) { return p.v < q.v; });
                if (std::find(fan_.begin(), fan_.end(), f) == fan_.end()) fan_.push_back(f);
            }
        }
        if (fan_.empty()) return false;
        int iso = -1;
        for (int k = 0; k < 3 && iso < 0; ++k) {
            bool same = true;
            for (const auto& f : fan_)
                for (const Vert x : f) same = same && same_coordinate(chart(x)[k], w0[k]);
            if (same) iso = k;
        }
        if (iso < 0) return false;
        for (const Vec3& target : targets_)
            for (const auto& f : fan_) {
                const Vec3 a = m_.pos(f[0]), b = m_.pos(f[1]), d = m_.pos(f[2]);
                const Vec3 e1 = b - a, e2 = d - a, r = target - a;
                const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2);
                const double den = d11 * d22 - d12 * d12;
                if (!(den > 0)) continue;
                const double y = (d22 * r.dot(e1) - d12 * r.dot(e2)) / den, z = (d11 * r.dot(e2) - d12 * r.dot(e1)) / den;
                const double x = 1 - y - z;
                if (x < 0 || y < 0 || z < 0) continue;
                Vec3 w = x * chart(f[0]) + y * chart(f[1]) + z * chart(f[2]);
                w[iso] = w0[iso];
                add_candidate(x * a + y * b + z * d, w);
                break;
            }
    } else {
        // interior: anywhere inside the old star, charted by the tet that contains the point
        for (const Vec3& target : targets_)
            for (const Tet t : star_) {
                Eigen::Vector4d b;
                if (!bary_tet(corners(m_, t), target, b) || (b.array() < 0).any()) continue;
                Vec3 w = Vec3::Zero();
                for (int i = 0; i < 4; ++i) w += b[i] * m_.tet_uvw[4 * t.v + i];
                add_candidate(target, w);
                break;
            }
    }
    double best = before;
    int pick = -1;
    for (std::size_t i = 0; i < cand_.size(); ++i) {
        const double q = moved_quality(v, cand_[i].first, cand_[i].second, best + 1e-9);
        if (q > best + 1e-9) best = q, pick = int(i);
    }
    if (pick < 0) return false;
    m_.vert_pos[v.v] = cand_[pick].first;
    for (const Tet t : star_) {
        m_.tet_uvw[4 * t.v + m_.local_vert(t, v)] = cand_[pick].second;
        invalidate(t);
    }
    ++st_.relocations;
    committed("relocate");
    for (const Tet t : star_) push(t);
    return true;
}

bool Remesher::try_flip_23(HalfFace h) {
    const HalfFace o = m_.opp(h);
    if (!o.valid()) return false;
    const Tet t0 = tet_of(h), t1 = tet_of(o);
    const auto f = m_.hf_verts(h);
    const Vert d = m_.vert(t0, lf_of(h)), e = m_.vert(t1, lf_of(o));
    const double before = std::min(qual(t0), qual(t1));
    double after = 180;
    for (int k = 0; k < 3; ++k)
        after = std::min(after, min_dihedral4({m_.pos(f[k]), m_.pos(f[(k + 1) % 3]), m_.pos(d), m_.pos(e)}));
    if (!(after > before + 1e-9) || can_flip_23(m_, h) != Refusal::none) return false;
    invalidate(t0);
    invalidate(t1);
    const FlipResult r = flip_23(m_, h);
    ++st_.flips_23;
    committed("flip_23");
    for (int i = 0; i < r.n_tets; ++i) push(r.tets[i]);
    return true;
}

bool Remesher::try_flip_32(Edge e) {
    m_.edge_ring(e, ring_);
    if (ring_.size() != 3 || m_.is_boundary(e)) return false;
    const Vert a = m_.edge_v(e, 0), b = m_.edge_v(e, 1);
    std::array<Vec3, 3> c;
    double before = 180;
    for (int i = 0; i < 3; ++i) {
        c[i] = m_.pos(m_.vert(ring_[i].t, ring_[i].lc));
        before = std::min(before, qual(ring_[i].t));
    }
    const double after = std::min(min_dihedral4({c[0], c[1], c[2], m_.pos(b)}), min_dihedral4({c[0], c[2], c[1], m_.pos(a)}));
    if (!(after > before + 1e-9) || can_flip_32(m_, e) != Refusal::none) return false;
    for (const RingTet& x : ring_) invalidate(x.t);
    const FlipResult r = flip_32(m_, e);
    ++st_.flips_32;
    committed("flip_32");
    for (int i = 0; i < r.n_tets; ++i) push(r.tets[i]);
    return true;
}

bool Remesher::try_collapse(Edge e, Vert from) {
    const Vert to = m_.edge_v(e, 0) == from ? m_.edge_v(e, 1) : m_.edge_v(e, 0);
    m_.vert_star(from, star_);
    // geometry first (cheap, usually refuses), then the one-chart condition and the chart orientations
    double before = 180, after = 180;
    const Vec3 pt = m_.pos(to);
    for (const Tet t : star_) before = std::min(before, qual(t));
    for (const Tet t : star_) {
        if (m_.local_vert(t, to) >= 0) continue;  // a ring tet: freed
        std::array<Vec3, 4> x = corners(m_, t);
        x[m_.local_vert(t, from)] = pt;
        after = std::min(after, min_dihedral4(x));
        if (!(after > before + 1e-9)) return false;
    }
    if (m_.is_boundary(from) && !keeps_boundary(from, pt, to)) return false;
    m_.vert_star(to, star2_);
    both_ = star_;
    for (const Tet t : star2_)
        if (std::find(both_.begin(), both_.end(), t) == both_.end()) both_.push_back(t);
    if (!one_chart(both_)) return false;
    const Vec3 wt = chart(to);
    for (const Tet t : star_) {
        if (m_.local_vert(t, to) >= 0) continue;
        std::array<Vec3, 4> x = corners(m_, t), u;
        for (int i = 0; i < 4; ++i) u[i] = m_.tet_uvw[4 * t.v + i];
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
    m_.edge_ring(e, ring_);
    const Vec3 a = m_.pos(m_.edge_v(e, 0)), b = m_.pos(m_.edge_v(e, 1)), mid = 0.5 * (a + b);
    double before = 180, after = 180;
    for (const RingTet& r : ring_) {
        auto x = corners(m_, r.t);
        before = std::min(before, min_dihedral4(x));
        auto y = x;
        x[r.la] = mid;  // child containing b
        y[r.lb] = mid;  // child containing a
        after = std::min({after, min_dihedral4(x), min_dihedral4(y)});
    }
    if (!(after > before + 1e-9) || can_split_edge(m_, e, 0.5) != Refusal::none) return false;
    for (const RingTet& x : ring_) invalidate(x.t);
    const SplitEdgeResult r = split_edge(m_, e, 0.5);
    ++st_.splits;
    committed("split_edge");
    push_star(r.v);
    return true;
}

bool Remesher::improve(Tet t) {
    if (opt_.relocate) {
        // the corner whose relocation helps most is not known in advance: try them in corner order
        for (int i = 0; i < 4; ++i)
            if (try_relocate(m_.vert(t, i))) return true;
    }
    if (opt_.flip) {
        for (int lf = 0; lf < 4; ++lf)
            if (try_flip_23(hf(t, lf))) return true;
        for (int k = 0; k < 6; ++k)
            if (try_flip_32(m_.edge(t, k))) return true;
    }
    if (opt_.collapse) {
        // shortest edge first: collapses remove needles and caps
        std::array<std::pair<double, int>, 6> len;
        for (int k = 0; k < 6; ++k) {
            const Edge e = m_.edge(t, k);
            len[k] = {(m_.pos(m_.edge_v(e, 0)) - m_.pos(m_.edge_v(e, 1))).squaredNorm(), k};
        }
        std::sort(len.begin(), len.end());
        for (const auto& [l, k] : len) {
            const Edge e = m_.edge(t, k);
            if (try_collapse(e, m_.edge_v(e, 0)) || try_collapse(e, m_.edge_v(e, 1))) return true;
        }
    }
    if (opt_.split) {
        int longest = 0;
        double l = -1;
        for (int k = 0; k < 6; ++k) {
            const Edge e = m_.edge(t, k);
            const double x = (m_.pos(m_.edge_v(e, 0)) - m_.pos(m_.edge_v(e, 1))).squaredNorm();
            if (x > l) l = x, longest = k;
        }
        if (try_split(m_.edge(t, longest))) return true;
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

double min_dihedral(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) { return min_dihedral4({a, b, c, d}); }

Quality measure(const TetMesh& m) {
    Quality q;
    double sum = 0;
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
        for (int k = 0; k < 4; ++k) {
            const auto& fv = local::face_vert[k];
            for (int j = 0; j < 3; ++j) {
                const Vec3 u = p[fv[(j + 1) % 3]] - p[fv[j]], w = p[fv[(j + 2) % 3]] - p[fv[j]];
                const double nu = u.norm(), nw = w.norm();
                const double a = nu > 0 && nw > 0 ? std::acos(std::clamp(u.dot(w) / (nu * nw), -1.0, 1.0)) * kDeg : 0;
                q.min_face_angle = std::min(q.min_face_angle, a);
            }
        }
    }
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
