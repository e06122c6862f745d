#include <glpk.h>

#include <cmath>
#include <memory>

#include "core/str.hpp"
#include "quantize/ilp.hpp"

namespace hexc {

const char* ilp_solver_name() {
    return "glpk";
}

namespace {

struct NodeCap {
    int limit = 0, nodes = 0;
};

/// Counts branch-and-bound subproblems; ends the search at the cap once an integer solution exists.
void on_event(glp_tree* t, void* info) {
    auto* cap = static_cast<NodeCap*>(info);
    if (glp_ios_reason(t) != GLP_ISELECT) return;
    if (cap->limit > 0 && ++cap->nodes > cap->limit && glp_ios_best_node(t) != 0 &&
        glp_mip_status(glp_ios_get_prob(t)) == GLP_FEAS)
        glp_ios_terminate(t);
}

}  // namespace

IlpResult solve_ilp(const Ilp& p) {
    std::unique_ptr<glp_prob, void (*)(glp_prob*)> lp(glp_create_prob(), glp_delete_prob);
    glp_term_out(GLP_OFF);
    const int n = p.n_int + p.n_cont;
    glp_set_obj_dir(lp.get(), GLP_MIN);
    if (n > 0) glp_add_cols(lp.get(), n);
    for (int j = 0; j < n; ++j) {
        const double lo = p.lb.empty() ? 0.0 : p.lb[static_cast<std::size_t>(j)];
        if (p.ub.empty() || std::isinf(p.ub[static_cast<std::size_t>(j)])) glp_set_col_bnds(lp.get(), j + 1, GLP_LO, lo, 0.0);
        else glp_set_col_bnds(lp.get(), j + 1, GLP_DB, lo, p.ub[static_cast<std::size_t>(j)]);
        glp_set_obj_coef(lp.get(), j + 1, p.obj[static_cast<std::size_t>(j)]);
        if (j < p.n_int) glp_set_col_kind(lp.get(), j + 1, GLP_IV);
    }
    if (!p.rows.empty()) glp_add_rows(lp.get(), static_cast<int>(p.rows.size()));
    std::vector<int> ind;
    std::vector<double> val;
    for (std::size_t i = 0; i < p.rows.size(); ++i) {
        const IlpRow& r = p.rows[i];
        const int row = static_cast<int>(i) + 1;
        const int type = r.sense == 'E' ? GLP_FX : r.sense == 'G' ? GLP_LO : GLP_UP;
        glp_set_row_bnds(lp.get(), row, type, r.rhs, r.rhs);
        ind.assign(1, 0);  // GLPK arrays are 1-based
        val.assign(1, 0.0);
        for (const auto& [c, v] : r.terms) ind.push_back(c + 1), val.push_back(v);
        glp_set_mat_row(lp.get(), row, static_cast<int>(r.terms.size()), ind.data(), val.data());
    }
    glp_iocp parm;
    glp_init_iocp(&parm);
    parm.presolve = GLP_ON;  // solves the LP relaxation itself
    parm.msg_lev = GLP_MSG_OFF;
    parm.tm_lim = static_cast<int>(p.seconds * 1000);
    parm.mip_gap = p.rel_gap;
    parm.gmi_cuts = GLP_ON;  // cuts and the feasibility pump: the L1 programs of --hexes need them
    parm.mir_cuts = GLP_ON;
    parm.fp_heur = GLP_ON;
    NodeCap cap{p.node_limit, 0};
    parm.cb_func = on_event;
    parm.cb_info = &cap;
    const int ret = glp_intopt(lp.get(), &parm);
    const int st = glp_mip_status(lp.get());
    IlpResult res;
    res.status = str("glp_intopt ", ret, ", status ", st);
    if (st != GLP_OPT && st != GLP_FEAS) return res;
    std::vector<double> x(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) x[static_cast<std::size_t>(j)] = glp_mip_col_val(lp.get(), j + 1);
    res.x = std::move(x);
    return res;
}

}  // namespace hexc
