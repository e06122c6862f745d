#include "collapse/collapse.hpp"

#include <algorithm>
#include <chrono>
#include <queue>
#include <map>
#include <random>

#include "check/check_embedding.hpp"
#include "check/check_tmesh.hpp"
#include "collapse/bisect.hpp"
#include "collapse/block_bisect.hpp"
#include "collapse/embedded.hpp"
#include "core/str.hpp"
#include "quantize/check_quantization.hpp"

namespace hexc::collapse {

const char* to_string(Order o) {
    switch (o) {
        case Order::smallest: return "smallest";
        case Order::random: return "random";
        case Order::coordinated: return "coordinated";
    }
    return "?";
}

const char* to_string(CheckMode c) {
    switch (c) {
        case CheckMode::off: return "off";
        case CheckMode::end: return "end";
        case CheckMode::every: return "every";
    }
    return "?";
}

namespace {

constexpr std::uint8_t kFixed = flag_feature | flag_singular | flag_critical;

/// The last successor of halfarc h's collapse (App. A.1): when h's arc lies on a critical link (a domain
/// crease, a feature or singular curve), the one other arc of the from-node on a link; invalid otherwise
/// or when there is not exactly one (then the node is a branch of links and is locked).
Arc last_successor(const Complex& cx, HalfArc h) {
    if (!(cx.arc_flags[h.arc().v] & kFixed)) return {};
    Arc last;
    int n = 0;
    for (const HalfArc g : cx.node_halfarcs[cx.halfarc_from(h).v])
        if (g.arc() != h.arc() && (cx.arc_flags[g.arc().v] & kFixed)) ++n, last = g.arc();
    return n == 1 ? last : Arc{};
}

/// Why halfarc h's collapse (its from-node vanishing) is locked, or "" (App. A.1, Sec. 6.2.1): the
/// vanishing node and everything it drags must be free to move; a node on a critical link moves only
/// along it, its last successor following.
std::string arc_lock(const Complex& cx, HalfArc h) {
    const Arc a = h.arc();
    const Node from = cx.halfarc_from(h);
    const std::uint8_t nf = cx.node_flags[from.v];
    if (nf & kFixed) return str("node ", from.v, " is a feature, singular or critical node");
    if ((nf & flag_boundary) && !(cx.arc_flags[a.v] & flag_boundary))
        return str("node ", from.v, " is on the boundary and the arc is not");
    const Arc last = last_successor(cx, h);
    if ((cx.arc_flags[a.v] & kFixed) && !last.valid())
        return str("node ", from.v, " does not continue the critical arc ", a.v, " by exactly one critical arc");
    // a node on a feature surface moves only within it (NODEARCPATCHSHIFT keeps the surface like the
    // boundary): along an arc of the surface, and not while it is on the boundary or a critical link too
    // (a feature patch on the boundary counts as boundary: A.1 keeps it there)
    const auto feature = [&](Patch p) { return (cx.patch_flags[p.v] & flag_feature) && !cx.is_boundary(p); };
    const auto& ap = cx.arc_patches[a.v];
    const bool in_surface = std::any_of(ap.begin(), ap.end(), feature);
    for (const HalfArc g : cx.node_halfarcs[from.v]) {
        if (g.arc() == a || g.arc() == last) continue;
        if (cx.arc_flags[g.arc().v] & kFixed) return str("node ", from.v, " ends the fixed arc ", g.arc().v);
        for (const Patch p : cx.arc_patches[g.arc().v])
            if (feature(p) && (!in_surface || (nf & flag_boundary) || last.valid()))
                return str("node ", from.v, " is on the feature patch ", p.v, " and arc ", a.v, " does not run in its surface");
    }
    return "";
}

/// Why arc `moving` may not be the moving side of pillow patch p, or "".
std::string patch_lock(const Complex& cx, Patch p, Arc moving) {
    const Arc stay = pillow_partner(cx, p, moving);
    if (cx.arc_flags[moving.v] & kFixed) return str("arc ", moving.v, " is a feature, singular or critical arc");
    if ((cx.arc_flags[moving.v] & flag_boundary) && !(cx.arc_flags[stay.v] & flag_boundary))
        return str("arc ", moving.v, " is on the boundary and arc ", stay.v, " is not");
    for (const Patch q : cx.arc_patches[moving.v])
        if (q != p && (cx.patch_flags[q.v] & flag_feature) && !cx.is_boundary(q))
            return str("arc ", moving.v, " bounds the feature patch ", q.v);
    return "";
}

/// Why patch `vanishing` may not vanish in pillow block b, or "".
std::string block_lock(const Complex& cx, Patch vanishing) {
    if (cx.is_boundary(vanishing) || (cx.patch_flags[vanishing.v] & flag_boundary))
        return str("patch ", vanishing.v, " is on the boundary");
    if (cx.patch_flags[vanishing.v] & kFixed) return str("patch ", vanishing.v, " is a feature or critical patch");
    return "";
}

bool is_zero_patch(const Complex& cx, Patch p) {
    return cx.patch_side_length(p, 0) == 0 || cx.patch_side_length(p, 1) == 0;
}

/// A block with an edge run of length 0 (zero volume).
bool is_zero_block(const Complex& cx, Block b) {
    const BlockFrame& f = cx.block_frame[b.v];
    for (int ax = 0; ax < 3; ++ax) {
        std::int64_t s = 0;
        for (const HalfArc h : f.edge_arcs[4 * ax]) s += cx.arc_length[h.arc().v];
        if (s == 0) return true;
    }
    return false;
}

class Collapser {
public:
    Collapser(Complex& cx, TetMesh* m, Embedding* emb, const CollapseOptions& opt, CollapseStats& st)
        : cx_(cx), m_(m), emb_(emb), opt_(opt), st_(st), rng_(opt.seed) {}

    CollapseResult run() {
        CollapseResult res;
        if (opt_.check != CheckMode::off && !check("reading the input", res)) return res;
        rescan();
        std::uint64_t ops = 0;
        bool rescanned = false;
        while (ops < opt_.max_ops) {
            std::string err;
            const int did = step(err);
            if (did < 0) {
                res.error = err;
                return res;
            }
            if (did > 0) {
                ++ops;
                rescanned = false;
                if (m_ && opt_.derefine) {
                    const auto t0 = std::chrono::steady_clock::now();
                    derefine(*m_, dirty_, st_.shift);
                    st_.derefine_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                }
                if (opt_.check == CheckMode::every && !check(last_op_, res)) return res;
                if (opt_.on_operator) opt_.on_operator(st_);
                continue;
            }
            if (rescanned || !zeros_left()) break;
            ++st_.rescans;
            rescan();
            rescanned = true;
        }
        if (ops >= opt_.max_ops) {
            res.error = str("stopped after ", ops, " operations (max_ops): the strategy does not converge");
            return res;
        }
        if (zeros_left()) {
            res.error = stuck_reason();
            if (!last_refusal_.empty()) res.error += str(" (last refused: ", last_refusal_, ")");
            return res;
        }
        final_derefine();
        if (m_ && opt_.check == CheckMode::every && !check("the final de-refinement", res)) return res;
        res.ok = true;
        return res;
    }

private:
    // ---- candidates --------------------------------------------------------------------------------
    using Entry = std::pair<double, std::uint32_t>;
    using MinQueue = std::priority_queue<Entry, std::vector<Entry>, std::greater<>>;

    double key(double natural) { return opt_.order == Order::random ? std::uniform_real_distribution<double>(0, 1)(rng_) : natural; }

    void push_block(Block b) {
        if (!cx_.alive(b)) return;
        if (cx_.block_patches[b.v].size() <= 2) blocks_.push({key(b.v), b.v});
        else if (is_zero_block(cx_, b)) quasi_blocks_.push({key(b.v), b.v});
    }
    void push_patch(Patch p) {
        if (!cx_.alive(p)) return;
        if (cx_.patch_arcs[p.v].size() == 2) patches_.push({key(p.v), p.v});
        else if (is_zero_patch(cx_, p)) quasi_.push({key(p.v), p.v});
    }
    void push_arc(Arc a) {
        if (cx_.alive(a) && cx_.arc_length[a.v] == 0) arcs_.push({key(cx_.arc_param_length[a.v]), a.v});
    }
    void push_around_node(Node n) {
        for (const HalfArc h : cx_.node_halfarcs[n.v]) {
            push_arc(h.arc());
            for (const Patch p : cx_.arc_patches[h.arc().v]) {
                push_patch(p);
                for (const Block b : cx_.patch_block[p.v])
                    if (b.valid()) push_block(b);
            }
        }
    }
    /// Refinement vertices that stayed needed through DirtyVerts::kMaxDerefineTries calls left the list;
    /// once every collapse is done many are free again: one more pass over all of the run's refinement
    /// vertices that are still alive (each id once, newest first), repeated while it removes any.
    void final_derefine() {
        if (!m_ || !opt_.derefine) return;
        const auto t0 = std::chrono::steady_clock::now();
        derefine_all(*m_, dirty_, st_.shift, 4);
        st_.derefine_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }

    /// Coordinated directions (Sec. 6.2.1): smallest unassigned zero arc first, its least-effort unlocked
    /// direction flooded across patch sides of length 0 (and their opposite sides) to the zero arcs there,
    /// each given the halfarc that runs the same way in the patch's frame.
    void assign_directions() {
        preferred_.assign(cx_.n_arcs(), HalfArc{});
        std::vector<std::pair<double, std::uint32_t>> zeros;
        for (std::uint32_t a = 0; a < cx_.n_arcs(); ++a)
            if (cx_.alive(Arc{a}) && cx_.arc_length[a] == 0) zeros.emplace_back(cx_.arc_param_length[a], a);
        std::sort(zeros.begin(), zeros.end());
        std::vector<Arc> queue;
        for (const auto& [len, id] : zeros) {
            const Arc seed{id};
            if (preferred_[id].valid()) continue;
            HalfArc h0(seed, false), h1(seed, true);
            const auto val = [&](HalfArc h) { return cx_.node_halfarcs[cx_.halfarc_from(h).v].size(); };
            if (val(h1) < val(h0)) std::swap(h0, h1);
            preferred_[id] = arc_lock(cx_, h0).empty() || !arc_lock(cx_, h1).empty() ? h0 : h1;
            queue.assign(1, seed);
            for (std::size_t qi = 0; qi < queue.size(); ++qi) flood_from(queue[qi], queue);
        }
    }
    /// Spreads arc a's preferred direction to the zero arcs of the zero-length patch sides holding a and
    /// of their opposite sides; newly assigned arcs are appended to `queue`.
    void flood_from(Arc a, std::vector<Arc>& queue) {
        for (const Patch p : cx_.arc_patches[a.v]) {
            const auto& cyc = cx_.patch_arcs[p.v];
            const std::size_t n = cyc.size();
            for (int k = 0; k < 4; ++k) {
                const std::size_t len = cx_.patch_side_size(p, k), begin = cx_.patch_side_begin[p.v][k];
                int sign_a = 0;  // +1: a's preferred halfarc runs like side k's cycle order
                for (std::size_t i = 0; i < len; ++i) {
                    const HalfArc c = cyc[(begin + i) % n];
                    if (c.arc() == a) sign_a = preferred_[a.v] == c ? 1 : -1;
                }
                if (sign_a == 0 || cx_.patch_side_length(p, k) != 0) continue;
                // side k and its opposite k+2 (which runs the other way in the cycle)
                for (const int j : {k, (k + 2) % 4}) {
                    const std::size_t lj = cx_.patch_side_size(p, j), bj = cx_.patch_side_begin[p.v][j];
                    for (std::size_t i = 0; i < lj; ++i) {
                        const HalfArc c = cyc[(bj + i) % n];
                        if (preferred_[c.arc().v].valid() || cx_.arc_length[c.arc().v] != 0) continue;
                        const int s = (j == k ? 1 : -1) * sign_a;
                        preferred_[c.arc().v] = s > 0 ? c : c.opp();
                        queue.push_back(c.arc());
                    }
                }
            }
        }
    }

    void rescan() {
        if (opt_.order == Order::coordinated) assign_directions();
        for (std::uint32_t b = 0; b < cx_.n_blocks(); ++b) push_block(Block{b});
        for (std::uint32_t p = 0; p < cx_.n_patches(); ++p) push_patch(Patch{p});
        for (std::uint32_t a = 0; a < cx_.n_arcs(); ++a) push_arc(Arc{a});
    }

    bool zeros_left() const {
        const ZeroCounts z = zero_counts(cx_);
        return z.arcs + z.patches + z.blocks > 0;
    }

    // ---- one operation: 1 done, 0 nothing applicable, -1 error -------------------------------------
    int step(std::string& err) {
        while (!blocks_.empty()) {
            const Block b{blocks_.top().second};
            blocks_.pop();
            if (!cx_.alive(b) || cx_.block_patches[b.v].size() > 2) continue;
            if (cx_.block_patches[b.v].size() == 1) {
                if (!can_collapse_cigar_block(cx_, b).empty()) continue;
                return do_cigar(b, err);
            }
            const Patch p1 = cx_.block_patches[b.v][0].patch(), p2 = cx_.block_patches[b.v][1].patch();
            std::vector<Patch> order{p1, p2};
            if (opt_.order == Order::random && rng_() % 2) std::swap(order[0], order[1]);
            for (const Patch vanish : order) {
                if (!can_collapse_pillow_block(cx_, b, vanish).empty() || !block_lock(cx_, vanish).empty()) continue;
                return do_block(b, vanish, err);
            }
        }
        while (!patches_.empty()) {
            const Patch p{patches_.top().second};
            patches_.pop();
            if (!cx_.alive(p) || cx_.patch_arcs[p.v].size() != 2) continue;
            Arc a0 = cx_.patch_arcs[p.v][0].arc(), a1 = cx_.patch_arcs[p.v][1].arc();
            // least effort: the arc with fewer patches to drag moves
            if (opt_.order == Order::random ? rng_() % 2 == 1 : cx_.arc_patches[a1.v].size() < cx_.arc_patches[a0.v].size())
                std::swap(a0, a1);
            for (const Arc moving : {a0, a1}) {
                if (!can_collapse_pillow_patch(cx_, p, moving).empty() || !patch_lock(cx_, p, moving).empty()) continue;
                if (const int did = do_patch(p, moving, err); did != 0) return did;  // 0: refused untouched
            }
        }
        while (!arcs_.empty()) {
            const Arc a{arcs_.top().second};
            arcs_.pop();
            if (!cx_.alive(a) || cx_.arc_length[a.v] != 0) continue;
            HalfArc h0(a, false), h1(a, true);
            // least effort: the node with fewer arcs moves; coordinated: the sheet's direction first
            const auto val = [&](HalfArc h) { return cx_.node_halfarcs[cx_.halfarc_from(h).v].size(); };
            if (opt_.order == Order::coordinated && a.v < preferred_.size() && preferred_[a.v].valid()) {
                if (preferred_[a.v] != h0) std::swap(h0, h1);
            } else if (opt_.order == Order::random ? rng_() % 2 == 1 : val(h1) < val(h0)) {
                std::swap(h0, h1);
            }
            for (const HalfArc h : {h0, h1}) {
                if (!can_collapse_arc(cx_, h).empty() || !arc_lock(cx_, h).empty()) continue;
                if (const int did = do_arc(h, err); did != 0) return did;  // 0: refused untouched
            }
            // neither way: a 2-cycle of zero arcs that bounds no patch is cut off by a block bisection
            // (Sec. 6.2), never collapsed into a zero loop
            if (opt_.bisect)
                if (const int did = do_cycle_bisect(a); did != 0) return did;
        }
        // 4 executable zero-patch bisection (after the arc collapses: the reference's order, REFERENCE-NOTES
        //   4.7; a bisection needs the zero arcs of the patch's two long sides collapsed to be executable)
        while (opt_.bisect && !quasi_.empty()) {
            const Patch p{quasi_.top().second};
            quasi_.pop();
            if (!cx_.alive(p) || !can_bisect_patch(cx_, p).empty()) continue;
            return do_bisect(p, err);
        }
        // 5 executable zero-block bisection (Alg. 4; last, as in the reference: it needs the zero arcs and
        //   zero patches of the block's four empty sides gone)
        while (opt_.bisect && !quasi_blocks_.empty()) {
            const Block b{quasi_blocks_.top().second};
            quasi_blocks_.pop();
            if (!cx_.alive(b) || !can_bisect_block(cx_, b).empty()) continue;
            // a block whose bisection could not be embedded is retried only once its patches changed
            if (const auto it = failed_blocks_.find(b.v); it != failed_blocks_.end() && it->second == block_signature(b))
                continue;
            if (const int did = do_block_bisect(b); did != 0) return did;
        }
        return 0;
    }

    /// What a retry of a failed block bisection waits for: a change of the block's halfpatches.
    std::vector<std::uint32_t> block_signature(Block b) const {
        std::vector<std::uint32_t> sig;
        for (const HalfPatch hp : cx_.block_patches[b.v]) sig.push_back(hp.v);
        std::sort(sig.begin(), sig.end());
        return sig;
    }

    /// 1: bisected, or cuts made before the embedding failed; 0: refused untouched. Never an error: a
    /// failure leaves the complex and the embedding valid.
    int do_block_bisect(Block b) {
        last_op_ = str("the bisection of quasi-pillow block ", b.v);
        BlockBisectResult out;
        const std::string why = bisect_block(cx_, m_, emb_, b, st_.shift, dirty_, &out);
        st_.patch_bisections += out.cuts;
        for (const Patch p : out.cut_patches) {
            push_patch(p);
            for (const HalfArc h : cx_.patch_arcs[p.v]) push_arc(h.arc());
        }
        if (!why.empty()) {
            // every cut made is a complete operation: the complex and the embedding are valid
            failed_blocks_[b.v] = block_signature(b);
            if (out.cuts == 0) return refused(why);
            last_refusal_ = str(last_op_, ": ", why);
            ++st_.refused;
            push_block(b);
            return 1;
        }
        ++st_.block_bisections;
        push_patch(out.new_patch);
        push_block(b);
        push_block(out.new_block);
        for (const HalfArc h : cx_.patch_arcs[out.new_patch.v])
            for (const Node n : cx_.arc_node[h.arc().v]) push_around_node(n);
        return 1;
    }

    /// Zero arc a and another zero arc between its two nodes that no patch holds both of: the block
    /// bisection along them on the first block (by id) where it is executable. 1: bisected; 0: none
    /// applies, or the embedding failed (nothing of the complex changed; that block is retried only once
    /// its patches changed).
    int do_cycle_bisect(Arc a) {
        const Node x = cx_.arc_node[a.v][0], y = cx_.arc_node[a.v][1];
        if (x == y) return 0;
        std::vector<Block> blocks;  // the blocks around a, by id (the same for every partner arc)
        for (const Patch p : cx_.arc_patches[a.v])
            for (const Block b : cx_.patch_block[p.v])
                if (b.valid()) blocks.push_back(b);
        std::sort(blocks.begin(), blocks.end());
        blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
        for (const HalfArc g : cx_.node_halfarcs[x.v]) {
            const Arc a2 = g.arc();
            if (a2 == a || cx_.halfarc_to(g) != y || cx_.arc_length[a2.v] != 0) continue;
            for (const Block b : blocks) {
                if (!can_bisect_block_at_cycle(cx_, b, a, a2).empty()) continue;
                if (const auto it = failed_blocks_.find(b.v); it != failed_blocks_.end() && it->second == block_signature(b))
                    continue;
                last_op_ = str("the block bisection of block ", b.v, " along the 2-cycle of zero arcs ", a.v, " and ", a2.v);
                BlockBisectResult out;
                if (const std::string why = bisect_block_at_cycle(cx_, m_, emb_, b, a, a2, st_.shift, dirty_, &out); !why.empty()) {
                    failed_blocks_[b.v] = block_signature(b);
                    refused(why);
                    continue;
                }
                ++st_.block_bisections;
                ++st_.cycle_bisections;
                push_patch(out.new_patch);
                push_block(b);
                push_block(out.new_block);
                for (const Node n : {x, y}) push_around_node(n);
                return 1;
            }
        }
        return 0;
    }

    int do_bisect(Patch p, std::string& err) {
        last_op_ = str("the bisection of quasi-pillow patch ", p.v);
        BisectResult out;
        const std::string why = bisect_patch(cx_, m_, emb_, p, st_.shift, dirty_, &out);
        if (!why.empty()) return fail(err, why);
        ++st_.patch_bisections;
        push_arc(out.new_arc);
        push_patch(p);
        push_patch(out.new_patch);
        for (const Node n : cx_.arc_node[out.new_arc.v]) push_around_node(n);
        return 1;
    }

    int do_block(Block b, Patch vanish, std::string& err) {
        const Patch stay = pillow_block_partner(cx_, b, vanish);
        last_op_ = str("the pillow-block collapse of block ", b.v, " (patch ", vanish.v, " onto patch ", stay.v, ")");
        if (m_) {
            const std::string why = embed_pillow_block_collapse(*m_, *emb_, b, vanish, st_.shift);
            if (!why.empty()) return fail(err, why);
        }
        collapse_pillow_block_connectivity(cx_, b, vanish);
        ++st_.block_collapses;
        for (const Block x : cx_.patch_block[stay.v])
            if (x.valid()) push_block(x);
        return 1;
    }

    int do_cigar(Block b, std::string& err) {
        const HalfPatch hp = cx_.block_patches[b.v][0];
        const Block c = cx_.patch_block[hp.patch().v][1 - hp.side()];
        last_op_ = str("the cigar-block collapse of block ", b.v, " (patch ", hp.patch().v, ", into block ", c.v, ")");
        if (m_) {
            const std::string why = embed_cigar_block_collapse(*m_, *emb_, b, st_.shift);
            if (!why.empty()) return fail(err, why);
        }
        collapse_cigar_block_connectivity(cx_, b);
        ++st_.block_collapses;
        push_block(c);
        return 1;
    }

    int do_patch(Patch p, Arc moving, std::string& err) {
        const Arc stay = pillow_partner(cx_, p, moving);
        const std::array<Block, 2> pb = cx_.patch_block[p.v];
        last_op_ = str("the pillow-patch collapse of patch ", p.v, " (arc ", moving.v, " onto arc ", stay.v, ")");
        if (m_) {
            bool untouched = false;
            const std::string why =
                embed_pillow_patch_collapse(*m_, *emb_, p, moving, st_.shift, dirty_, &untouched, opt_.patch_merge);
            if (!why.empty()) return untouched ? refused(why) : fail(err, why);
        }
        collapse_pillow_patch_connectivity(cx_, p, moving);
        ++st_.patch_collapses;
        for (const Block b : pb)
            if (b.valid()) push_block(b);
        for (const Node n : cx_.arc_node[stay.v]) push_around_node(n);
        return 1;
    }

    int do_arc(HalfArc h, std::string& err) {
        const Node to = cx_.halfarc_to(h);
        last_op_ = str("the collapse of zero arc ", h.arc().v, " (node ", cx_.halfarc_from(h).v, " onto node ", to.v, ")");
        if (m_) {
            bool untouched = false;
            const std::string why = embed_arc_collapse(*m_, *emb_, h, last_successor(cx_, h), st_.shift, dirty_, &untouched,
                                                      {opt_.node_merge, opt_.arc_merge, opt_.cheapest_fan});
            if (!why.empty()) return untouched ? refused(why) : fail(err, why);
        }
        collapse_arc_connectivity(cx_, h);
        ++st_.arc_collapses;
        push_around_node(to);
        return 1;
    }

    /// An embedded operator refused before changing anything: that direction counts as locked (the element
    /// is retried when its neighbourhood changes, and named in the final error if it never goes).
    int refused(const std::string& why) {
        last_refusal_ = str(last_op_, ": ", why);
        ++st_.refused;
        return 0;
    }

    int fail(std::string& err, const std::string& why) {
        err = str(last_op_, " failed: ", why);
        return -1;
    }

    // ---- checks and diagnosis ----------------------------------------------------------------------
    bool check(const std::string& after, CollapseResult& res) {
        ++st_.checks_run;
        TMeshCheckOptions topt;
        topt.degenerate = true;
        topt.require_quantization = true;
        const auto tv = check_tmesh(cx_, topt);
        if (!tv.empty()) {
            res.error = str("after ", after, ": check_tmesh: ", tv.front().rule, ": ", tv.front().detail);
            return false;
        }
        if (m_) {
            const auto ev = check_embedding(*m_, *emb_);
            if (!ev.empty()) {
                res.error = str("after ", after, ": check_embedding: ", ev.front().rule, ": ", ev.front().detail);
                return false;
            }
        }
        return true;
    }

    /// The first remaining zero element, highest dimension first, and why no operator applies to it.
    std::string stuck_reason() const {
        for (std::uint32_t i = 0; i < cx_.n_arcs(); ++i) {
            const Arc a{i};
            if (!cx_.alive(a) || cx_.arc_length[i] != 0) continue;
            std::string w0 = can_collapse_arc(cx_, HalfArc(a, false)), w1 = can_collapse_arc(cx_, HalfArc(a, true));
            if (w0.empty()) w0 = arc_lock(cx_, HalfArc(a, false));
            if (w1.empty()) w1 = arc_lock(cx_, HalfArc(a, true));
            return str("zero arc ", i, " (nodes ", cx_.arc_node[i][0].v, " and ", cx_.arc_node[i][1].v,
                       ") cannot collapse either way: ", w0, "; ", w1);
        }
        for (std::uint32_t i = 0; i < cx_.n_blocks(); ++i) {
            const Block b{i};
            if (!cx_.alive(b)) continue;
            if (!is_zero_block(cx_, b)) continue;
            if (cx_.block_patches[i].size() == 1)
                return str("zero block ", i, " is a cigar block that cannot collapse: ", can_collapse_cigar_block(cx_, b));
            if (cx_.block_patches[i].size() != 2)
                return str("zero block ", i, " has ", cx_.block_patches[i].size(),
                           " halfpatches and cannot be bisected: ",
                           !opt_.bisect                         ? std::string("bisection is off (CollapseOptions::bisect)")
                           : can_bisect_block(cx_, b).empty() ? std::string("its bisection failed")
                                                              : can_bisect_block(cx_, b));
            const Patch p1 = cx_.block_patches[i][0].patch(), p2 = cx_.block_patches[i][1].patch();
            std::string why = can_collapse_pillow_block(cx_, b, p1);
            if (why.empty()) why = block_lock(cx_, p1);
            std::string why2 = can_collapse_pillow_block(cx_, b, p2);
            if (why2.empty()) why2 = block_lock(cx_, p2);
            return str("zero block ", i, " cannot collapse: ", why, "; ", why2);
        }
        for (std::uint32_t i = 0; i < cx_.n_patches(); ++i) {
            const Patch p{i};
            if (!cx_.alive(p) || !is_zero_patch(cx_, p)) continue;
            if (cx_.patch_arcs[i].size() != 2) {
                bool zero_arc = false;
                for (const HalfArc h : cx_.patch_arcs[i]) zero_arc = zero_arc || cx_.arc_length[h.arc().v] == 0;
                if (zero_arc) continue;  // its zero arcs are reported below
                if (!opt_.bisect)
                    return str("zero patch ", i, " has ", cx_.patch_arcs[i].size(),
                               " arcs: a quasi-pillow patch needs patch bisection, which is off (CollapseOptions::bisect)");
                return str("zero patch ", i, " has ", cx_.patch_arcs[i].size(), " arcs and cannot be bisected: ",
                           can_bisect_patch(cx_, p));
            }
            const Arc a0 = cx_.patch_arcs[i][0].arc(), a1 = cx_.patch_arcs[i][1].arc();
            std::string w0 = can_collapse_pillow_patch(cx_, p, a0), w1 = can_collapse_pillow_patch(cx_, p, a1);
            if (w0.empty()) w0 = patch_lock(cx_, p, a0);
            if (w1.empty()) w1 = patch_lock(cx_, p, a1);
            return str("pillow patch ", i, " cannot collapse: ", w0, "; ", w1);
        }
        for (std::uint32_t i = 0; i < cx_.n_patches(); ++i)
            if (cx_.alive(Patch{i}) && is_zero_patch(cx_, Patch{i}))
                return str("zero patch ", i, " remains (", cx_.patch_arcs[i].size(), " arcs)");
        return "zero elements remain";
    }

    Complex& cx_;
    TetMesh* m_;
    Embedding* emb_;
    const CollapseOptions& opt_;
    CollapseStats& st_;
    std::mt19937_64 rng_;
    MinQueue blocks_, patches_, arcs_, quasi_, quasi_blocks_;
    std::map<std::uint32_t, std::vector<std::uint32_t>> failed_blocks_;  ///< block -> signature at its failure
    DirtyVerts dirty_;
    std::string last_op_;
    std::string last_refusal_;  ///< the last embedded refusal (reported when the run stops)
    std::vector<HalfArc> preferred_;  ///< coordinated order: each zero arc's direction (by arc id)
};

}  // namespace

CollapseResult collapse_zeros(Complex& cx, TetMesh* mesh, Embedding* emb, const CollapseOptions& opt,
                              CollapseStats& st, CellMaps* maps) {
    if (mesh && !emb) return {false, "collapse_zeros: a mesh without its embedding"};
    Collapser c(cx, mesh, emb, opt, st);
    CollapseResult res = c.run();
    if (!res.ok) return res;
    CellMaps cm = compact_complex(cx, emb, mesh);
    if (maps) *maps = std::move(cm);
    if (opt.check != CheckMode::off) {
        ++st.checks_run;
        TMeshCheckOptions topt;
        topt.after_collapse = true;
        const auto tv = check_tmesh(cx, topt);
        if (!tv.empty()) return {false, str("after the collapses: check_tmesh: ", tv.front().rule, ": ", tv.front().detail)};
        if (mesh) {
            const auto ev = check_embedding(*mesh, *emb);
            if (!ev.empty())
                return {false, str("after the collapses: check_embedding: ", ev.front().rule, ": ", ev.front().detail)};
        }
    }
    if (opt.relax && mesh) {
        RelaxOptions ro = opt.relax_opt;
        ro.check_every = ro.check_every || opt.check == CheckMode::every;
        ro.derefine = ro.derefine && opt.derefine;
        const RelaxResult rr = relax_geometry(cx, *mesh, *emb, ro, st.relax);
        st.checks_run += st.relax.checks_run;
        if (!rr.ok) return {false, str("the geometry pass: ", rr.error)};
        if (opt.check != CheckMode::off) {
            ++st.checks_run;
            if (const auto ev = check_embedding(*mesh, *emb); !ev.empty())
                return {false, str("after the geometry pass: check_embedding: ", ev.front().rule, ": ", ev.front().detail)};
        }
    }
    return res;
}

}  // namespace hexc::collapse
