#include "igm/optimize.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Dense>

#include "igm/lbfgs.hpp"
#include "igm/untangle_impl.hpp"

namespace hexc::igm {

namespace {

using Mat3 = Eigen::Matrix3d;
constexpr std::uint32_t kFixed = std::numeric_limits<std::uint32_t>::max();

Mat3 edges(const std::array<Vec3, 4>& p) {
    Mat3 e;
    for (int k = 0; k < 3; ++k) e.col(k) = p[std::size_t(k + 1)] - p[0];
    return e;
}

/// Smallest positive root of c3 α³ + c2 α² + c1 α + c0 (c0 > 0), or +inf when there is none.
double first_positive_root(double c3, double c2, double c1, double c0) {
    std::array<double, 3> roots{};
    int n = 0;
    const double scale = std::max({std::abs(c3), std::abs(c2), std::abs(c1), std::abs(c0)});
    if (std::abs(c3) <= 1e-14 * scale) {
        if (std::abs(c2) <= 1e-14 * scale) {
            if (c1 != 0) roots[std::size_t(n++)] = -c0 / c1;
        } else {
            const double disc = c1 * c1 - 4 * c2 * c0;
            if (disc >= 0) {
                const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
                if (q != 0) roots[std::size_t(n++)] = c0 / q;
                roots[std::size_t(n++)] = q / c2;
            }
        }
    } else {  // depressed cubic t³ + p t + q with α = t - a/3 (Cardano, trigonometric for three real roots)
        const double a = c2 / c3, b = c1 / c3, c = c0 / c3;
        const double p = b - a * a / 3, q = 2 * a * a * a / 27 - a * b / 3 + c;
        const double disc = q * q / 4 + p * p * p / 27;
        if (disc > 0) {
            const double s = std::sqrt(disc);
            roots[std::size_t(n++)] = std::cbrt(-q / 2 + s) + std::cbrt(-q / 2 - s) - a / 3;
        } else {
            const double r = std::sqrt(std::max(0.0, -p / 3));
            const double phi = r > 0 ? std::acos(std::clamp(-q / (2 * r * r * r), -1.0, 1.0)) : 0.0;
            for (int k = 0; k < 3; ++k) roots[std::size_t(n++)] = 2 * r * std::cos((phi + 2 * std::numbers::pi * k) / 3) - a / 3;
        }
    }
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i)
        if (roots[std::size_t(i)] > 0) best = std::min(best, roots[std::size_t(i)]);
    return best;
}

/// A free variable: a block-interior vertex (3 coordinates in its block's frame) or a patch-interior one
/// ((s, t) on its patch, seen by each incident block through origin + s·es + t·et).
struct Var {
    std::uint32_t dof = 0;  ///< first coordinate in x
    bool patch = false;
    std::uint32_t patch_id = 0, patch_local = 0;
    struct Seen {
        std::uint32_t block = 0, local = 0;
        Vec3 origin, es, et;
    };
    std::vector<Seen> seen;  ///< patch variables: every block that reads it (interior ones: one, es/et unused)
};

struct Problem {
    IntegerGridMap& map;
    std::vector<Var> vars;
    std::vector<std::vector<std::uint32_t>> var_of;  ///< per block, per local vertex: variable or kFixed
    std::vector<std::uint8_t> active;                ///< per block: bijective, so optimised
    std::vector<double> scale;                       ///< per block: (cuboid volume / XYZ volume)^(1/3)
    std::vector<std::vector<Mat3>> ref, ref_inv;     ///< per block, per tet: R and R⁻¹
    std::vector<std::vector<double>> ref_vol;        ///< per block, per tet: det R / 6
    double total_vol = 0;
    Eigen::Index n = 0;

    explicit Problem(IntegerGridMap& m) : map(m) {}

    /// Writes x into the blocks' positions (and the patch maps' (s, t)).
    void apply(const Eigen::VectorXd& x) {
        for (const Var& v : vars) {
            if (!v.patch) {
                map.blocks[v.seen[0].block].igm[v.seen[0].local] = x.segment<3>(v.dof);
                continue;
            }
            const double s = x[v.dof], t = x[v.dof + 1];
            map.patches[v.patch_id].st[v.patch_local] = Vec2(s, t);
            for (const Var::Seen& o : v.seen) map.blocks[o.block].igm[o.local] = o.origin + s * o.es + t * o.et;
        }
    }

    /// The corner displacements of direction d for block b's local vertex i.
    [[nodiscard]] Vec3 displacement(const Eigen::VectorXd& d, std::uint32_t b, std::uint32_t i) const {
        const std::uint32_t k = var_of[b][i];
        if (k == kFixed) return Vec3::Zero();
        const Var& v = vars[k];
        if (!v.patch) return d.segment<3>(v.dof);
        for (const Var::Seen& o : v.seen)
            if (o.block == b && o.local == i) return d[v.dof] * o.es + d[v.dof + 1] * o.et;
        return Vec3::Zero();
    }

    /// E / Σ vol at the positions currently applied, the gradient into g when given; +inf if a tet is
    /// not positive (floating point).
    double energy(Eigen::VectorXd* g) const {
        if (g) g->setZero(n);
        double e = 0;
        for (std::uint32_t b = 0; b < map.blocks.size(); ++b) {
            if (!active[b]) continue;
            const BlockMap& bm = map.blocks[b];
            for (std::size_t t = 0; t < bm.tets.size(); ++t) {
                const auto& c = bm.tets[t];
                const Mat3 P = edges({bm.igm[c[0]], bm.igm[c[1]], bm.igm[c[2]], bm.igm[c[3]]});
                const double det = P.determinant();
                if (!(det > 0)) return std::numeric_limits<double>::infinity();
                const Mat3& Ri = ref_inv[b][t];
                const Mat3 J = P * Ri, M = P.inverse(), Jinv = ref[b][t] * M;
                const double w = ref_vol[b][t] / 6.0;
                e += w * (J.squaredNorm() + Jinv.squaredNorm());
                if (!g) continue;
                const Mat3 G = w * (2.0 * J * Ri.transpose() - 2.0 * Jinv.transpose() * Jinv * M.transpose());
                const std::array<Vec3, 4> gc{-(G.col(0) + G.col(1) + G.col(2)), G.col(0), G.col(1), G.col(2)};
                for (int k = 0; k < 4; ++k) accumulate(*g, b, c[std::size_t(k)], gc[std::size_t(k)]);
            }
        }
        if (g) *g /= total_vol;
        return e / total_vol;
    }

    void accumulate(Eigen::VectorXd& g, std::uint32_t b, std::uint32_t i, const Vec3& gi) const {
        const std::uint32_t k = var_of[b][i];
        if (k == kFixed) return;
        const Var& v = vars[k];
        if (!v.patch) {
            g.segment<3>(v.dof) += gi;
            return;
        }
        for (const Var::Seen& o : v.seen)
            if (o.block == b && o.local == i) g[v.dof] += gi.dot(o.es), g[v.dof + 1] += gi.dot(o.et);
    }

    /// The first step along d at which some tet's det P reaches 0 (+inf if none does).
    [[nodiscard]] double max_step(const Eigen::VectorXd& d) const {
        double best = std::numeric_limits<double>::infinity();
        for (std::uint32_t b = 0; b < map.blocks.size(); ++b) {
            if (!active[b]) continue;
            const BlockMap& bm = map.blocks[b];
            for (const auto& c : bm.tets) {
                const Mat3 A = edges({bm.igm[c[0]], bm.igm[c[1]], bm.igm[c[2]], bm.igm[c[3]]});
                const Mat3 B = edges({displacement(d, b, c[0]), displacement(d, b, c[1]), displacement(d, b, c[2]),
                                      displacement(d, b, c[3])});
                if (B.isZero(0)) continue;
                // det(A + αB) = det A + α tr(adj(A) B) + α² tr(A adj(B)) + α³ det B
                best = std::min(best, first_positive_root(B.determinant(), (A * detail::cofactor(B).transpose()).trace(),
                                                          (detail::cofactor(A).transpose() * B).trace(), A.determinant()));
            }
        }
        return best;
    }
};

/// Sets up the variables of p; returns x0.
Eigen::VectorXd build(Problem& p) {
    IntegerGridMap& map = p.map;
    const std::size_t nb = map.blocks.size();
    p.var_of.resize(nb);
    p.active.assign(nb, 0);
    p.scale.assign(nb, 1.0);
    p.ref.resize(nb);
    p.ref_inv.resize(nb);
    p.ref_vol.resize(nb);
    for (std::uint32_t b = 0; b < nb; ++b) {
        BlockMap& bm = map.blocks[b];
        p.var_of[b].assign(bm.verts.size(), kFixed);
        if (!bm.bijective() || bm.tets.empty()) continue;
        double vx = 0, vu = 0;
        bool positive = true;
        for (const auto& c : bm.tets) {
            const double dx = edges({bm.xyz[c[0]], bm.xyz[c[1]], bm.xyz[c[2]], bm.xyz[c[3]]}).determinant();
            const double du = edges({bm.igm[c[0]], bm.igm[c[1]], bm.igm[c[2]], bm.igm[c[3]]}).determinant();
            positive = positive && dx > 0 && du > 0;
            vx += dx, vu += du;
        }
        if (!positive) continue;  // flat in doubles somewhere: leave the block as the untangler left it
        p.active[b] = 1;
        p.scale[b] = std::cbrt(vu / vx);
        for (const auto& c : bm.tets) {
            const Mat3 R = p.scale[b] * edges({bm.xyz[c[0]], bm.xyz[c[1]], bm.xyz[c[2]], bm.xyz[c[3]]});
            p.ref[b].push_back(R);
            p.ref_inv[b].push_back(R.inverse());
            p.ref_vol[b].push_back(R.determinant() / 6.0);
            p.total_vol += R.determinant() / 6.0;
        }
    }
    std::vector<Vec3> start;  // x0 in 3-blocks; patch variables use the first two
    // block-interior vertices
    for (std::uint32_t b = 0; b < nb; ++b) {
        if (!p.active[b]) continue;
        const BlockMap& bm = map.blocks[b];
        for (std::uint32_t i = 0; i < bm.verts.size(); ++i) {
            if (bm.fixed[i]) continue;
            Var v;
            v.seen.push_back({b, i, Vec3::Zero(), Vec3::Zero(), Vec3::Zero()});
            p.var_of[b][i] = std::uint32_t(p.vars.size());
            p.vars.push_back(v);
        }
    }
    // patch-interior vertices: on a patch, on no arc, read by every block facing the patch once, all active
    std::vector<Vert> on_arcs;
    for (const ArcMap& am : map.arcs) on_arcs.insert(on_arcs.end(), am.verts.begin(), am.verts.end());
    std::sort(on_arcs.begin(), on_arcs.end());
    std::vector<std::vector<std::pair<std::uint32_t, const SideMap*>>> facing(map.patches.size());
    for (std::uint32_t b = 0; b < nb; ++b)
        for (const SideMap& s : map.blocks[b].sides)
            if (s.patch.v < facing.size()) facing[s.patch.v].push_back({b, &s});
    for (std::uint32_t q = 0; q < map.patches.size(); ++q) {
        const auto& f = facing[q];
        bool ok = !f.empty();
        for (std::size_t i = 0; i < f.size() && ok; ++i) {
            ok = p.active[f[i].first] != 0;
            for (std::size_t j = 0; j < i; ++j) ok = ok && f[j].first != f[i].first;  // a block facing it twice
        }
        if (!ok) continue;
        const PatchMap& pm = map.patches[q];
        for (std::uint32_t j = 0; j < pm.verts.size(); ++j) {
            const Vert v = pm.verts[j];
            if (std::binary_search(on_arcs.begin(), on_arcs.end(), v)) continue;
            Var var;
            var.patch = true, var.patch_id = q, var.patch_local = j;
            bool consistent = true;
            for (const auto& [b, s] : f) {
                const BlockMap& bm = map.blocks[b];
                const auto it = std::lower_bound(bm.verts.begin(), bm.verts.end(), v);
                if (it == bm.verts.end() || *it != v) { consistent = false; break; }
                const auto i = std::uint32_t(it - bm.verts.begin());
                auto vec = [](const IVec3& a) { return Vec3(double(a[0]), double(a[1]), double(a[2])); };
                const Var::Seen o{b, i, vec(s->origin), vec(s->es), vec(s->et)};
                const Vec3 at = o.origin + pm.st[j].x() * o.es + pm.st[j].y() * o.et;
                const double tol = 1e-9 * (1.0 + bm.igm[i].norm());
                consistent = consistent && (at - bm.igm[i]).norm() <= tol && p.var_of[b][i] == kFixed;
                var.seen.push_back(o);
            }
            if (!consistent) continue;
            for (const Var::Seen& o : var.seen) p.var_of[o.block][o.local] = std::uint32_t(p.vars.size());
            p.vars.push_back(var);
        }
    }
    std::uint32_t dof = 0;
    for (Var& v : p.vars) v.dof = dof, dof += v.patch ? 2 : 3;
    p.n = dof;
    Eigen::VectorXd x(p.n);
    for (const Var& v : p.vars) {
        if (v.patch) {
            x.segment<2>(v.dof) = map.patches[v.patch_id].st[v.patch_local];
        } else {
            x.segment<3>(v.dof) = map.blocks[v.seen[0].block].igm[v.seen[0].local];
        }
    }
    return x;
}

}  // namespace

double symmetric_dirichlet(const std::array<Vec3, 4>& u, const std::array<Vec3, 4>& ref, std::array<Vec3, 4>* grad) {
    const Mat3 P = edges(u), R = edges(ref);
    if (!(P.determinant() > 0)) return std::numeric_limits<double>::infinity();
    const Mat3 Ri = R.inverse(), J = P * Ri, M = P.inverse(), Jinv = R * M;
    const double w = R.determinant() / 36.0;
    if (grad) {
        const Mat3 G = w * (2.0 * J * Ri.transpose() - 2.0 * Jinv.transpose() * Jinv * M.transpose());
        *grad = {-(G.col(0) + G.col(1) + G.col(2)), G.col(0), G.col(1), G.col(2)};
    }
    return w * (J.squaredNorm() + Jinv.squaredNorm());
}

DistortionStats optimize_distortion(IntegerGridMap& map, const DistortionOptions& opt) {
    const auto t0 = std::chrono::steady_clock::now();
    DistortionStats st;
    Problem p(map);
    Eigen::VectorXd x = build(p);
    st.variables = std::uint32_t(p.vars.size());
    if (p.n == 0 || !(p.total_vol > 0)) return st;
    const IntegerGridMap saved = map;
    Eigen::VectorXd g(p.n), g_new(p.n);
    double e = p.energy(&g);
    st.energy_before = st.energy_after = e;
    if (!std::isfinite(e)) return st;
    detail::LbfgsMemory mem(8);
    for (; st.iterations < opt.max_iterations; ++st.iterations) {
        Eigen::VectorXd d = mem.direction(g);
        if (!(d.dot(g) < 0)) d = -g, mem.clear();  // not a descent direction: restart
        // flip-preventing line search: below the first flip, then Armijo backtracking on the energy alone
        double step = std::min(1.0, 0.9 * p.max_step(d));
        if (mem.empty()) step = std::min(step, 1.0 / std::max(1.0, g.lpNorm<Eigen::Infinity>()));
        const double slope = d.dot(g);
        double e_new = std::numeric_limits<double>::infinity();
        Eigen::VectorXd x_new;
        bool accepted = false;
        for (int tries = 0; tries < 40 && !accepted; ++tries) {
            if (tries > 0) step *= 0.5;
            x_new = x + step * d;
            p.apply(x_new);
            // the first try, usually accepted, takes the gradient too; a later one only once accepted
            e_new = p.energy(tries == 0 ? &g_new : nullptr);
            accepted = std::isfinite(e_new) && e_new <= e + 1e-4 * step * slope;
            if (accepted && tries > 0) (void)p.energy(&g_new);
        }
        if (!accepted) {
            p.apply(x);
            break;
        }
        mem.push(x_new - x, g_new - g, 0.0);
        const double gain = e - e_new;
        x = x_new, g = g_new, e = e_new;
        if (gain < opt.rel_tolerance * e) {
            ++st.iterations;
            break;
        }
    }
    p.apply(x);
    st.energy_after = e;
    // the exact check: every block that was bijective still is
    for (std::uint32_t b = 0; b < map.blocks.size(); ++b)
        if (p.active[b] && count_inverted(map.blocks[b].igm, map.blocks[b].tets) > 0) st.reverted = true;
    if (st.reverted) {
        map = saved;
        st.energy_after = st.energy_before;
    }
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return st;
}

}  // namespace hexc::igm
