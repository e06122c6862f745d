#include "quantize/quantize.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "check/check_tmesh.hpp"
#include "core/str.hpp"
#include "quantize/block_geometry.hpp"
#include "quantize/ilp.hpp"
#include "quantize/separation.hpp"

namespace hexc {

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// A linear form in the arc lengths: arc id -> integer coefficient (no zero entries).
using Form = std::map<std::uint32_t, std::int64_t>;

void add_to(Form& f, const Form& g, std::int64_t factor) {
    for (const auto& [a, c] : g)
        if ((f[a] += factor * c) == 0) f.erase(a);
}

template <class Lengths>
double eval(const Form& f, const Lengths& len) {
    double s = 0;
    for (const auto& [a, c] : f) s += static_cast<double>(c) * static_cast<double>(len[a]);
    return s;
}

/// Per block: the spanning tree of block_nodes and each node's three coordinates as forms.
struct BlockForms {
    BlockNodes bn;
    std::vector<std::array<Form, 3>> f;  ///< per entry

    BlockForms(const Complex& cx, Block b) : bn(block_nodes(cx, b)) {
        f.resize(bn.nodes.size());
        for (std::uint32_t e = 1; e < bn.nodes.size(); ++e) {  // parents come first
            f[e] = f[bn.parent[e]];
            const Dir d = bn.via_dir[e];
            add_to(f[e][axis(d)], Form{{bn.via[e].v, 1}}, negative(d) ? -1 : 1);
        }
    }
    [[nodiscard]] const Form& of(Node n, int k) const { return f[bn.find(n)][k]; }
};

/// Everything one quantize() call shares.
struct Problem {
    const Complex& cx;
    const CriticalEntities& ce;
    const QuantizeOptions& opt;
    std::vector<double> target;  ///< s L_a (hexes mode)
    double tol = 0;              ///< below this a form's parametric value is zero
    std::vector<Form> rows_ge1;  ///< links and cuts: form >= 1
    std::set<Form> seen_cuts;

    /// The level of carrier c along axis k in block b (a form), or none when c extends along k.
    [[nodiscard]] std::optional<Form> level(const BlockForms& bf, const CellRef& c, Patch p, Block b, int k) const {
        if (c.dim == 0) return bf.of(Node{c.id}, k);
        if (c.dim == 1) {
            const Form& f0 = bf.of(cx.arc_node[c.id][0], k);
            Form d = bf.of(cx.arc_node[c.id][1], k);
            add_to(d, f0, -1);
            if (std::abs(eval(d, cx.arc_param_length)) > tol) return std::nullopt;  // the arc runs along k
            return f0;
        }
        const int normal = 3 - axis(side_dir_in(cx, p, 0, b)) - axis(side_dir_in(cx, p, 1, b));
        if (k != normal) return std::nullopt;
        return bf.of(cx.halfarc_from(cx.patch_arcs[p.v][cx.patch_side_begin[p.v][0]]), k);
    }

    /// Adds to `cut` the zero extents between carrier c1 of q1 and c2 of q2, which coincide in block b.
    void add_edge(Form& cut, const BlockForms& bf, Block b, const CellRef& c1, const PatchPoint& q1, const CellRef& c2,
                  const PatchPoint& q2) const {
        for (int k = 0; k < 3; ++k) {
            const auto f1 = level(bf, c1, q1.p, b, k), f2 = level(bf, c2, q2.p, b, k);
            if (!f1 || !f2) continue;
            Form g = *f2;
            add_to(g, *f1, -1);
            const double v = eval(g, cx.arc_param_length);
            if (std::abs(v) <= tol || eval(g, cx.arc_length) != 0) continue;
            add_to(cut, g, v > 0 ? 1 : -1);
        }
    }

    /// The cut for one violation: its zero extents along the chain, else the zero arcs of its blocks.
    [[nodiscard]] Form cut_for(const SeparationViolation& v, bool& fallback) const {
        std::map<std::uint32_t, std::unique_ptr<BlockForms>> forms;
        auto forms_of = [&](Block b) -> const BlockForms& {
            auto& slot = forms[b.v];
            if (!slot) slot = std::make_unique<BlockForms>(cx, b);
            return *slot;
        };
        auto carrier = [&](std::size_t k) {
            if (k == 0) return v.from_cell;
            if (k + 1 == v.points.size()) return v.to_cell;
            std::vector<CellRef> cs;
            const PatchPoint& q = v.points[k];
            point_carriers(cx, q, cx.patch_side_length(q.p, 0), cx.patch_side_length(q.p, 1), cs);
            return cs.front();
        };
        Form cut;
        std::vector<Block> blocks = v.via;
        if (v.points.size() == 1) {
            blocks.push_back(cx.patch_block[v.points[0].p.v][0]);
            add_edge(cut, forms_of(blocks[0]), blocks[0], v.from_cell, v.points[0], v.to_cell, v.points[0]);
        }
        for (std::size_t k = 0; k + 1 < v.points.size(); ++k)
            add_edge(cut, forms_of(v.via[k]), v.via[k], carrier(k), v.points[k], carrier(k + 1), v.points[k + 1]);
        fallback = cut.empty() || eval(cut, cx.arc_length) >= 1;
        if (!fallback) return cut;
        cut.clear();
        for (const Block b : blocks)
            for (const HalfPatch hp : cx.block_patches[b.v])
                for (const HalfArc h : cx.patch_arcs[hp.patch().v])
                    if (cx.arc_length[h.arc().v] == 0) cut[h.arc().v] = 1;
        return cut;
    }
};

/// One integer program; returns the lengths or throws.
std::vector<std::int32_t> solve(const Problem& pb) {
    const Complex& cx = pb.cx;
    const int n = static_cast<int>(cx.n_arcs());
    const bool coarsest = pb.opt.mode == QuantizeOptions::Mode::coarsest;
    Ilp ilp;
    ilp.n_int = n;
    ilp.n_cont = coarsest ? 0 : n;  // e_a >= |x_a - t_a|
    ilp.obj.assign(static_cast<std::size_t>(n), coarsest ? 1.0 : 0.0);
    ilp.obj.resize(static_cast<std::size_t>(ilp.n_int + ilp.n_cont), 1.0);
    ilp.seconds = pb.opt.seconds_per_solve;
    if (!coarsest) ilp.rel_gap = pb.opt.hexes_gap, ilp.node_limit = pb.opt.node_limit;
    const double min_len = pb.opt.min_arc_length;
    if (min_len > 0) {  // the e_a columns stay >= 0
        ilp.lb.assign(ilp.obj.size(), 0.0);
        std::fill_n(ilp.lb.begin(), n, min_len);
    }
    auto row = [&](const Form& f, char sense, double rhs) {
        IlpRow r{{}, sense, rhs};
        for (const auto& [a, c] : f) r.terms.emplace_back(static_cast<int>(a), static_cast<double>(c));
        ilp.rows.push_back(std::move(r));
    };
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        for (int k = 0; k < 2; ++k) {
            Form f;
            for (const HalfArc h : cx.patch_side(Patch{p}, k)) add_to(f, Form{{h.arc().v, 1}}, 1);
            for (const HalfArc h : cx.patch_side(Patch{p}, k + 2)) add_to(f, Form{{h.arc().v, 1}}, -1);
            if (!f.empty()) row(f, 'E', 0);
        }
    for (const Form& f : pb.rows_ge1) row(f, 'G', 1);
    if (!coarsest)
        for (int a = 0; a < n; ++a) {
            const auto e = static_cast<std::uint32_t>(n + a), x = static_cast<std::uint32_t>(a);
            row(Form{{x, -1}, {e, 1}}, 'G', -pb.target[x]);
            row(Form{{x, 1}, {e, 1}}, 'G', pb.target[x]);
        }
    IlpResult r;
    if (!coarsest) {
        // The L1 programs are slow to branch on; the LP relaxation (fast) is nearly integral, so first look
        // for integers within 1 of it, and only without success in the whole orthant.
        Ilp lp = ilp;
        lp.n_cont += lp.n_int;
        lp.n_int = 0;
        if (const IlpResult relaxed = solve_ilp(lp); relaxed.x) {
            Ilp boxed = ilp;
            if (boxed.lb.empty()) boxed.lb.assign(ilp.obj.size(), 0.0);
            boxed.ub.assign(ilp.obj.size(), std::numeric_limits<double>::infinity());
            for (int a = 0; a < n; ++a) {
                const double v = (*relaxed.x)[static_cast<std::size_t>(a)];
                boxed.lb[static_cast<std::size_t>(a)] = std::max(min_len, std::floor(v + 1e-9) - 1);
                boxed.ub[static_cast<std::size_t>(a)] = std::ceil(v - 1e-9) + 1;
            }
            r = solve_ilp(boxed);
        }
    }
    if (!r.x) r = solve_ilp(ilp);
    if (!r.x) throw QuantizeError(str("quantize: the integer program has no solution (", ilp_solver_name(), ": ", r.status, ")"));
    std::vector<std::int32_t> len(static_cast<std::size_t>(n));
    for (int a = 0; a < n; ++a) len[static_cast<std::size_t>(a)] = static_cast<std::int32_t>(std::llround((*r.x)[static_cast<std::size_t>(a)]));
    return len;
}

/// s such that s^3 Σ_b Π_k L_b,k = N (the parametric block volumes).
double hex_scale(const Complex& cx, std::uint64_t hexes) {
    double vol = 0;
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) {
        double v = 1;
        for (int k = 0; k < 3; ++k) {
            double s = 0;
            for (const HalfArc h : cx.block_frame[b].edge_arcs[block_edge_index(k, false, false)]) s += cx.arc_param_length[h.arc().v];
            v *= s;
        }
        vol += v;
    }
    if (!(vol > 0)) throw QuantizeError("quantize: the parametric volume of the blocks is not positive");
    return std::cbrt(static_cast<double>(hexes) / vol);
}

}  // namespace

QuantizeStats quantize(Complex& cx, const QuantizeOptions& opt) {
    const double t0 = now();
    QuantizeStats st;
    const CriticalEntities ce = critical_entities(cx);
    Problem pb{cx, ce, opt, {}, 0, {}, {}};
    double total = 0;
    for (const double l : cx.arc_param_length) total += l;
    pb.tol = 1e-9 * total + 1e-12;
    if (opt.min_arc_length < 0) throw QuantizeError("quantize: min_arc_length must not be negative");
    if (opt.mode == QuantizeOptions::Mode::hexes) {
        if (opt.hexes == 0) throw QuantizeError("quantize: the target hex count must be at least 1");
        st.scale = hex_scale(cx, opt.hexes);
        for (const double l : cx.arc_param_length) pb.target.push_back(st.scale * l);
    }
    for (std::uint32_t e = 0; e < ce.size(); ++e) {  // links >= 1; not every arc of a region 0
        Form f;
        if (ce.kind[e] == CriticalEntities::Kind::link)
            for (const Arc a : ce.link_arcs[e]) f[a.v] = 1;
        if (ce.kind[e] == CriticalEntities::Kind::region)
            for (const Arc a : region_arcs(cx, ce, e)) f[a.v] = 1;
        if (!f.empty()) pb.rows_ge1.push_back(std::move(f));
    }
    const std::vector<std::int32_t> before = cx.arc_length;
    try {
        for (;;) {
            if (st.rounds == opt.max_rounds)
                throw QuantizeError(str("quantize: no valid quantization after ", st.rounds, " rounds (", st.cuts, " cuts)"));
            double t = now();
            cx.arc_length = solve(pb);
            ++st.rounds;
            st.seconds_solve += now() - t;
            t = now();
            if (const auto v = check_tmesh(cx, {.require_quantization = true}); !v.empty())
                throw QuantizeError(str("quantize: the solver's lengths break ", first_violation(v)));
            const SeparationResult sep = check_separation(cx, ce);
            if (!sep.invalid.empty() || !sep.skipped.empty()) throw QuantizeError(str("quantize: ", sep.invalid, sep.skipped));
            std::uint32_t added = 0;
            for (const SeparationViolation& v : sep.violations) {
                bool fallback = false;
                Form cut = pb.cut_for(v, fallback);
                if (cut.empty() || !pb.seen_cuts.insert(cut).second) continue;
                pb.rows_ge1.push_back(std::move(cut));
                ++added, ++st.cuts, st.fallback_cuts += fallback;
            }
            st.seconds_check += now() - t;
            if (sep.violations.empty()) break;
            if (added == 0)
                throw QuantizeError(str("quantize: cannot separate ", ce.name(sep.violations[0].e), " and ",
                                        ce.name(sep.violations[0].f), " (no cut excludes the current solution)"));
        }
        if (const auto v = check_quantization(cx, ce); !v.empty())
            throw QuantizeError(str("quantize: the result fails validation: ", first_violation(v)));
    } catch (...) {
        cx.arc_length = before;
        throw;
    }
    st.zeros = zero_counts(cx);
    st.seconds = now() - t0;
    return st;
}

}  // namespace hexc
