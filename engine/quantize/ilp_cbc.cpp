#include <Cbc_C_Interface.h>

#include <cmath>
#include <memory>

#include "core/str.hpp"
#include "quantize/ilp.hpp"

namespace hexc {

const char* ilp_solver_name() {
    return "cbc";
}

IlpResult solve_ilp(const Ilp& p) {
    std::unique_ptr<Cbc_Model, void (*)(Cbc_Model*)> m(Cbc_newModel(), Cbc_deleteModel);
    Cbc_setLogLevel(m.get(), 0);
    Cbc_setMaximumSeconds(m.get(), p.seconds);
    const int n = p.n_int + p.n_cont;
    for (int j = 0; j < n; ++j)
        Cbc_addCol(m.get(), "", p.lb.empty() ? 0.0 : p.lb[static_cast<std::size_t>(j)],
                   p.ub.empty() || std::isinf(p.ub[static_cast<std::size_t>(j)]) ? 1e30 : p.ub[static_cast<std::size_t>(j)], p.obj[static_cast<std::size_t>(j)],
                   j < p.n_int ? 1 : 0, 0, nullptr, nullptr);
    std::vector<int> cols;
    std::vector<double> vals;
    for (const IlpRow& r : p.rows) {
        cols.clear();
        vals.clear();
        for (const auto& [c, v] : r.terms) cols.push_back(c), vals.push_back(v);
        Cbc_addRow(m.get(), "", static_cast<int>(cols.size()), cols.data(), vals.data(), r.sense, r.rhs);
    }
    Cbc_solve(m.get());
    IlpResult res;
    res.status = str("Cbc status ", Cbc_status(m.get()), ", secondary ", Cbc_secondaryStatus(m.get()));
    const double* x = Cbc_bestSolution(m.get());  // NULL when no integer solution was found
    if (x) res.x = std::vector<double>(x, x + n);
    return res;
}

}  // namespace hexc
