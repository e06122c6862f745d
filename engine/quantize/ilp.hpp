#pragma once
/// A small integer program and the one call that solves it, so the quantizer does not depend on a solver's
/// API. Backend chosen at configure time (HEXC_ILP_SOLVER): GLPK (libglpk-dev, GPL-3, the default: its
/// license is compatible with hexcollapse's AGPL) or Cbc (coinor-libcbc-dev, EPL-1.0, which the FSF lists
/// as GPL-incompatible: for local experiments only).
///
///   minimize Σ obj[j] x_j  subject to  rows,  x_j >= 0,  x_j integer for j < n_int
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hexc {

struct IlpRow {
    std::vector<std::pair<int, double>> terms;  ///< (column, coefficient), columns distinct
    char sense = 'E';                           ///< 'E' =, 'G' >=, 'L' <=
    double rhs = 0;
};

struct Ilp {
    int n_int = 0;            ///< integer columns 0 .. n_int-1
    int n_cont = 0;           ///< continuous columns n_int .. n_int+n_cont-1
    std::vector<double> obj;  ///< per column
    std::vector<double> ub;   ///< per column upper bound, infinity for none; empty: none
    std::vector<double> lb;   ///< per column lower bound; empty: 0
    std::vector<IlpRow> rows;
    double seconds = 60;      ///< time limit; the best integer solution found by then is returned (a safety
                              ///< net only: where it hits, the result depends on the machine's speed)
    double rel_gap = 0;       ///< stop when (incumbent - bound) / |incumbent| <= rel_gap
    int node_limit = 0;       ///< > 0: stop after this many branch-and-bound nodes once a solution exists
                              ///< (deterministic, unlike the time limit)
};

struct IlpResult {
    std::optional<std::vector<double>> x;  ///< the solution, or none (infeasible, or none found in time)
    std::string status;                    ///< the backend's status, for messages
};

/// Deterministic (single-threaded, no randomized seeds reaching the result). Cost: the solver's.
[[nodiscard]] IlpResult solve_ilp(const Ilp& p);

/// "glpk" or "cbc".
[[nodiscard]] const char* ilp_solver_name();

}  // namespace hexc
