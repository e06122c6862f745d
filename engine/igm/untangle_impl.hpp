#pragma once
/// The foldover-free untangler of Garanzha et al. 2021 in D = 2 (patch maps) and D = 3 (block maps), for
/// engine/igm only (igm.hpp exposes the 3D entry point `untangle`). Simplices of D + 1 local vertex
/// indices, one reference shape per simplex, fixed vertices; energy
///   Σ w · [(1-θ) ‖J‖² / χ^{2/D} + θ (det J² + 1) / χ],  χ(D, ε) = (D + √(ε² + D²)) / 2,
/// J measured against the reference, w = the reference's share of the total reference volume, minimised
/// over the free vertices by L-BFGS with Armijo backtracking while ε shrinks by the paper's rule.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "core/ids.hpp"
#include "igm/lbfgs.hpp"

namespace hexc::igm::detail {

inline double chi(double eps, double d) { return 0.5 * (d + std::sqrt(eps * eps + d * d)); }
inline double chi_deriv(double eps, double d) { return 0.5 * (1 + d / std::sqrt(eps * eps + d * d)); }

/// d det(J) / dJ.
inline Eigen::Matrix2d cofactor(const Eigen::Matrix2d& J) {
    Eigen::Matrix2d c;
    c << J(1, 1), -J(1, 0), -J(0, 1), J(0, 0);
    return c;
}
inline Eigen::Matrix3d cofactor(const Eigen::Matrix3d& J) {
    Eigen::Matrix3d c;
    c(0, 0) = J(1, 1) * J(2, 2) - J(1, 2) * J(2, 1);
    c(0, 1) = J(1, 2) * J(2, 0) - J(1, 0) * J(2, 2);
    c(0, 2) = J(1, 0) * J(2, 1) - J(1, 1) * J(2, 0);
    c(1, 0) = J(2, 1) * J(0, 2) - J(2, 2) * J(0, 1);
    c(1, 1) = J(2, 2) * J(0, 0) - J(2, 0) * J(0, 2);
    c(1, 2) = J(2, 0) * J(0, 1) - J(2, 1) * J(0, 0);
    c(2, 0) = J(0, 1) * J(1, 2) - J(0, 2) * J(1, 1);
    c(2, 1) = J(0, 2) * J(1, 0) - J(0, 0) * J(1, 2);
    c(2, 2) = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
    return c;
}

template <int D>
class Untangler {
public:
    using VecD = Eigen::Matrix<double, D, 1>;
    using MatD = Eigen::Matrix<double, D, D>;
    using Simplex = std::array<std::uint32_t, D + 1>;

    /// Pre: every reference simplex positive. x is read at construction and written by unpack only.
    Untangler(std::vector<VecD>& x, const std::vector<Simplex>& simplices,
              const std::vector<std::array<VecD, D + 1>>& ref, const std::vector<std::uint8_t>& fixed, double theta)
        : x_(x), simplices_(simplices), theta_(theta) {
        var_.assign(x.size(), NONE);
        for (std::size_t i = 0; i < x.size(); ++i)
            if (!fixed[i]) var_[i] = n_var_++;
        double total = 0;
        for (const auto& r : ref) {
            MatD R;
            for (int k = 0; k < D; ++k) R.col(k) = r[k + 1] - r[0];
            Ref sr;
            sr.vol = R.determinant() / (D == 3 ? 6 : 2);
            sr.rinv = R.inverse();
            total += sr.vol;
            refs_.push_back(sr);
        }
        // normalise the weights so energies are O(1) per unit of volume
        for (auto& r : refs_) r.vol /= total;
    }
    [[nodiscard]] std::uint32_t n_var() const { return n_var_; }
    Eigen::VectorXd pack() const {
        Eigen::VectorXd X(D * n_var_);
        for (std::size_t i = 0; i < x_.size(); ++i)
            if (var_[i] != NONE) X.template segment<D>(D * var_[i]) = x_[i];
        return X;
    }
    void unpack(const Eigen::VectorXd& X) {
        for (std::size_t i = 0; i < x_.size(); ++i)
            if (var_[i] != NONE) x_[i] = X.template segment<D>(D * var_[i]);
    }
    /// Simplices whose det J at X is not positive (floating point: the cheap progress measure between rounds).
    std::uint32_t nonpositive(const Eigen::VectorXd& X) const {
        std::uint32_t k = 0;
        for (const auto& q : simplices_) k += edges(X, q).determinant() > 0 ? 0 : 1;
        return k;
    }
    /// Energy at X (and its gradient into G when given); detmin receives the least det J.
    double eval(const Eigen::VectorXd& X, double eps, Eigen::VectorXd* G, double& detmin) const {
        if (G) G->setZero(X.size());
        double E = 0;
        detmin = 1e300;
        MatD dE;
        for (std::size_t t = 0; t < simplices_.size(); ++t) {
            double det = 0;
            E += term(X, t, eps, G ? &dE : nullptr, det);
            detmin = std::min(detmin, det);
            if (!G) continue;
            const auto& q = simplices_[t];
            for (int i = 1; i <= D; ++i) {
                if (var_[q[i]] != NONE) G->template segment<D>(D * var_[q[i]]) += dE.col(i - 1);
                if (var_[q[0]] != NONE) G->template segment<D>(D * var_[q[0]]) -= dE.col(i - 1);
            }
        }
        return E;
    }

    /// Block coordinate descent: each free vertex in turn untangled on its own star with the rest held —
    /// ε from the star's least det J and shrunk by the paper's rule over `local_rounds`, damped Newton
    /// steps (Hessian by central differences of the analytic gradient) kept only where the star's energy
    /// at that ε drops. Why local: ε of the whole block is set by its worst tet, and one tet the boundary
    /// makes hopeless (det J ~ -40) keeps ε so large that the energy no longer tells the sign of the
    /// others' det J (s09c_bridge coarsest, 2026-12-22: L-BFGS left 34 of 1083 tets inverted, unchanged).
    void vertex_sweep(Eigen::VectorXd& X, std::uint32_t local_rounds, std::uint32_t newton_steps) const {
        if (star_.empty()) build_stars();
        for (std::uint32_t i = 0; i < x_.size(); ++i) {
            const std::uint32_t v = var_[i];
            if (v == NONE) continue;
            double h = 0;
            for (const std::uint32_t t : star_[v])
                for (int k = 1; k <= D; ++k) h = std::max(h, (at(X, simplices_[t][k]) - at(X, simplices_[t][0])).norm());
            h *= 1e-6;
            if (!(h > 0)) continue;
            double detmin = star_detmin(X, v);
            if (detmin > 0) continue;
            double eps = std::sqrt(1e-6 + 0.04 * detmin * detmin);
            for (std::uint32_t r = 0; r < local_rounds; ++r) {
                VecD g;
                const double E_prev = star_energy(X, v, eps, &g);
                double E0 = E_prev;
                for (std::uint32_t it = 0; it < newton_steps; ++it) {
                    MatD H;
                    const VecD p = X.template segment<D>(D * v);
                    for (int k = 0; k < D; ++k) {
                        VecD gp, gm;
                        X.template segment<D>(D * v) = p, X(D * v + k) += h;
                        star_energy(X, v, eps, &gp);
                        X.template segment<D>(D * v) = p, X(D * v + k) -= h;
                        star_energy(X, v, eps, &gm);
                        H.col(k) = (gp - gm) / (2 * h);
                    }
                    X.template segment<D>(D * v) = p;
                    H = 0.5 * (H + H.transpose()).eval();
                    Eigen::SelfAdjointEigenSolver<MatD> es(H);
                    const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(D - 1);
                    const double shift = std::max(0.0, 1e-9 * std::abs(lmax) - lmin);
                    VecD d = -(H + shift * MatD::Identity()).ldlt().solve(g);
                    if (!d.allFinite() || g.dot(d) >= 0) d = -g * (h * 1e6 / std::max(g.norm(), 1e-300));
                    double step = 1;
                    bool ok = false;
                    for (int ls = 0; ls < 40; ++ls, step *= 0.5) {
                        X.template segment<D>(D * v) = p + step * d;
                        VecD gn;
                        const double En = star_energy(X, v, eps, &gn);
                        if (std::isfinite(En) && En < E0) {
                            E0 = En, g = gn, ok = true;
                            break;
                        }
                    }
                    if (!ok) {
                        X.template segment<D>(D * v) = p;
                        break;
                    }
                }
                detmin = star_detmin(X, v);
                if (detmin > 0) break;
                const double sigma = std::max(1 - E0 / E_prev, 0.1);
                const double mu = (1 - sigma) * chi(eps, detmin);
                eps = detmin < mu ? 2 * std::sqrt(mu * (mu - detmin)) : 1e-13;
            }
        }
    }

    /// Moves every free vertex of a non-positive simplex to the Chebyshev centre of its star's positivity
    /// half-spaces (neighbours held) when that centre is strictly inside all of them: the star becomes
    /// positive, nothing else changes, so the non-positive count only drops (Freitag & Plassmann's
    /// LP untangling; the optimum of a (D+1)-variable LP lies on D+1 active constraints, enumerated — stars
    /// above kMaxLpStar simplices are skipped). Returns the vertices moved.
    std::uint32_t lp_sweep(Eigen::VectorXd& X) const {
        if (star_.empty()) build_stars();
        std::uint32_t moved = 0;
        for (std::uint32_t i = 0; i < x_.size(); ++i) {
            const std::uint32_t v = var_[i];
            if (v == NONE || star_detmin(X, v) > 0 || star_[v].size() > kMaxLpStar) continue;
            const VecD p = X.template segment<D>(D * v);
            std::vector<std::pair<VecD, double>> hs;  // n·x >= b, |n| = 1
            for (const std::uint32_t t : star_[v]) {
                const auto& q = simplices_[t];
                auto det_at = [&](const VecD& y) {
                    X.template segment<D>(D * v) = y;
                    return edges(X, q).determinant();
                };
                const double c0 = det_at(VecD::Zero());
                VecD n;
                for (int k = 0; k < D; ++k) n(k) = det_at(VecD::Unit(k)) - c0;
                const double nn = n.norm();
                if (nn > 0) hs.push_back({n / nn, -c0 / nn});
            }
            X.template segment<D>(D * v) = p;
            double best_t = 0;
            VecD best_x = p;
            std::array<std::size_t, D + 1> idx{};
            const std::size_t k = hs.size();
            if (k < D + 1) continue;
            for (int j = 0; j <= D; ++j) idx[j] = j;
            while (true) {
                Eigen::Matrix<double, D + 1, D + 1> M;
                Eigen::Matrix<double, D + 1, 1> rhs;
                for (int j = 0; j <= D; ++j) {
                    M.row(j).template head<D>() = hs[idx[j]].first.transpose();
                    M(j, D) = -1;
                    rhs(j) = hs[idx[j]].second;
                }
                const auto lu = M.fullPivLu();
                if (lu.isInvertible()) {
                    const Eigen::Matrix<double, D + 1, 1> z = lu.solve(rhs);
                    const double t = z(D);
                    if (t > best_t) {
                        const VecD y = z.template head<D>();
                        bool ok = true;
                        for (const auto& h : hs)
                            if (h.first.dot(y) - t < h.second - 1e-12 * std::max(1.0, std::abs(h.second))) {
                                ok = false;
                                break;
                            }
                        if (ok) best_t = t, best_x = y;
                    }
                }
                int j = D;
                while (j >= 0 && idx[j] == k - 1 - (D - j)) --j;
                if (j < 0) break;
                ++idx[j];
                for (int l = j + 1; l <= D; ++l) idx[l] = idx[l - 1] + 1;
            }
            if (best_t <= 0) continue;
            X.template segment<D>(D * v) = best_x;
            if (star_detmin(X, v) > 0) {
                ++moved;
            } else {
                X.template segment<D>(D * v) = p;
            }
        }
        return moved;
    }


    /// Projected Newton on the free vertices within `rings` rings of a non-positive simplex (all of them
    /// with rings = NONE), the rest held: per simplex the Hessian of its term with respect to J (analytic,
    /// term_hessian) clamped to positive semi-definite, pulled back to its corners and assembled sparse,
    /// solved by SimplicialLDLT with a diagonal shift that grows until the factorisation succeeds and the
    /// step descends; Armijo backtracking; ε by the paper's rule after each round of at most `max_iter`
    /// steps, from the region's least det J (so a hopeless tet elsewhere in the block does not set it).
    /// Why: L-BFGS stalls on the refined blocks around a collapse with a few tets inverted (s09c_bridge
    /// coarsest block 5: 3 of 3203 after every refinement round, each free vertex of them with an empty
    /// star kernel, so the vertex sweeps cannot move them either), where the energy's curvature spans the
    /// tets' 4 orders of magnitude in size. X is left at the round with the fewest non-positive simplices
    /// of the region (the start included). Returns that count. D = 3 only.
    std::uint32_t newton_region(Eigen::VectorXd& X, std::uint32_t rings, std::uint32_t max_rounds,
                                std::uint32_t max_iter) const {
        static_assert(D == 3, "newton_region: 3D only");
        if (star_.empty()) build_stars();
        // the region's variables and simplices
        std::vector<std::uint8_t> in(n_var_, 0);
        std::vector<std::uint32_t> vars;
        for (std::uint32_t t = 0; t < simplices_.size(); ++t)
            if (!(edges(X, simplices_[t]).determinant() > 0))
                for (const std::uint32_t i : simplices_[t])
                    if (var_[i] != NONE && !in[var_[i]]) in[var_[i]] = 1, vars.push_back(var_[i]);
        if (vars.empty()) return 0;
        for (std::uint32_t r = 0; rings == NONE ? vars.size() < n_var_ : r < rings; ++r) {
            const std::size_t n0 = vars.size();
            for (std::size_t a = 0; a < n0; ++a)
                for (const std::uint32_t t : star_[vars[a]])
                    for (const std::uint32_t i : simplices_[t])
                        if (var_[i] != NONE && !in[var_[i]]) in[var_[i]] = 1, vars.push_back(var_[i]);
            if (vars.size() == n0) break;
        }
        std::sort(vars.begin(), vars.end());
        std::vector<std::uint32_t> slot(n_var_, NONE), simp;
        for (std::uint32_t a = 0; a < vars.size(); ++a) slot[vars[a]] = a;
        for (const std::uint32_t v : vars)
            for (const std::uint32_t t : star_[v]) simp.push_back(t);
        std::sort(simp.begin(), simp.end());
        simp.erase(std::unique(simp.begin(), simp.end()), simp.end());
        const Eigen::Index n = D * static_cast<Eigen::Index>(vars.size());
        auto gather = [&](const Eigen::VectorXd& Y) {
            Eigen::VectorXd z(n);
            for (std::size_t a = 0; a < vars.size(); ++a) z.template segment<D>(D * a) = Y.template segment<D>(D * vars[a]);
            return z;
        };
        auto scatter = [&](const Eigen::VectorXd& z, Eigen::VectorXd& Y) {
            for (std::size_t a = 0; a < vars.size(); ++a) Y.template segment<D>(D * vars[a]) = z.template segment<D>(D * a);
        };
        auto bad_count = [&](const Eigen::VectorXd& Y, double& detmin) {
            std::uint32_t k = 0;
            detmin = 1e300;
            for (const std::uint32_t t : simp) {
                const double d = (edges(Y, simplices_[t]) * refs_[t].rinv).determinant();
                detmin = std::min(detmin, d);
                k += d > 0 ? 0 : 1;
            }
            return k;
        };
        // the region's energy at Y; with g, its gradient over the region's variables; with H, the
        // clamped Hessian (lower triangle unused: full triplets)
        auto energy = [&](const Eigen::VectorXd& Y, double eps, Eigen::VectorXd* g,
                          std::vector<Eigen::Triplet<double>>* H) {
            if (g) g->setZero(n);
            if (H) H->clear();
            double E = 0;
            MatD dE;
            for (const std::uint32_t t : simp) {
                double det = 0;
                E += term(Y, t, eps, g ? &dE : nullptr, det);
                const auto& q = simplices_[t];
                // d J / d corner c (per axis): r_c, J = edges · rinv
                std::array<VecD, D + 1> rc;
                rc[0].setZero();
                for (int c = 1; c <= D; ++c) rc[c] = refs_[t].rinv.row(c - 1).transpose(), rc[0] -= rc[c];
                if (g)
                    for (int c = 0; c <= D; ++c)
                        if (var_[q[c]] != NONE && slot[var_[q[c]]] != NONE) {
                            VecD gc = VecD::Zero();
                            // dE/dx_c = dE/dedges · d edges/dx_c: column c-1 for c >= 1, minus all for c = 0
                            if (c > 0) gc = dE.col(c - 1);
                            else for (int k = 0; k < D; ++k) gc -= dE.col(k);
                            g->template segment<D>(D * slot[var_[q[c]]]) += gc;
                        }
                if (!H) continue;
                const MatD J = edges(Y, q) * refs_[t].rinv;
                const Eigen::Matrix<double, D * D, D * D> HJ = term_hessian(J, eps, refs_[t].vol);
                for (int c = 0; c <= D; ++c) {
                    if (var_[q[c]] == NONE || slot[var_[q[c]]] == NONE) continue;
                    for (int c2 = 0; c2 <= D; ++c2) {
                        if (var_[q[c2]] == NONE || slot[var_[q[c2]]] == NONE) continue;
                        for (int a = 0; a < D; ++a)
                            for (int a2 = 0; a2 < D; ++a2) {
                                double h = 0;
                                for (int b = 0; b < D; ++b)
                                    for (int b2 = 0; b2 < D; ++b2) h += rc[c](b) * rc[c2](b2) * HJ(a * D + b, a2 * D + b2);
                                H->emplace_back(D * slot[var_[q[c]]] + a, D * slot[var_[q[c2]]] + a2, h);
                            }
                    }
                }
            }
            return E;
        };
        Eigen::VectorXd Y = X;
        double detmin = 0;
        std::uint32_t best_bad = bad_count(Y, detmin);
        Eigen::VectorXd best = Y;
        double eps = std::sqrt(1e-6 + 0.04 * std::pow(std::min(detmin, 0.0), 2));
        std::vector<Eigen::Triplet<double>> trips;
        Eigen::VectorXd g, gn;
        Eigen::SparseMatrix<double> Hs(n, n);
        Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
        std::uint32_t best_round = 0;
        for (std::uint32_t round = 0; round < max_rounds && best_bad > 0; ++round) {
            const double E_prev = energy(Y, eps, nullptr, nullptr);
            double E = E_prev;
            for (std::uint32_t it = 0; it < max_iter; ++it) {
                E = energy(Y, eps, &g, &trips);
                Hs.setFromTriplets(trips.begin(), trips.end());
                double diag = 0;
                for (Eigen::Index k = 0; k < n; ++k) diag = std::max(diag, Hs.coeff(k, k));
                Eigen::VectorXd d;
                bool solved = false;
                for (double shift = 1e-10 * std::max(diag, 1e-300); shift < 1e6 * std::max(diag, 1e-300); shift *= 100) {
                    Eigen::SparseMatrix<double> A = Hs;
                    for (Eigen::Index k = 0; k < n; ++k) A.coeffRef(k, k) += shift;
                    ldlt.compute(A);
                    if (ldlt.info() != Eigen::Success) continue;
                    d = -ldlt.solve(g);
                    if (d.allFinite() && g.dot(d) < 0) {
                        solved = true;
                        break;
                    }
                }
                if (!solved) d = -g;
                const double slope = g.dot(d);
                const Eigen::VectorXd z0 = gather(Y);
                double step = 1;
                bool ok = false;
                double En = E;
                for (int ls = 0; ls < 50; ++ls, step *= 0.5) {
                    scatter(z0 + step * d, Y);
                    En = energy(Y, eps, nullptr, nullptr);
                    if (std::isfinite(En) && En <= E + 1e-4 * step * slope) {
                        ok = true;
                        break;
                    }
                }
                if (!ok) {
                    scatter(z0, Y);
                    break;
                }
                const bool small = E - En <= 1e-12 * std::max(1.0, std::abs(E));
                E = En;
                if (small) break;
            }
            if (const std::uint32_t bad = bad_count(Y, detmin); bad < best_bad) {
                best = Y, best_bad = bad, best_round = round;
            } else if (round - best_round >= kNewtonStall) {
                break;  // no fewer inverted for kNewtonStall rounds: split instead
            }
            const double sigma = std::max(1 - E / E_prev, 0.1);
            const double mu = (1 - sigma) * chi(eps, detmin);
            eps = detmin < mu ? 2 * std::sqrt(mu * (mu - detmin)) : 1e-13;
        }
        X = best;
        return best_bad;
    }

private:
    static constexpr std::size_t kMaxLpStar = 40;
    static constexpr std::uint32_t kNewtonStall = 8;

    /// The Hessian of a simplex term w · [(1-θ) ‖J‖² χ^{-2/3} + θ (1 + d²) / χ] (d = det J) with respect to
    /// J (index a·D + b for J(a, b)), clamped to positive semi-definite (eigenvalues below 0 set to 0).
    /// Derivatives: ∂d/∂J = cof J, ∂²d/∂J_ij∂J_kl = Σ_mn ε_ikm ε_jln J_mn; χ' and χ'' in d.
    Eigen::Matrix<double, D * D, D * D> term_hessian(const MatD& J, double eps, double w) const {
        using MatH = Eigen::Matrix<double, D * D, D * D>;
        using VecH = Eigen::Matrix<double, D * D, 1>;
        const double d = J.determinant(), r = std::sqrt(eps * eps + d * d);
        const double c = chi(eps, d), c1 = chi_deriv(eps, d), c2 = 0.5 * eps * eps / (r * r * r);
        const MatD cofm = cofactor(J);
        VecH cv, jv;
        for (int a = 0; a < D; ++a)
            for (int b = 0; b < D; ++b) cv(a * D + b) = cofm(a, b), jv(a * D + b) = J(a, b);
        MatH Hd = MatH::Zero();
        auto lc = [](int i, int k, int m) {  // Levi-Civita
            return (i == k || k == m || i == m) ? 0 : ((i + 1) % 3 == k ? 1 : -1);
        };
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                for (int k = 0; k < 3; ++k)
                    for (int l = 0; l < 3; ++l) {
                        if (i == k || j == l) continue;
                        const int m = 3 - i - k, nn = 3 - j - l;
                        Hd(i * 3 + j, k * 3 + l) = lc(i, k, m) * lc(j, l, nn) * J(m, nn);
                    }
        const double tr = J.squaredNorm();
        // f1 = tr · s(d), s = χ^{-2/3}
        const double s = 1.0 / std::cbrt(c * c);
        const double s1 = -(2.0 / 3.0) * s / c * c1;
        const double s2 = (10.0 / 9.0) * s / (c * c) * c1 * c1 - (2.0 / 3.0) * s / c * c2;
        MatH H1 = 2 * s * MatH::Identity() + 2 * s1 * (jv * cv.transpose() + cv * jv.transpose()) +
                  tr * (s2 * cv * cv.transpose() + s1 * Hd);
        // f2 = (1 + d²) / χ
        const double q1 = 2 * d / c - (1 + d * d) * c1 / (c * c);
        const double q2 = 2 / c - 4 * d * c1 / (c * c) - (1 + d * d) * c2 / (c * c) + 2 * (1 + d * d) * c1 * c1 / (c * c * c);
        const MatH H2 = q2 * cv * cv.transpose() + q1 * Hd;
        MatH H = w * ((1 - theta_) * H1 + theta_ * H2);
        H = 0.5 * (H + H.transpose()).eval();
        Eigen::SelfAdjointEigenSolver<MatH> es(H);
        const VecH lam = es.eigenvalues().cwiseMax(0.0);
        return es.eigenvectors() * lam.asDiagonal() * es.eigenvectors().transpose();
    }

    void build_stars() const {
        star_.assign(n_var_, {});
        for (std::uint32_t t = 0; t < simplices_.size(); ++t)
            for (const std::uint32_t i : simplices_[t])
                if (var_[i] != NONE) star_[var_[i]].push_back(t);
    }
    double star_detmin(const Eigen::VectorXd& X, std::uint32_t v) const {
        double d = 1e300;
        for (const std::uint32_t t : star_[v]) d = std::min(d, (edges(X, simplices_[t]) * refs_[t].rinv).determinant());
        return d;
    }
    /// Simplex t's weighted energy at X; det receives its det J, dE (when given) the energy's derivative
    /// with respect to the simplex's edge matrix (columns: corner k+1 minus corner 0).
    double term(const Eigen::VectorXd& X, std::size_t t, double eps, MatD* dE, double& det) const {
        constexpr double shape_exp = 2.0 / D;
        const MatD J = edges(X, simplices_[t]) * refs_[t].rinv;
        det = J.determinant();
        const double c = chi(eps, det), tr = J.squaredNorm();
        double cs = c;  // χ^{2/D}
        if constexpr (D == 3) cs = std::cbrt(c * c);
        const double f = tr / cs, g = (1 + det * det) / c;
        const double w = refs_[t].vol;
        if (dE) {
            const double dc = chi_deriv(eps, det);
            const MatD cof = cofactor(J);
            const MatD dJ = w * ((1 - theta_) * (2 * J / cs - shape_exp * tr / (cs * c) * dc * cof) +
                                 theta_ * (2 * det / c - (1 + det * det) / (c * c) * dc) * cof);
            *dE = dJ * refs_[t].rinv.transpose();
        }
        return w * ((1 - theta_) * f + theta_ * g);
    }
    /// The energy of free vertex v's star and its gradient with respect to v.
    double star_energy(const Eigen::VectorXd& X, std::uint32_t v, double eps, VecD* g) const {
        double E = 0;
        if (g) g->setZero();
        MatD dE;
        for (const std::uint32_t t : star_[v]) {
            double det = 0;
            E += term(X, t, eps, g ? &dE : nullptr, det);
            if (!g) continue;
            const auto& q = simplices_[t];
            for (int i = 1; i <= D; ++i) {
                if (var_[q[i]] == v) *g += dE.col(i - 1);
                if (var_[q[0]] == v) *g -= dE.col(i - 1);
            }
        }
        return E;
    }
    mutable std::vector<std::vector<std::uint32_t>> star_;
    struct Ref {
        MatD rinv;
        double vol;
    };
    VecD at(const Eigen::VectorXd& X, std::uint32_t i) const {
        return var_[i] != NONE ? VecD(X.template segment<D>(D * var_[i])) : x_[i];
    }
    MatD edges(const Eigen::VectorXd& X, const Simplex& q) const {
        MatD M;
        const VecD p0 = at(X, q[0]);
        for (int k = 0; k < D; ++k) M.col(k) = at(X, q[k + 1]) - p0;
        return M;
    }
    std::vector<VecD>& x_;
    const std::vector<Simplex>& simplices_;
    std::vector<Ref> refs_;
    std::vector<std::uint32_t> var_;
    std::uint32_t n_var_ = 0;
    double theta_;
};

/// Limited-memory BFGS with Armijo backtracking. Returns iterations run.
template <int D>
std::uint32_t lbfgs(const Untangler<D>& u, Eigen::VectorXd& X, double eps, std::uint32_t max_iter) {
    LbfgsMemory mem(8);
    Eigen::VectorXd G, Gn;
    double dm = 0;
    double E = u.eval(X, eps, &G, dm);
    std::uint32_t it = 0;
    for (; it < max_iter; ++it) {
        if (G.template lpNorm<Eigen::Infinity>() < 1e-12) break;
        Eigen::VectorXd d = mem.direction(G);
        double slope = G.dot(d);
        if (!(slope < 0)) {
            d = -G;
            slope = -G.squaredNorm();
            mem.clear();
        }
        double step = mem.empty() ? std::min(1.0, 1.0 / std::max(1e-300, G.template lpNorm<Eigen::Infinity>())) : 1.0;
        Eigen::VectorXd Xn;
        double En = 0;
        bool ok = false;
        int ls = 0;
        for (; ls < 60; ++ls, step *= 0.5) {
            Xn = X + step * d;
            // the first trial, usually accepted, also takes the gradient (the same sums: E is unchanged)
            En = u.eval(Xn, eps, ls == 0 ? &Gn : nullptr, dm);
            if (std::isfinite(En) && En <= E + 1e-4 * step * slope) {
                ok = true;
                break;
            }
        }
        if (!ok) break;
        if (ls > 0) u.eval(Xn, eps, &Gn, dm);
        mem.push(Xn - X, Gn - G, 1e-16);
        X = Xn;
        G = Gn;
        const double dE = E - En;
        E = En;
        if (dE <= 1e-13 * std::max(1.0, std::abs(E))) break;
    }
    return it;
}

/// The untangling loop (IgmOptions' max_rounds, max_lbfgs, stall_rounds): x is left at the round with the
/// fewest non-positive simplices (the start counting as round -1). Returns the rounds run.
template <int D>
std::uint32_t untangle_loop(Untangler<D>& u, std::uint32_t max_rounds, std::uint32_t max_lbfgs,
                            std::uint32_t stall_rounds, std::uint32_t vertex_rounds) {
    if (u.n_var() == 0) return 0;
    Eigen::VectorXd X = u.pack();
    double detmin = 0;
    u.eval(X, 1, nullptr, detmin);
    double eps = std::sqrt(1e-6 + 0.04 * std::pow(std::min(detmin, 0.0), 2));
    std::uint32_t round = 0;
    Eigen::VectorXd best = X;
    std::uint32_t best_bad = u.nonpositive(X), best_round = 0;
    const std::uint32_t start_bad = best_bad;
    for (; round < max_rounds; ++round) {
        const double E_prev = u.eval(X, eps, nullptr, detmin);
        lbfgs(u, X, eps, max_lbfgs);
        const double E = u.eval(X, eps, nullptr, detmin);
        if (const std::uint32_t bad = u.nonpositive(X); bad < best_bad || bad == 0) {
            best = X, best_bad = bad, best_round = round;
        } else if (round - best_round >= (best_bad < start_bad ? 2 * stall_rounds : stall_rounds)) {
            // no progress: stop. A block that has made progress gets twice the rounds (cutsphere coarsest:
            // 18/20 blocks bijective with 5, 19/20 with 10); one that never did is stuck where Tutte left it
            // (s09c_bridge's blocks around the collapse, whose inverted tets are ~1e-30 in volume), and 10
            // rounds for those too cost s09c > 150 s
            ++round;
            break;
        }
        const double sigma = std::max(1 - E / E_prev, 0.1);
        const double mu = (1 - sigma) * chi(eps, detmin);
        eps = detmin < mu ? 2 * std::sqrt(mu * (mu - detmin)) : 1e-13;
        if (detmin > 0 && std::abs(E_prev - E) / E < 1e-5) {
            ++round;
            break;
        }
    }
    if (best_bad > 0 && vertex_rounds > 0) {
        // L-BFGS stalled with simplices inverted: continue from its best by vertex sweeps
        X = best;
        std::uint32_t since = 0;
        for (std::uint32_t r = 0; r < vertex_rounds && best_bad > 0; ++r, ++round) {
            u.vertex_sweep(X, 8, 8);
            u.lp_sweep(X);
            if (const std::uint32_t bad = u.nonpositive(X); bad < best_bad) {
                best = X, best_bad = bad, since = 0;
            } else if (++since >= stall_rounds) {
                ++round;
                break;
            }
        }
    }
    u.unpack(best);
    return round;
}

}  // namespace hexc::igm::detail
