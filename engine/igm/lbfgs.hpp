#pragma once
/// The curvature memory of limited-memory BFGS and its two-loop recursion (Nocedal & Wright, Alg. 7.4),
/// shared by the untangler (untangle_impl.hpp) and the distortion optimisation (optimize.cpp). The line
/// searches stay with their callers on purpose: the untangler's plain Armijo backtracking may cross a flip
/// (its energy is finite there), the optimisation's must stop below the first one.
#include <cstddef>
#include <deque>
#include <vector>

#include <Eigen/Core>

namespace hexc::igm::detail {

class LbfgsMemory {
public:
    explicit LbfgsMemory(std::size_t capacity = 8) : capacity_(capacity) {}

    [[nodiscard]] bool empty() const { return pairs_.empty(); }
    void clear() { pairs_.clear(); }

    /// Keeps the step s = x⁺ - x with its gradient change y = g⁺ - g when s·y > rel_curvature·‖s‖‖y‖
    /// (a pair with s·y <= 0 would make the implied Hessian indefinite); the oldest pair goes past capacity.
    void push(Eigen::VectorXd s, Eigen::VectorXd y, double rel_curvature) {
        const double sy = s.dot(y);
        if (!(sy > rel_curvature * s.norm() * y.norm())) return;
        pairs_.push_back({std::move(s), std::move(y), 1 / sy});
        if (pairs_.size() > capacity_) pairs_.pop_front();
    }

    /// The quasi-Newton direction -H g of the pairs kept (the initial H scaled by s·y / y·y of the newest
    /// pair; -g when there is none). Post: not checked for descent — callers restart from -g if d·g >= 0.
    [[nodiscard]] Eigen::VectorXd direction(const Eigen::VectorXd& g) const {
        Eigen::VectorXd d = -g;
        alpha_.resize(pairs_.size());
        for (std::size_t i = pairs_.size(); i-- > 0;) {
            alpha_[i] = pairs_[i].rho * pairs_[i].s.dot(d);
            d -= alpha_[i] * pairs_[i].y;
        }
        if (!pairs_.empty()) d *= pairs_.back().s.dot(pairs_.back().y) / pairs_.back().y.squaredNorm();
        for (std::size_t i = 0; i < pairs_.size(); ++i) {
            const double beta = pairs_[i].rho * pairs_[i].y.dot(d);
            d += (alpha_[i] - beta) * pairs_[i].s;
        }
        return d;
    }

private:
    struct Pair {
        Eigen::VectorXd s, y;
        double rho;  ///< 1 / s·y
    };
    std::size_t capacity_;
    std::deque<Pair> pairs_;
    mutable std::vector<double> alpha_;  ///< scratch of direction()
};

}  // namespace hexc::igm::detail
