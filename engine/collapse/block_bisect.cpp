#include "collapse/block_bisect.hpp"

#include <algorithm>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include "collapse/bisect.hpp"
#include "collapse/frame_detail.hpp"
#include "core/local.hpp"
#include "core/max_flow.hpp"
#include "core/str.hpp"
#include "mesh/ops.hpp"
#include "quantize/block_geometry.hpp"

namespace hexc::collapse {

namespace {

[[nodiscard]] int side_index(int axis, bool neg) { return static_cast<int>(make_dir(axis, neg)); }

/// The block edge along `axis` through the corner with bit mask `bits`.
[[nodiscard]] int edge_index(int axis, int bits) {
    const int lo = axis == 0 ? 1 : 0, hi = axis == 2 ? 1 : 2;
    return block_edge_index(axis, (bits >> lo) & 1, (bits >> hi) & 1);
}

[[nodiscard]] std::int64_t run_length(const Complex& cx, const std::vector<HalfArc>& run) {
    std::int64_t s = 0;
    for (const HalfArc h : run) s += cx.arc_length[h.arc().v];
    return s;
}

/// The axis t whose two sides are b's only non-empty ones, or -1.
int thin_axis(const Complex& cx, Block b) {
    const BlockFrame& f = cx.block_frame[b.v];
    int t = -1;
    for (int ax = 0; ax < 3; ++ax) {
        const bool lo = !f.side_patches[side_index(ax, true)].empty(), hi = !f.side_patches[side_index(ax, false)].empty();
        if (lo != hi) return -1;
        if (lo) {
            if (t >= 0) return -1;
            t = ax;
        }
    }
    return t;
}

/// The frame and integer geometry of b during the bisection (recomputed after every patch cut).
struct BlockView {
    const Complex& cx;
    Block b;
    int t = -1, l = -1, a = -1;
    std::int64_t a0 = 0, l_len = 0;
    BlockNodes bn;

    void refresh() { bn = block_nodes(cx, b); }
    [[nodiscard]] bool known(Node n) const { return bn.find(n) != NONE; }
    [[nodiscard]] const IVec3& pos(Node n) const { return bn.at(n); }
    [[nodiscard]] bool on_rim(Node n) const { return pos(n)[l] == 0 || pos(n)[l] == l_len; }
    /// Range of the node positions of p along axis x.
    [[nodiscard]] std::pair<std::int64_t, std::int64_t> range(Patch p, int x) const {
        std::int64_t lo = INT64_MAX, hi = INT64_MIN;
        for (const HalfArc h : cx.patch_arcs[p.v]) {
            const std::int64_t v = pos(cx.halfarc_from(h))[x];
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        return {lo, hi};
    }
};

template <class T>
bool contains(const std::vector<T>& xs, const T& x) {
    return std::find(xs.begin(), xs.end(), x) != xs.end();
}

/// One step of the line from node n along sign `dir` of axis l inside side `side` of the block: the side
/// arc that continues it, or, when none does, the cut (Alg. 3) of the patch ahead of n at n. Returns ""
/// and the halfarc leaving n, or why not.
std::string line_step(Complex& cx, TetMesh* m, Embedding* emb, BlockView& v, int side, Node n, int dir, ShiftStats& st,
                      DirtyVerts& dirty, BlockBisectResult& res, HalfArc& step) {
    const BlockFrame& f = cx.block_frame[v.b.v];
    const IVec3& pn = v.pos(n);
    for (const HalfArc h : cx.node_halfarcs[n.v]) {
        if (!contains(f.side_arcs[side], h.arc())) continue;
        const Node to = cx.halfarc_to(h);
        if (!v.known(to)) continue;
        const IVec3& pt = v.pos(to);
        if (pt[v.a] == v.a0 && (pt[v.l] - pn[v.l]) * dir > 0) {
            step = h;
            return "";
        }
    }
    // the patch of the side whose interior the line enters at n
    std::vector<Patch> side_patches = f.side_patches[side];
    std::sort(side_patches.begin(), side_patches.end());
    for (const Patch p : side_patches) {
        const auto [amin, amax] = v.range(p, v.a);
        const auto [lmin, lmax] = v.range(p, v.l);
        if (!(amin < v.a0 && v.a0 < amax) || (dir > 0 ? lmin : lmax) != pn[v.l]) continue;
        for (int k = 0; k < 4; ++k) {
            const std::vector<HalfArc> s = cx.patch_side(p, k);
            std::int32_t d = 0;
            for (std::size_t i = 0; i + 1 < s.size(); ++i) {
                d += cx.arc_length[s[i].arc().v];
                if (cx.halfarc_to(s[i]) != n) continue;
                BisectResult out;
                const std::string why = cut_patch(cx, m, emb, p, k, d, st, dirty, &out);
                if (!why.empty()) return str("extending the T-junction at node ", n.v, " across patch ", p.v, ": ", why);
                ++res.cuts;
                res.cut_patches.push_back(p);
                res.cut_patches.push_back(out.new_patch);
                v.refresh();
                if (!v.bn.inconsistency.empty()) return str("after a cut: ", v.bn.inconsistency);
                step = HalfArc(out.new_arc, cx.arc_node[out.new_arc.v][0] != n);
                return "";
            }
        }
        return str("node ", n.v, " is not inside a side of patch ", p.v);
    }
    return str("no patch of side ", side, " of block ", v.b.v, " continues the line at node ", n.v);
}

/// Walks the line from n along `dir` through side `side` to the block's rim (at least one step when
/// `leave` is set, for a start on the rim). Appends the halfarcs in walking order; `end` is the rim node.
std::string walk_line(Complex& cx, TetMesh* m, Embedding* emb, BlockView& v, int side, Node n, int dir, bool leave,
                      ShiftStats& st, DirtyVerts& dirty, BlockBisectResult& res, std::vector<HalfArc>& line,
                      Node& end) {
    const std::size_t bound = 4 * cx.n_arcs() + 16;  // every step moves along l by at least 1
    for (std::size_t i = 0; i < bound; ++i) {
        if ((!leave || i > 0) && v.on_rim(n)) {
            end = n;
            return "";
        }
        HalfArc h;
        const std::string why = line_step(cx, m, emb, v, side, n, dir, st, dirty, res, h);
        if (!why.empty()) return why;
        line.push_back(h);
        n = cx.halfarc_to(h);
    }
    return str("the line through side ", side, " of block ", v.b.v, " does not reach the rim");
}

/// `line` walked against +l, as halfarcs in +l order.
std::vector<HalfArc> reversed_line(std::vector<HalfArc> line) {
    std::reverse(line.begin(), line.end());
    for (HalfArc& h : line) h = h.opp();
    return line;
}

// ---- the embedding: pulling the new patch off the block boundary -------------------------------------

/// Labels b's tets: `left` (they stay in b) or not (the new block), so that the faces between the two
/// parts form a disk bounded by the cycle's edges that touches b's boundary nowhere else. Pre: the
/// boundary half P_<- (the faces of b's patches marked in left_patch) is a disk bounded by the cycle.
class Carver {
public:
    /// cycle_arc marks the cycle's arcs (by id); axis is the cut axis a of b's chart.
    Carver(TetMesh& m, Embedding& emb, Block b, const std::vector<std::uint8_t>& left_patch,
           const std::vector<std::uint8_t>& cycle_arc, int axis, ShiftStats& st, DirtyVerts& dirty)
        : m_(m), emb_(emb), b_(b), left_patch_(left_patch), cycle_arc_(cycle_arc), axis_(axis), st_(st), dirty_(dirty) {}

    std::string run(std::vector<Tet>& left_tets) {
        std::vector<Tet> tets;
        emb_.block_tets(m_, b_, tets);
        classify(tets);
        if (const std::string w = split_boundary_chords(tets); !w.empty()) return w;
        emb_.block_tets(m_, b_, tets);
        classify(tets);
        // only the edges no cut can pass (a vertex of each half at its ends, or a chord between two cycle
        // vertices): the cut needs no more, and every split here is refinement the collapses pay for
        if (const std::string w = split_crossing_edges(tets, false); !w.empty()) return w;
        emb_.block_tets(m_, b_, tets);
        // first the discrete minimal surface (the smallest-area cut between the tets that must stay and
        // those that must go), checked; it is not always a disk, hence the collar and the sweep after it
        std::string cut = cut_rounds(tets);
        if (cut.empty()) return found(handles_tied_ ? "minimal cut, handles tied" : "minimal cut", tets, left_tets);
        reset();
        // the collar and the sweep need every tet to have an interior vertex
        emb_.block_tets(m_, b_, tets);
        classify(tets);
        if (const std::string w = split_crossing_edges(tets, true); !w.empty()) return w;
        emb_.block_tets(m_, b_, tets);
        // then the collar of the left half: every tet touching it off the cycle
        for (const Tet t : tets)
            if (bad(t)) move(t);
        fill_pockets(tets);
        const std::string collar = repair(tets);
        if (collar.empty()) {
            // the collar's frontier hugs the whole boundary half: shelling steps (each keeps it a disk)
            // move it toward the cycle's plane, so the new patch, which the strategy collapses next, is small
            a0_ = cycle_coordinate(tets);
            const auto keep = std::make_tuple(left_, lcount_v_, lcount_e_);
            sweep_toward_cycle(tets);
            if (!check_surface(tets).empty()) std::tie(left_, lcount_v_, lcount_e_) = keep;
            method_ = "collar";
            left_tets.clear();
            for (const Tet t : tets)
                if (in_left(t)) left_tets.push_back(t);
            return "";
        }
        // else the sweep of PATCHSHIFTs from the boundary half
        reset();
        a0_ = cycle_coordinate(tets);
        // candidates: the tets that must move, and those on the left of the cycle's plane, swept in order
        // of their parametric coordinate along a (a plane sweep: its fronts are mostly shelling steps)
        std::vector<Tet> pending;
        for (const Tet t : tets)
            if (candidate(t)) pending.push_back(t);
        constexpr std::size_t kMaxSplits = 64;
        std::size_t splits = 0;
        while (true) {
            shell(pending);
            std::erase_if(pending, [&](Tet t) { return in_left(t) || !m_.alive(t) || emb_.block_of(t) != b_; });
            if (std::none_of(pending.begin(), pending.end(), [&](Tet t) { return bad(t); })) break;
            if (++splits > kMaxSplits)
                return str("the new patch could not be pulled off the boundary of block ", b_.v, " (", pending.size(),
                           " tets stuck after ", splits - 1, " refinements; the minimal cut: ", cut, "; the collar: ",
                           collar, ")");
            // every pending tet blocks: refine one that must move, those touching the moving surface first
            std::vector<Tet> order;
            for (const Tet t : pending)
                if (bad(t) && surface_faces(t) > 0) order.push_back(t);
            for (const Tet t : pending)
                if (bad(t) && surface_faces(t) == 0) order.push_back(t);
            std::string why;
            bool refined = false;
            for (const Tet t : order)
                if ((refined = refine(t, pending, why))) break;
            if (!refined)
                return str("refining a stuck tet of block ", b_.v, " failed (after ", splits - 1, " refinements): ", why,
                           "; the minimal cut: ", cut, "; the collar: ", collar);
        }
        emb_.block_tets(m_, b_, tets);
        left_tets.clear();
        for (const Tet t : tets)
            if (in_left(t)) left_tets.push_back(t);
        if (left_tets.empty() || left_tets.size() == tets.size())
            return str("block ", b_.v, ": the new patch would leave one part empty");
        method_ = "sweep";
        return "";
    }

    /// The minimal cut, checked, with repairs: where the surface is not a disk at an edge or vertex, the
    /// tets there that nothing forces are tied to one side and the cut is made again; where it has a
    /// handle, the tets along one of the handle's loops are (tie_handle); when ties cannot help, the
    /// edges from the element (or the loops) to the boundary vertices that force its tets are split (the
    /// tets at it no longer reach them), a few rounds. Returns "" with left_ the cut, or the last verdict.
    std::string cut_rounds(std::vector<Tet>& tets) {
        graph_.built = false;
        ties_.clear();
        vert_tries_.clear();
        edge_tries_.clear();
        handle_tries_ = 0;
        handle_loops_.clear();
        std::string cut = "no cut";
        int refinements = 0;
        for (int round = 0; round < 32; ++round) {
            cut = minimal_cut(tets);
            if (cut.empty()) cut = check_surface(tets);
            if (cut.empty()) return "";
            const bool handle = !bad_edge_.valid() && !bad_vert_.valid();
            if (handle) {
                // a disk everywhere locally but with handles: tie one off and cut again; when no ties
                // help (the tets at the loops are forced, or the cut finds the handle again next to the
                // ties), refine around the handle's loops so that fewer tets there reach the boundary
                if (tie_handle(tets)) {
                    ++handles_tied_;
                    continue;
                }
                if (handle_loops_.empty()) return cut;
            } else if (tie_around()) {
                continue;
            }
            if (++refinements > kMaxRefinements) return cut;
            reset();
            ties_.clear();  // by tet id, and the splits renumber tets
            vert_tries_.clear();
            edge_tries_.clear();
            handle_tries_ = 0;
            if (!(handle ? split_loop_spokes() : split_spokes()).empty()) return cut;
            handle_loops_.clear();
            // spokes are interior: their midpoints are interior, the classes and crossing edges stand
            emb_.block_tets(m_, b_, tets);
            graph_.built = false;
        }
        return cut;
    }

    /// Success: left_tets = the left part, the method noted.
    std::string found(const char* method, const std::vector<Tet>& tets, std::vector<Tet>& left_tets) {
        method_ = method;
        left_tets.clear();
        for (const Tet t : tets)
            if (in_left(t)) left_tets.push_back(t);
        return "";
    }

    /// After a successful run: how the new patch was found ("minimal cut", "minimal cut, handles tied",
    /// "collar" or "sweep").
    [[nodiscard]] const char* method() const { return method_; }

private:
    static constexpr std::uint8_t kLeft = 1, kRight = 2, kBoth = 3;

    /// Gives stuck tet t of the right part an interior vertex: a 1:4 split at its centroid, else a split of
    /// its longest interior edge, else of an interior face, away from the left part (whose labels are by
    /// tet id, so none of its tets may change). Updates `pending`; false (with why) when nothing could split.
    bool refine(Tet t, std::vector<Tet>& pending, std::string& why) {
        const SplitTetResult r = split_tet(m_, t, Eigen::Vector4d(0.25, 0.25, 0.25, 0.25));
        if (r.ok()) {
            ++st_.tet_splits;
            dirty_.push_back(r.v);
            std::erase(pending, t);
            for (const Tet c : r.tets)
                if (candidate(c)) pending.push_back(c);
            return true;
        }
        why = to_string(r.why);
        std::array<std::pair<double, Edge>, 6> edges;
        for (int k = 0; k < 6; ++k) {
            const Edge e = m_.edge(t, k);
            edges[k] = {-(m_.pos(m_.edge_v(e, 0)) - m_.pos(m_.edge_v(e, 1))).squaredNorm(), e};
        }
        std::sort(edges.begin(), edges.end());
        for (const auto& [len, e] : edges) {
            if (emb_.on_patch(e) || on_right_boundary(e)) continue;
            const SplitEdgeResult re = split_edge(m_, e, 0.5);
            if (!re.ok()) continue;
            ++st_.edge_splits;
            dirty_.push_back(re.v);
            refill(pending);
            return true;
        }
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(t, lf);
            const HalfFace o = m_.opp(h);
            if (emb_.patch_of(h).valid() || !o.valid() || in_left(tet_of(o))) continue;
            const SplitFaceResult rf = split_face(m_, h, Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3));
            if (!rf.ok()) continue;
            ++st_.face_splits;
            dirty_.push_back(rf.v);
            refill(pending);
            return true;
        }
        return false;
    }

    /// pending = every tet of the right part that must still move (after a split that renumbered tets).
    void refill(std::vector<Tet>& pending) {
        std::vector<Tet> tets;
        emb_.block_tets(m_, b_, tets);
        pending.clear();
        for (const Tet t : tets)
            if (!in_left(t) && candidate(t)) pending.push_back(t);
    }

    /// The tets of b at the element check_surface found not manifold (bad_edge_'s ring in cyclic order, or
    /// bad_vert_'s star).
    [[nodiscard]] std::vector<Tet> tets_at_bad() const {
        std::vector<Tet> around;
        if (bad_edge_.valid()) {
            std::vector<RingTet> ring;
            m_.edge_ring(bad_edge_, ring);
            for (const RingTet& r : ring) around.push_back(r.t);
        } else {
            m_.vert_star(bad_vert_, around);
        }
        std::erase_if(around, [&](Tet t) { return emb_.block_of(t) != b_; });
        return around;
    }

    /// Checks the surface; at a non-manifold edge or vertex, the tets of the right part around it that
    /// touch nothing of the right half join the left part, else (none can) those of the left part that
    /// touch nothing of the left half leave it; a few rounds. Returns check_surface's last verdict.
    std::string repair(const std::vector<Tet>& tets) {
        std::string why = check_surface(tets);
        for (int round = 0; round < 16 && !why.empty() && (bad_edge_.valid() || bad_vert_.valid()); ++round) {
            const std::vector<Tet> around = tets_at_bad();
            bool moved = false;
            for (const Tet t : around)
                if (!in_left(t) && !touches_right(t)) {
                    move(t);
                    moved = true;
                }
            if (!moved)
                for (const Tet t : around)
                    if (in_left(t) && !bad(t)) {
                        unmove(t);
                        moved = true;
                    }
            if (!moved) break;
            why = check_surface(tets);
        }
        return why;
    }

    /// The side a tet is forced to (kLeft: it touches the left half off the cycle, kRight: the right
    /// half), else its tie, else 0.
    [[nodiscard]] std::uint8_t forced(Tet t) const {
        if (bad(t)) return kLeft;
        if (touches_right(t)) return kRight;
        const auto it = ties_.find(t.v);
        return it == ties_.end() ? 0 : it->second;
    }

    /// Ties the free tets at the non-manifold element check_surface found (bad_edge_ or bad_vert_) to one
    /// side, so that the next cut passes it once: at an edge, when the tets forced to one side form one
    /// run around it, every other tet goes to the other side; at a vertex, the free tets go to the side
    /// most of the forced ones are on (the left one if none is forced). Returns whether a tie was added.
    bool tie_around() {
        const std::vector<Tet> around = tets_at_bad();
        std::uint8_t side = 0;
        if (bad_edge_.valid()) {
            // runs of forced tets around the edge, free ones skipped (a ring is cyclic)
            const auto runs_of = [&](std::uint8_t c) {
                std::vector<std::uint8_t> seq;
                for (const Tet t : around)
                    if (const std::uint8_t f = forced(t); f != 0) seq.push_back(f);
                int runs = 0;
                for (std::size_t k = 0; k < seq.size(); ++k)
                    runs += seq[k] == c && seq[(k + seq.size() - 1) % seq.size()] != c;
                if (runs == 0 && !seq.empty() && seq.front() == c) runs = 1;  // all of one class
                return runs;
            };
            // the free tets join a side no tet is forced to, else the side opposite a single run
            const int rl = runs_of(kLeft), rr = runs_of(kRight);
            if (rr == 0) side = kLeft;
            else if (rl == 0) side = kRight;
            else if (rr == 1) side = kLeft;
            else if (rl == 1) side = kRight;
            else return false;
        } else {
            // first the side most forced tets are on, then the other one, then give up (refine)
            const int tries = ++vert_tries_[bad_vert_.v];
            if (tries > 2) return false;
            int nl = 0, nr = 0;
            for (const Tet t : around) {
                nl += bad(t);
                nr += touches_right(t);
            }
            side = (nr > nl) == (tries == 1) ? kRight : kLeft;
            bool added = false;
            for (const Tet t : around)
                if (!bad(t) && !touches_right(t)) {
                    ties_[t.v] = side;
                    added = true;
                }
            return added;
        }
        if (++edge_tries_[bad_edge_.v] > 2) return false;
        bool added = false;
        for (const Tet t : around)
            if (forced(t) == 0) {
                ties_[t.v] = side;
                added = true;
            }
        return added;
    }

    /// The faces between the left part and the rest (inside b), each as the halfface of its left tet.
    [[nodiscard]] std::vector<HalfFace> frontier(const std::vector<Tet>& tets) const {
        std::vector<HalfFace> faces;
        for (const Tet t : tets) {
            if (!in_left(t)) continue;
            for (int lf = 0; lf < 4; ++lf) {
                const HalfFace h = hf(t, lf);
                if (emb_.patch_of(h).valid()) continue;
                if (!in_left(tet_of(m_.opp(h)))) faces.push_back(h);
            }
        }
        return faces;
    }

    /// V - E + F of a set of faces.
    [[nodiscard]] long euler(const std::vector<HalfFace>& faces) const {
        std::unordered_set<std::uint32_t> vs, es;
        for (const HalfFace h : faces) {
            const Tet t = tet_of(h);
            const int lf = lf_of(h);
            for (const std::uint8_t le : local::face_edge[lf]) es.insert(m_.edge(t, le).v);
            for (const std::uint8_t lv : local::face_vert[lf]) vs.insert(m_.vert(t, lv).v);
        }
        return static_cast<long>(vs.size()) - static_cast<long>(es.size()) + static_cast<long>(faces.size());
    }

    /// Edge loops on the frontier (a surface, every edge in at most two faces, with boundary the cycle)
    /// that generate its first homology: 2g for genus g. Tree-cotree (Eppstein): a breadth-first tree T
    /// of the surface's edge graph from a root (off the cycle where it can be), a spanning tree of the
    /// dual graph with the boundary capped by one extra face, over the edges not in T; each edge in
    /// neither closes one loop through T. Tried from up to kRoots roots; the root whose shortest loop is
    /// shortest wins (over all roots this would find the shortest non-separating loop, Erickson and
    /// Har-Peled; a sample of roots is a heuristic): a short loop is a tube's waist, which few tets plug.
    /// Shortest first; empty when the surface is not one piece.
    [[nodiscard]] std::vector<std::vector<Edge>> handle_loops(const std::vector<HalfFace>& faces) const {
        std::vector<Edge> edges;                                   // surface edges, first-seen order
        std::vector<std::array<std::uint32_t, 2>> ends, eface;     // vertex indices; faces (nf: the cap)
        std::vector<std::uint8_t> cyc;
        std::unordered_map<std::uint32_t, std::uint32_t> eidx, vidx;  // edge / vert id -> index
        const auto nf = static_cast<std::uint32_t>(faces.size());
        for (std::uint32_t i = 0; i < nf; ++i) {
            const Tet t = tet_of(faces[i]);
            for (const std::uint8_t le : local::face_edge[lf_of(faces[i])]) {
                const Edge e = m_.edge(t, le);
                const auto [it, fresh] = eidx.emplace(e.v, static_cast<std::uint32_t>(edges.size()));
                if (!fresh) {
                    eface[it->second][1] = i;
                    continue;
                }
                std::array<std::uint32_t, 2> en{};
                for (int k = 0; k < 2; ++k)
                    en[k] = vidx.emplace(m_.edge_v(e, k).v, static_cast<std::uint32_t>(vidx.size())).first->second;
                const Arc a = emb_.arc_of(e);
                edges.push_back(e);
                ends.push_back(en);
                eface.push_back({i, nf});
                cyc.push_back(a.valid() && cycle_arc_[a.v] != 0);
            }
        }
        const auto nv = static_cast<std::uint32_t>(vidx.size());
        std::vector<std::vector<std::uint32_t>> adj(nv);  // incident edge indices
        for (std::uint32_t i = 0; i < edges.size(); ++i)
            for (const std::uint32_t x : ends[i]) adj[x].push_back(i);
        std::vector<std::uint32_t> root;
        const auto find = [&](std::uint32_t i) {
            while (root[i] != i) i = root[i] = root[root[i]];
            return i;
        };
        std::vector<std::vector<Edge>> best;
        std::size_t best_len = SIZE_MAX;
        constexpr std::uint32_t kRoots = 16;
        const std::uint32_t stride = std::max<std::uint32_t>(1, nv / kRoots);
        std::vector<std::uint32_t> pedge(nv), depth(nv);
        std::vector<std::uint8_t> in_tree(edges.size());
        for (std::uint32_t r = 0; r < nv; r += stride) {
            // the breadth-first tree: off the cycle first, then across cycle edges to what is left
            std::fill(pedge.begin(), pedge.end(), UINT32_MAX);
            std::fill(in_tree.begin(), in_tree.end(), 0);
            std::vector<std::uint32_t> order{r};
            depth[r] = 0;
            pedge[r] = UINT32_MAX - 1;
            for (const bool allow_cycle : {false, true})
                for (std::size_t q = 0; q < order.size(); ++q)
                    for (const std::uint32_t e : adj[order[q]]) {
                        if (cyc[e] && !allow_cycle) continue;
                        const std::uint32_t y = ends[e][0] == order[q] ? ends[e][1] : ends[e][0];
                        if (pedge[y] != UINT32_MAX) continue;
                        pedge[y] = e;
                        depth[y] = depth[order[q]] + 1;
                        in_tree[e] = 1;
                        order.push_back(y);
                    }
            if (order.size() != nv) return {};  // not one piece
            root.resize(nf + 1);
            for (std::uint32_t i = 0; i <= nf; ++i) root[i] = i;
            std::vector<std::vector<Edge>> loops;
            for (std::uint32_t i = 0; i < edges.size(); ++i) {
                if (in_tree[i]) continue;
                const std::uint32_t f0 = find(eface[i][0]), f1 = find(eface[i][1]);
                if (f0 != f1) {
                    root[f0] = f1;
                    continue;
                }
                std::uint32_t x = ends[i][0], y = ends[i][1];
                std::vector<Edge> loop{edges[i]};
                while (x != y) {
                    if (depth[x] < depth[y]) std::swap(x, y);
                    const std::uint32_t e = pedge[x];
                    loop.push_back(edges[e]);
                    x = ends[e][0] == x ? ends[e][1] : ends[e][0];
                }
                loops.push_back(std::move(loop));
            }
            std::stable_sort(loops.begin(), loops.end(), [](const auto& u, const auto& w) { return u.size() < w.size(); });
            if (!loops.empty() && loops.front().size() < best_len) {
                best_len = loops.front().size();
                best = std::move(loops);
            }
        }
        return best;
    }

    /// The surface of the last cut has handles (each local check passed, the Euler characteristic is
    /// below a disk's): a handle is a tube of one part through the other, and one of its loops bounds a
    /// disk in one part (a closed surface of positive genus in a ball is compressible). For each loop of
    /// handle_loops and each part, the free tets of that part around the loop's edges are tied to the
    /// other part — the tube is plugged, or the surface pushed across the loop — and the cut is made
    /// again; the first ties that raise the Euler characteristic stay (the cut they give is the next
    /// round's). Returns whether ties were added; left_ is the last cut's either way.
    bool tie_handle(const std::vector<Tet>& tets) {
        const std::vector<HalfFace> faces = frontier(tets);
        const long chi = euler(faces);
        handle_loops_.clear();
        if (chi >= 1) return false;
        handle_loops_ = handle_loops(faces);
        const std::vector<std::vector<Edge>>& loops = handle_loops_;
        if (++handle_tries_ > kMaxHandleRounds) return false;
        const auto keep_ties = ties_;
        constexpr std::size_t kMaxLoops = 8;
        std::vector<RingTet> ring;
        std::vector<Tet> around, star_tets;
        // the thin plugs at every loop first: they change the surface least
        for (const bool star : {false, true})
            for (std::size_t k = 0; k < std::min(loops.size(), kMaxLoops); ++k)
            for (const bool left : {false, true}) {
                // the tets at the loop's edges, else (a thicker plug) at its vertices
                around.clear();
                for (const Edge e : loops[k]) {
                    const Arc a = emb_.arc_of(e);
                    if (a.valid() && cycle_arc_[a.v]) continue;
                    if (star) {
                        for (int i = 0; i < 2; ++i) {
                            if (cls_v(m_.edge_v(e, i)) != 0) continue;
                            m_.vert_star(m_.edge_v(e, i), star_tets);
                            around.insert(around.end(), star_tets.begin(), star_tets.end());
                        }
                    } else {
                        m_.edge_ring(e, ring);
                        for (const RingTet& r : ring) around.push_back(r.t);
                    }
                }
                bool added = false;
                for (const Tet t : around)
                    if (emb_.block_of(t) == b_ && in_left(t) == left && forced(t) == 0) {
                        ties_[t.v] = left ? kRight : kLeft;
                        added = true;
                    }
                if (!added) continue;
                // the labels of the cut that had the loop (in_left above) stay until the trial cut
                const auto keep_left = std::make_tuple(left_, lcount_v_, lcount_e_);
                if (minimal_cut(tets).empty() && euler(frontier(tets)) > chi) return true;
                std::tie(left_, lcount_v_, lcount_e_) = keep_left;
                ties_ = keep_ties;
            }
        // nothing helped: the last cut (left_) as it was
        return false;
    }

    /// Splits the interior edges from the non-manifold element check_surface found (bad_edge_ or
    /// bad_vert_) to the boundary vertices off the cycle that its tets touch: afterwards the tets at the
    /// element no longer reach those vertices, so the cut may pass it once. Returns "" or why not.
    std::string split_spokes() {
        const std::vector<Vert> at = bad_edge_.valid() ? std::vector<Vert>{m_.edge_v(bad_edge_, 0), m_.edge_v(bad_edge_, 1)}
                                                       : std::vector<Vert>{bad_vert_};
        std::vector<Edge> spokes;
        for (const Tet t : tets_at_bad()) {
            for (int k = 0; k < 6; ++k) {
                const Edge e = m_.edge(t, k);
                const Vert v0 = m_.edge_v(e, 0), v1 = m_.edge_v(e, 1);
                const bool from0 = contains(at, v0), from1 = contains(at, v1);
                // a spoke on the boundary would only move the vertex that forces the tets closer
                if (from0 == from1 || emb_.on_patch(e)) continue;
                const std::uint8_t c = cls_v(from0 ? v1 : v0);
                if (c == kLeft || c == kRight) spokes.push_back(e);
            }
        }
        if (spokes.empty()) return "nothing to split";
        return detail::split_edges_at_middle(m_, std::move(spokes), st_, dirty_, str("a spoke in block ", b_.v));
    }

    /// After tie_handle found no ties that help: splits the interior edges from the vertices of the
    /// handle's loops to the boundary vertices off the cycle that the tets around the loops' edges touch
    /// (split_spokes for a loop): those tets are forced to one side by a vertex of the boundary, and
    /// afterwards the tets at the loop reach no boundary vertex, so ties can plug the handle there.
    std::string split_loop_spokes() {
        std::unordered_set<std::uint32_t> at;
        for (const auto& loop : handle_loops_)
            for (const Edge e : loop)
                for (int k = 0; k < 2; ++k) at.insert(m_.edge_v(e, k).v);
        std::vector<Edge> spokes;
        std::vector<RingTet> ring;
        for (const auto& loop : handle_loops_)
            for (const Edge e : loop) {
                m_.edge_ring(e, ring);
                for (const RingTet& r : ring) {
                    if (emb_.block_of(r.t) != b_) continue;
                    for (int k = 0; k < 6; ++k) {
                        const Edge s = m_.edge(r.t, k);
                        const Vert v0 = m_.edge_v(s, 0), v1 = m_.edge_v(s, 1);
                        const bool from0 = at.contains(v0.v), from1 = at.contains(v1.v);
                        if (from0 == from1 || emb_.on_patch(s)) continue;
                        const std::uint8_t c = cls_v(from0 ? v1 : v0);
                        if (c == kLeft || c == kRight) spokes.push_back(s);
                    }
                }
            }
        if (spokes.empty()) return "nothing to split";
        return detail::split_edges_at_middle(m_, std::move(spokes), st_, dirty_, str("a spoke of a handle in block ", b_.v));
    }

    /// Returns "" when the faces between the left part and the rest form a disk bounded by the cycle that
    /// meets b's boundary nowhere else, and both parts are connected; else what is wrong.
    [[nodiscard]] std::string check_surface(const std::vector<Tet>& tets) {
        bad_edge_ = Edge{};
        bad_vert_ = Vert{};
        std::vector<HalfFace> faces;
        std::size_t n_left = 0;
        for (const Tet t : tets) {
            if (!in_left(t)) continue;
            ++n_left;
            for (int lf = 0; lf < 4; ++lf) {
                const HalfFace h = hf(t, lf);
                if (const Patch p = emb_.patch_of(h); p.valid()) {
                    if (!left_patch_[p.v]) return "a tet of the left part has a face on the right half";
                    continue;
                }
                if (!in_left(tet_of(m_.opp(h)))) faces.push_back(h);
            }
        }
        if (n_left == 0 || n_left == tets.size()) return "one part is empty";
        std::unordered_map<std::uint32_t, int> edge_faces;
        std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> vert_faces;
        for (std::uint32_t i = 0; i < faces.size(); ++i) {
            const Tet t = tet_of(faces[i]);
            const int lf = lf_of(faces[i]);
            for (const std::uint8_t le : local::face_edge[lf]) ++edge_faces[m_.edge(t, le).v];
            for (const std::uint8_t lv : local::face_vert[lf]) vert_faces[m_.vert(t, lv).v].push_back(i);
        }
        std::size_t rim = 0;
        for (const auto& [e, n] : edge_faces) {
            const Edge edge{e};
            const Arc a = emb_.arc_of(edge);
            const bool on_cycle = a.valid() && cycle_arc_[a.v];
            if (on_cycle ? n != 1 : n != 2) {
                bad_edge_ = edge;
                return str("edge ", e, " has ", n, " faces of the surface");
            }
            if (!on_cycle && emb_.on_patch(edge)) return str("the surface meets the boundary at edge ", e);
            rim += on_cycle;
        }
        std::size_t cycle_edges = 0;
        for (const auto& [e, c] : ecls_) cycle_edges += c == kBoth;
        if (rim != cycle_edges) return "the surface does not span the whole cycle";
        // one fan of faces at every vertex, and the Euler characteristic of a disk
        for (const auto& [v, fs] : vert_faces) {
            if (emb_.on_patch(Vert{v}) && cls_v(Vert{v}) != kBoth) return str("the surface meets the boundary at vertex ", v);
            // faces at v connected through their edges at v
            std::vector<std::uint32_t> seen{fs.front()}, todo{fs.front()};
            while (!todo.empty()) {
                const std::uint32_t i = todo.back();
                todo.pop_back();
                for (const std::uint32_t j : fs) {
                    if (std::find(seen.begin(), seen.end(), j) != seen.end()) continue;
                    if (shared_edges_at(faces[i], faces[j], Vert{v})) {
                        seen.push_back(j);
                        todo.push_back(j);
                    }
                }
            }
            if (seen.size() != fs.size()) {
                bad_vert_ = Vert{v};
                return str("the surface is pinched at vertex ", v);
            }
        }
        const long chi = static_cast<long>(vert_faces.size()) - static_cast<long>(edge_faces.size()) +
                         static_cast<long>(faces.size());
        if (chi != 1) return str("the surface has Euler characteristic ", chi);
        // χ = 1 also holds for a disk with a handle plus a sphere: the faces must be one piece
        std::vector<std::uint32_t> root(faces.size());
        for (std::uint32_t i = 0; i < root.size(); ++i) root[i] = i;
        const auto find = [&](std::uint32_t i) {
            while (root[i] != i) i = root[i] = root[root[i]];
            return i;
        };
        std::unordered_map<std::uint32_t, std::uint32_t> first_face;
        for (std::uint32_t i = 0; i < faces.size(); ++i)
            for (const std::uint8_t le : local::face_edge[lf_of(faces[i])]) {
                const auto [it, fresh] = first_face.emplace(m_.edge(tet_of(faces[i]), le).v, i);
                if (!fresh) root[find(i)] = find(it->second);
            }
        for (std::uint32_t i = 1; i < root.size(); ++i)
            if (find(i) != find(0)) return "the surface is not connected";
        for (const bool left : {true, false})
            if (!part_connected(tets, left)) return str("the ", left ? "left" : "right", " part is not connected");
        return "";
    }

    /// Whether the tets of one part (left or right) are connected through faces inside it.
    [[nodiscard]] bool part_connected(const std::vector<Tet>& tets, bool left) const {
        std::vector<Tet> seed;
        std::size_t n = 0;
        for (const Tet t : tets)
            if (in_left(t) == left) {
                ++n;
                if (seed.empty()) seed.push_back(t);
            }
        return flood(seed, [&](Tet o) { return in_left(o) == left; }).size() == n;
    }

    /// The tets reached from `seeds` through faces of b that are on no patch, entering only tets where
    /// enter(t) holds (the seeds included, whatever enter says).
    template <class Enter>
    [[nodiscard]] std::unordered_set<std::uint32_t> flood(std::vector<Tet> todo, Enter enter) const {
        std::unordered_set<std::uint32_t> seen;
        for (const Tet t : todo) seen.insert(t.v);
        while (!todo.empty()) {
            const Tet t = todo.back();
            todo.pop_back();
            for (int lf = 0; lf < 4; ++lf) {
                const HalfFace h = hf(t, lf);
                if (emb_.patch_of(h).valid()) continue;
                const Tet o = tet_of(m_.opp(h));
                if (enter(o) && seen.insert(o.v).second) todo.push_back(o);
            }
        }
        return seen;
    }

    /// The left part as the source side of a minimum cut over b's tets: nodes are tets, each interior
    /// face an arc both ways weighted by its parametric area (b's chart), the tets that touch the left
    /// half off the cycle tied to the source and those touching the right half to the sink. After the
    /// refinement no tet is both, so a finite cut exists; its faces span the cycle (every boundary
    /// element off it has all its tets on one side) but need not form a disk: the caller checks.
    /// Returns "" and sets left_, or says why no cut was made.
    std::string minimal_cut(const std::vector<Tet>& tets) {
        if (!graph_.built) build_cut_graph(tets);
        if (!graph_.why.empty()) return graph_.why;
        const auto n = static_cast<std::uint32_t>(tets.size());
        const std::uint32_t s = n, t = n + 1;
        MaxFlow flow(n + 2);
        for (const auto& [a, b, c] : graph_.arcs) flow.add_edge(a, b, c, c);
        for (std::uint32_t i = 0; i < n; ++i) {
            std::uint8_t side = graph_.side[i];
            if (side == 0)
                if (const auto it = ties_.find(tets[i].v); it != ties_.end()) side = it->second;
            if (side == kLeft) flow.add_edge(s, i, graph_.inf, 0);
            if (side == kRight) flow.add_edge(i, t, graph_.inf, 0);
        }
        flow.run(s, t);
        reset();
        for (std::uint32_t i = 0; i < n; ++i)
            if (flow.source_side(i)) move(tets[i]);
        return "";
    }

    /// minimal_cut's graph without the ties (they change between cuts, the tets only with a refinement):
    /// face arcs with capacities, each tet's forced side.
    void build_cut_graph(const std::vector<Tet>& tets) {
        graph_ = {};
        graph_.built = true;
        std::unordered_map<std::uint32_t, std::uint32_t> node;
        for (std::uint32_t i = 0; i < tets.size(); ++i) node.emplace(tets[i].v, i);
        const auto n = static_cast<std::uint32_t>(tets.size());
        // face areas, scaled to integers: the largest face is 2^30, none below 1
        std::vector<std::tuple<std::uint32_t, std::uint32_t, double>> faces;
        double max_area = 0;
        for (std::uint32_t i = 0; i < n; ++i)
            for (int lf = 0; lf < 4; ++lf) {
                const HalfFace h = hf(tets[i], lf);
                if (emb_.patch_of(h).valid()) continue;
                const auto it = node.find(tet_of(m_.opp(h)).v);
                if (it == node.end() || it->second < i) continue;  // each interior face once
                const Vec3* uvw = &m_.tet_uvw[4 * tets[i].v];
                const auto& fv = local::face_vert[lf];
                const double area = 0.5 * (uvw[fv[1]] - uvw[fv[0]]).cross(uvw[fv[2]] - uvw[fv[0]]).norm();
                faces.emplace_back(i, it->second, area);
                max_area = std::max(max_area, area);
            }
        if (max_area <= 0) {
            graph_.why = "every face of the block has zero parametric area";
            return;
        }
        std::int64_t finite = 0;
        for (const auto& [a, b, area] : faces) {
            const auto c = 1 + static_cast<std::int64_t>(area / max_area * 1073741824.0);
            graph_.arcs.emplace_back(a, b, c);
            finite += c;
        }
        graph_.inf = finite + 1;
        graph_.side.resize(n);
        for (std::uint32_t i = 0; i < n; ++i) {
            const bool src = bad(tets[i]), snk = touches_right(tets[i]);
            if (src && snk) {
                graph_.why = str("tet ", tets[i].v, " touches both halves of the boundary");
                return;
            }
            graph_.side[i] = src ? kLeft : snk ? kRight : 0;
        }
    }

    /// Moves tets of the right part on the left of the cycle's plane into the left part, by shelling steps
    /// only, in order of their coordinate along a, until none can move. No refinement.
    void sweep_toward_cycle(const std::vector<Tet>& tets) {
        std::vector<Tet> cand;
        for (const Tet t : tets)
            if (!in_left(t) && centroid_a(t) < a0_) cand.push_back(t);
        shell(cand);
    }

    /// Shelling steps over `cand` (tets of the right part), smallest coordinate along a first: a tet moves
    /// when can_move holds; a move can only enable its face neighbours (their contact with the moving
    /// surface grows; the vertex and edge conditions only tighten), so only those are looked at again.
    /// O(candidates · log) plus the re-checks.
    void shell(const std::vector<Tet>& cand) {
        using QE = std::pair<double, std::uint32_t>;
        std::priority_queue<QE, std::vector<QE>, std::greater<>> q;
        std::unordered_set<std::uint32_t> is_cand;
        for (const Tet t : cand) {
            is_cand.insert(t.v);
            q.push({centroid_a(t), t.v});
        }
        while (!q.empty()) {
            const Tet t{q.top().second};
            q.pop();
            if (!m_.alive(t) || in_left(t) || !can_move(t)) continue;
            move(t);
            for (int lf = 0; lf < 4; ++lf) {
                const HalfFace o = m_.opp(hf(t, lf));
                if (!o.valid() || emb_.patch_of(hf(t, lf)).valid()) continue;
                const Tet n = tet_of(o);
                if (is_cand.contains(n.v) && !in_left(n)) q.push({centroid_a(n), n.v});
            }
        }
    }

    /// Tets of the right part that cannot reach the right half without crossing the left part (pockets the
    /// collar enclosed) join the left part.
    void fill_pockets(const std::vector<Tet>& tets) {
        std::vector<Tet> seeds;
        for (const Tet t : tets)
            if (!in_left(t) && touches_right(t)) seeds.push_back(t);
        const auto reached = flood(std::move(seeds), [&](Tet o) { return !in_left(o); });
        for (const Tet t : tets)
            if (!in_left(t) && !reached.contains(t.v)) move(t);
    }

    /// Whether t touches the right half off the cycle (a vertex, edge or face of it).
    [[nodiscard]] bool touches_right(Tet t) const {
        for (int i = 0; i < 4; ++i)
            if (cls_v(m_.vert(t, i)) == kRight) return true;
        for (int k = 0; k < 6; ++k)
            if (cls_e(m_.edge(t, k)) == kRight) return true;
        for (int lf = 0; lf < 4; ++lf)
            if (const Patch p = emb_.patch_of(hf(t, lf)); p.valid() && !left_patch_[p.v]) return true;
        return false;
    }

    /// Whether the faces of half-faces x and y share an edge at v.
    [[nodiscard]] bool shared_edges_at(HalfFace x, HalfFace y, Vert v) const {
        const auto vx = m_.hf_verts(x), vy = m_.hf_verts(y);
        int common = 0;
        bool has_v = false;
        for (const Vert a : vx)
            for (const Vert b : vy)
                if (a == b) {
                    ++common;
                    has_v = has_v || a == v;
                }
        return common >= 2 && has_v;
    }

    /// The parametric coordinate along the cut axis of t's centroid (b's chart).
    [[nodiscard]] double centroid_a(Tet t) const {
        const Vec3* uvw = &m_.tet_uvw[4 * t.v];
        return 0.25 * (uvw[0][axis_] + uvw[1][axis_] + uvw[2][axis_] + uvw[3][axis_]);
    }
    [[nodiscard]] bool candidate(Tet t) const { return bad(t) || centroid_a(t) < a0_; }

    /// The mean parametric coordinate along a of the cycle's edge ends (the plane the sweep stops at).
    [[nodiscard]] double cycle_coordinate(const std::vector<Tet>& tets) const {
        double sum = 0;
        std::size_t n = 0;
        for (const Tet t : tets)
            for (int k = 0; k < 6; ++k) {
                const Arc a = emb_.arc_of(m_.edge(t, k));
                if (!a.valid() || !cycle_arc_[a.v]) continue;
                const Vec3* uvw = &m_.tet_uvw[4 * t.v];
                sum += uvw[local::edge_vert[k][0]][axis_] + uvw[local::edge_vert[k][1]][axis_];
                n += 2;
            }
        return n ? sum / static_cast<double>(n) : 0.0;
    }

    [[nodiscard]] std::uint8_t cls_v(Vert v) const {
        const auto it = vcls_.find(v.v);
        return it == vcls_.end() ? 0 : it->second;
    }
    [[nodiscard]] std::uint8_t cls_e(Edge e) const {
        const auto it = ecls_.find(e.v);
        return it == ecls_.end() ? 0 : it->second;
    }
    [[nodiscard]] bool in_left(Tet t) const { return left_.contains(t.v); }

    /// Splits the edges of b's boundary that join two vertices of the cycle without being on it (chords of
    /// either half): a face there would tie the cycle to the other half.
    std::string split_boundary_chords(const std::vector<Tet>& tets) {
        std::vector<Edge> chords;
        for (const Tet t : tets)
            for (int lf = 0; lf < 4; ++lf) {
                if (!emb_.patch_of(hf(t, lf)).valid()) continue;
                for (const std::uint8_t le : local::face_edge[lf]) {
                    const Edge e = m_.edge(t, le);
                    const Arc a = emb_.arc_of(e);
                    if (a.valid() && cycle_arc_[a.v]) continue;
                    if (cls_v(m_.edge_v(e, 0)) == kBoth && cls_v(m_.edge_v(e, 1)) == kBoth) chords.push_back(e);
                }
            }
        return detail::split_edges_at_middle(m_, std::move(chords), st_, dirty_, str("a boundary edge of block ", b_.v));
    }

    /// Marks every vertex and edge of b's boundary faces with the half(s) it lies on (both: the cycle).
    void classify(const std::vector<Tet>& tets) {
        vcls_.clear();
        ecls_.clear();
        for (const Tet t : tets)
            for (int lf = 0; lf < 4; ++lf) {
                const Patch p = emb_.patch_of(hf(t, lf));
                if (!p.valid()) continue;
                const std::uint8_t c = left_patch_[p.v] ? kLeft : kRight;
                for (const std::uint8_t lv : local::face_vert[lf]) vcls_[m_.vert(t, lv).v] |= c;
                for (const std::uint8_t le : local::face_edge[lf]) ecls_[m_.edge(t, le).v] |= c;
            }
    }

    /// Splits the interior edges of b joining a vertex of the left half only to one of the right half
    /// only (every tet at such an edge would have to be in both parts) and those joining two vertices of
    /// the cycle (the surface would have a chord there, or pinch at the cycle); with `all`, every interior
    /// edge between two boundary vertices (then every tet has an interior vertex: the collar's need).
    std::string split_crossing_edges(const std::vector<Tet>& tets, bool all) {
        std::vector<Edge> crossing;
        for (const Tet t : tets)
            for (int k = 0; k < 6; ++k) {
                const Edge e = m_.edge(t, k);
                if (emb_.on_patch(e)) continue;
                const std::uint8_t c0 = cls_v(m_.edge_v(e, 0)), c1 = cls_v(m_.edge_v(e, 1));
                if (c0 == 0 || c1 == 0) continue;
                // (an edge from a vertex of the cycle to one of either half puts a tet forced to that half
                // into the ring of a cycle edge: the cut would cross that edge three times)
                if (all || c0 != c1 || c0 == kBoth) crossing.push_back(e);
            }
        return detail::split_edges_at_middle(m_, std::move(crossing), st_, dirty_, str("an edge across block ", b_.v));
    }

    /// A tet that must end in the left part: it touches the left half off the cycle.
    [[nodiscard]] bool bad(Tet t) const {
        for (int i = 0; i < 4; ++i)
            if (cls_v(m_.vert(t, i)) == kLeft) return true;
        for (int k = 0; k < 6; ++k)
            if (cls_e(m_.edge(t, k)) == kLeft) return true;
        for (int lf = 0; lf < 4; ++lf)
            if (const Patch p = emb_.patch_of(hf(t, lf)); p.valid() && left_patch_[p.v]) return true;
        return false;
    }

    /// Whether face lf of a tet of the right part is on the moving surface S: a face of the left boundary
    /// half not yet covered, or a face against the left part.
    [[nodiscard]] bool on_surface(Tet t, int lf) const {
        const HalfFace h = hf(t, lf);
        if (const Patch p = emb_.patch_of(h); p.valid()) return left_patch_[p.v] != 0;
        const HalfFace o = m_.opp(h);
        return o.valid() && in_left(tet_of(o));
    }
    [[nodiscard]] int surface_faces(Tet t) const {
        int k = 0;
        for (int lf = 0; lf < 4; ++lf) k += on_surface(t, lf);
        return k;
    }
    /// On the boundary of the right part (S or the right boundary half), for elements of one of its tets.
    [[nodiscard]] bool on_right_boundary(Vert v) const {
        const auto it = lcount_v_.find(v.v);
        return emb_.on_patch(v) || (it != lcount_v_.end() && it->second > 0);
    }
    [[nodiscard]] bool on_right_boundary(Edge e) const {
        const auto it = lcount_e_.find(e.v);
        return emb_.on_patch(e) || (it != lcount_e_.end() && it->second > 0);
    }

    /// The shelling condition: t may leave the right part when it meets the right part's boundary in a
    /// disk of 1-3 faces of S and nothing else (no face on the right boundary half).
    [[nodiscard]] bool can_move(Tet t) const {
        if (emb_.block_of(t) != b_ || in_left(t)) return false;
        std::array<int, 4> s{};
        int k = 0;
        for (int lf = 0; lf < 4; ++lf) {
            const Patch p = emb_.patch_of(hf(t, lf));
            if (p.valid() && !left_patch_[p.v]) return false;
            s[lf] = on_surface(t, lf);
            k += s[lf];
        }
        if (k == 0 || k == 4) return false;
        if (k == 1) {
            for (int lf = 0; lf < 4; ++lf)
                if (s[lf]) return !on_right_boundary(m_.vert(t, lf));  // face lf is opposite vertex lf
        }
        if (k == 2) {
            int i = -1, j = -1;
            for (int lf = 0; lf < 4; ++lf)
                if (s[lf]) (i < 0 ? i : j) = lf;
            return !on_right_boundary(m_.edge(t, local::edge_of[i][j]));
        }
        return true;  // k == 3: the three faces are the whole star of their common vertex on the boundary
    }

    void move(Tet t) {
        left_.insert(t.v);
        for (int i = 0; i < 4; ++i) ++lcount_v_[m_.vert(t, i).v];
        for (int k = 0; k < 6; ++k) ++lcount_e_[m_.edge(t, k).v];
        ++st_.patch_shifts;
    }
    /// Empties the left part.
    void reset() {
        left_.clear();
        lcount_v_.clear();
        lcount_e_.clear();
    }
    void unmove(Tet t) {
        left_.erase(t.v);
        for (int i = 0; i < 4; ++i) --lcount_v_[m_.vert(t, i).v];
        for (int k = 0; k < 6; ++k) --lcount_e_[m_.edge(t, k).v];
        ++st_.patch_shifts;
    }

    TetMesh& m_;
    Embedding& emb_;
    Block b_;
    const std::vector<std::uint8_t>& left_patch_;
    const std::vector<std::uint8_t>& cycle_arc_;
    int axis_;
    double a0_ = 0;
    const char* method_ = "";
    Edge bad_edge_;  ///< check_surface: the edge or vertex where the surface is not a disk
    Vert bad_vert_;
    ShiftStats& st_;
    DirtyVerts& dirty_;
    std::unordered_map<std::uint32_t, std::uint8_t> vcls_, ecls_;
    std::unordered_map<std::uint32_t, int> lcount_v_, lcount_e_;
    std::unordered_set<std::uint32_t> left_;
    std::unordered_map<std::uint32_t, std::uint8_t> ties_;  ///< minimal_cut: free tets tied to a side
    struct CutGraph {
        bool built = false;
        std::string why;  ///< why no cut can be made, or ""
        std::vector<std::tuple<std::uint32_t, std::uint32_t, std::int64_t>> arcs;  ///< tet indices, capacity
        std::vector<std::uint8_t> side;  ///< forced side of each tet (kLeft, kRight or 0)
        std::int64_t inf = 0;
    } graph_;  ///< minimal_cut's graph for the current tets (cut_rounds invalidates it after splits)
    std::unordered_map<std::uint32_t, int> vert_tries_, edge_tries_;  ///< tie_around's attempts per element
    int handle_tries_ = 0;  ///< tie_handle's rounds since the last refinement
    int handles_tied_ = 0;  ///< tie_handle's successes (for method())
    std::vector<std::vector<Edge>> handle_loops_;  ///< tie_handle: the last surface's homology loops
    static constexpr int kMaxRefinements = 12, kMaxHandleRounds = 8;
};

// ---- the connectivity -----------------------------------------------------------------------------------

/// The interior nodes of an edge run.
std::vector<Node> run_nodes(const Complex& cx, const std::vector<HalfArc>& run) {
    std::vector<Node> out;
    for (std::size_t i = 0; i + 1 < run.size(); ++i) out.push_back(cx.halfarc_to(run[i]));
    return out;
}

/// The halfpatches of a bisected block b: b keeps those of the patches marked in left_patch and the new
/// patch np's side 0, the new block nb takes the others (their patch_block re-pointed) and np's side 1.
void hand_over_halfpatches(Complex& cx, Block b, Block nb, Patch np, const std::vector<std::uint8_t>& left_patch) {
    std::vector<HalfPatch> keep{HalfPatch(np, 0)}, give{HalfPatch(np, 1)};
    for (const HalfPatch hp : cx.block_patches[b.v]) {
        if (left_patch[hp.patch().v]) {
            keep.push_back(hp);
        } else {
            give.push_back(hp);
            cx.patch_block[hp.patch().v][hp.side()] = nb;
        }
    }
    cx.block_patches[b.v] = std::move(keep);
    cx.block_patches[nb.v] = std::move(give);
}

/// Sets blk's frame to f (normalized) and its flags: b's without the boundary bit, which blk has when one
/// of its patches is on the boundary. Pre: blk's halfpatches are handed over.
void install_frame(Complex& cx, Block b, Block blk, BlockFrame f) {
    cx.block_frame[blk.v] = std::move(f);
    detail::normalize_frame(cx.block_frame[blk.v], cx);
    std::uint8_t flags = cx.block_flags[b.v] & static_cast<std::uint8_t>(~flag_boundary);
    for (const HalfPatch hp : cx.block_patches[blk.v])
        if (cx.is_boundary(hp.patch())) flags |= flag_boundary;
    cx.block_flags[blk.v] = flags;
}

/// Splits b's frame at the cycle and adds the new patch and block. line_lo / line_hi: the cycle's arcs on
/// sides -t / +t in +l order (X -> Y); left_patch marks b's patches with a <= a0.
void split_block_connectivity(Complex& cx, const BlockView& v, const std::vector<HalfArc>& line_lo,
                              const std::vector<HalfArc>& line_hi, Node x, Node y,
                              const std::vector<std::uint8_t>& left_patch, BlockBisectResult& res) {
    const Block b = v.b;
    const int t = v.t, l = v.l, a = v.a;
    const BlockFrame old = cx.block_frame[b.v];
    const Block nb = cx.add_block(cx.block_flags[b.v] & static_cast<std::uint8_t>(~flag_boundary));
    // the new patch: normal +a out of b; cycle counter-clockwise about +a in the (l, t) plane
    const bool lt_is_a = (l + 1) % 3 == t;  // e_l x e_t = +e_a
    std::vector<HalfArc> cyc;
    std::array<std::uint8_t, 4> begin{};
    std::array<Dir, 4> dirs{};
    const auto n_lo = static_cast<std::uint8_t>(line_lo.size()), n_hi = static_cast<std::uint8_t>(line_hi.size());
    if (lt_is_a) {  // +l at t = 0, (+t), -l at t = 1, (-t)
        cyc = line_lo;
        for (const HalfArc h : reversed_line(line_hi)) cyc.push_back(h);
        begin = {0, n_lo, n_lo, 0};
        dirs = {make_dir(l, false), make_dir(t, false), make_dir(l, true), make_dir(t, true)};
    } else {  // (+t), +l at t = 1, (-t), -l at t = 0
        cyc = line_hi;
        for (const HalfArc h : reversed_line(line_lo)) cyc.push_back(h);
        begin = {0, 0, n_hi, n_hi};
        dirs = {make_dir(t, false), make_dir(l, false), make_dir(t, true), make_dir(l, true)};
    }
    const Patch np = cx.add_patch(std::move(cyc), b, nb, 0);
    cx.patch_side_begin[np.v] = begin;
    cx.patch_side_dir[np.v] = dirs;
    res.new_patch = np;
    res.new_block = nb;
    hand_over_halfpatches(cx, b, nb, np, left_patch);
    // the frames: b = [0, a0] along a, nb = [a0, A]
    for (const bool right : {false, true}) {
        BlockFrame f;
        for (int c = 0; c < 8; ++c) {
            const bool hi_a = (c >> a) & 1;
            f.corner[c] = hi_a != right ? (((c >> l) & 1) ? y : x) : old.corner[c];
        }
        for (int c = 0; c < 8; ++c) {
            if ((c >> a) & 1) continue;  // one per edge along a: from its low corner
            const int e = edge_index(a, c);
            const Node cut = ((c >> l) & 1) ? y : x;
            const auto& run = old.edge_arcs[e];
            std::size_t i = 0;
            while (i < run.size() && cx.halfarc_to(run[i]) != cut) ++i;
            if (right) f.edge_arcs[e].assign(run.begin() + static_cast<std::ptrdiff_t>(std::min(i + 1, run.size())), run.end());
            else f.edge_arcs[e].assign(run.begin(), run.begin() + static_cast<std::ptrdiff_t>(std::min(i + 1, run.size())));
        }
        for (int c = 0; c < 8; ++c) {
            if ((c >> l) & 1) continue;  // edges along l, from their low corner
            const int e = edge_index(l, c);
            const bool at_cut = (((c >> a) & 1) != 0) != right;
            f.edge_arcs[e] = at_cut ? (((c >> t) & 1) ? line_hi : line_lo) : old.edge_arcs[e];
        }
        // edges along t stay empty (zero thickness)
        for (int e = 0; e < 12; ++e) f.edge_nodes[e] = run_nodes(cx, f.edge_arcs[e]);
        const auto mine = [&](Node n) {
            const std::int64_t pa = v.pos(n)[a];
            return right ? pa > v.a0 : pa < v.a0;
        };
        for (const bool neg : {false, true}) {
            const int s = side_index(t, neg);
            for (const Patch p : old.side_patches[s])
                if ((left_patch[p.v] != 0) != right) f.side_patches[s].push_back(p);
            for (const Arc arc : old.side_arcs[s]) {
                const Node n0 = cx.arc_node[arc.v][0], n1 = cx.arc_node[arc.v][1];
                if (mine(n0) || mine(n1)) f.side_arcs[s].push_back(arc);
            }
            for (const Node n : old.side_nodes[s])
                if (mine(n)) f.side_nodes[s].push_back(n);
        }
        f.side_patches[side_index(a, right)].push_back(np);
        install_frame(cx, b, right ? nb : b, std::move(f));
    }
}

/// The embedding of a split made by split_block_connectivity (or split_cycle_connectivity): b keeps
/// left_tets, the new block takes b's other tets, the faces between them are the new patch's (halfpatch 0
/// facing b). Pre: left_tets is the left part the Carver found.
void adopt_split(const TetMesh& m, Embedding& emb, Block b, const BlockBisectResult& res, std::vector<Tet>& left_tets) {
    emb.fit_cells();
    std::vector<Tet> all;
    emb.block_tets(m, b, all);
    std::sort(left_tets.begin(), left_tets.end());
    HalfFace anchor;
    Tet right_anchor;
    for (const Tet t : all) {
        if (std::binary_search(left_tets.begin(), left_tets.end(), t)) continue;
        emb.move_tet(t, res.new_block);
        right_anchor = t;
    }
    for (const Tet t : left_tets)
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(t, lf);
            const HalfFace o = m.opp(h);
            if (!o.valid() || emb.patch_of(h).valid() || emb.block_of(tet_of(o)) != res.new_block) continue;
            emb.assign_face(m, h, HalfPatch(res.new_patch, 0));
            anchor = h;
        }
    emb.set_patch_anchor(res.new_patch, anchor);
    emb.set_block_anchor(b, left_tets.front());
    emb.set_block_anchor(res.new_block, right_anchor);
}

}  // namespace

std::string can_bisect_block(const Complex& cx, Block b) {
    if (!b.valid() || b.v >= cx.n_blocks() || !cx.alive(b)) return "not a live block";
    const auto& hps = cx.block_patches[b.v];
    if (hps.size() <= 2) return str("block ", b.v, " has ", hps.size(), " halfpatches: not a quasi-pillow block");
    std::vector<Patch> ps;
    for (const HalfPatch hp : hps) ps.push_back(hp.patch());
    std::sort(ps.begin(), ps.end());
    if (std::adjacent_find(ps.begin(), ps.end()) != ps.end())
        return str("block ", b.v, " is self-adjacent (a patch on both sides): not supported");
    const int t = thin_axis(cx, b);
    if (t < 0) return str("block ", b.v, " does not have exactly two non-empty sides, opposite each other");
    const BlockFrame& f = cx.block_frame[b.v];
    if (run_length(cx, f.edge_arcs[4 * t]) != 0) return str("block ", b.v, " is not of zero extent along its sides' axis");
    for (const Patch p : ps)
        for (const HalfArc h : cx.patch_arcs[p.v]) {
            const Arc a = h.arc();
            if (cx.arc_length[a.v] == Complex::kUnset) return str("arc ", a.v, " of block ", b.v, " has no length");
            if (cx.arc_length[a.v] == 0)
                return str("block ", b.v, " has the zero arc ", a.v, ": the bisection is not executable");
            if (cx.arc_node[a.v][0] == cx.arc_node[a.v][1]) return str("arc ", a.v, " of block ", b.v, " is a loop");
        }
    if (f.side_arcs[side_index(t, false)].empty() && f.side_arcs[side_index(t, true)].empty())
        return str("block ", b.v, " has no T-arc to extend");
    const BlockNodes bn = block_nodes(cx, b);
    if (!bn.inconsistency.empty()) return str("block ", b.v, ": ", bn.inconsistency);
    return "";
}

std::string bisect_block(Complex& cx, TetMesh* m, Embedding* emb, Block b, ShiftStats& st, DirtyVerts& dirty,
                         BlockBisectResult* out) {
    BlockBisectResult local;
    BlockBisectResult& res = out ? *out : local;
    res = {};
    if ((m == nullptr) != (emb == nullptr)) return "bisect_block: a mesh without its embedding (or the reverse)";
    if (const std::string why = can_bisect_block(cx, b); !why.empty()) return why;
    BlockView v{cx, b, -1, -1, -1, 0, 0, {}};
    v.t = thin_axis(cx, b);
    v.refresh();
    // the T-arc to extend: the smallest side arc of side +t, else of side -t
    int side = side_index(v.t, false);
    {
        const BlockFrame& f = cx.block_frame[b.v];
        if (f.side_arcs[side].empty()) side = side_index(v.t, true);
    }
    const auto& sa = cx.block_frame[b.v].side_arcs[side];
    const Arc s0 = *std::min_element(sa.begin(), sa.end());
    const IVec3 &p0 = v.pos(cx.arc_node[s0.v][0]), &p1 = v.pos(cx.arc_node[s0.v][1]);
    for (int ax = 0; ax < 3; ++ax)
        if (ax != v.t && p0[ax] != p1[ax]) v.l = ax;
    if (v.l < 0) return str("block ", b.v, ": T-arc ", s0.v, " has no direction");
    v.a = 3 - v.t - v.l;
    v.a0 = p0[v.a];
    v.l_len = run_length(cx, cx.block_frame[b.v].edge_arcs[4 * v.l]);
    const HalfArc h0(s0, p1[v.l] < p0[v.l]);  // along +l
    // line on `side`: from X (l = 0) to Y (l = L)
    std::vector<HalfArc> back, fwd;
    Node x, y;
    std::string why = walk_line(cx, m, emb, v, side, cx.halfarc_from(h0), -1, false, st, dirty, res, back, x);
    if (why.empty()) why = walk_line(cx, m, emb, v, side, cx.halfarc_to(h0), +1, false, st, dirty, res, fwd, y);
    if (!why.empty()) return why;
    std::vector<HalfArc> line_side = reversed_line(back);
    line_side.push_back(h0);
    line_side.insert(line_side.end(), fwd.begin(), fwd.end());
    // and back from Y to X on the opposite side
    const int other = side ^ 1;
    std::vector<HalfArc> back_other;
    Node x2;
    why = walk_line(cx, m, emb, v, other, y, -1, true, st, dirty, res, back_other, x2);
    if (!why.empty()) return why;
    if (x2 != x)
        return str("block ", b.v, ": the T-arc cycle does not close (line through side ", other, " ends at node ", x2.v,
                   ", not ", x.v, ")");
    const std::vector<HalfArc> line_other = reversed_line(back_other);
    const bool side_is_hi = side == side_index(v.t, false);
    const std::vector<HalfArc>& line_hi = side_is_hi ? line_side : line_other;
    const std::vector<HalfArc>& line_lo = side_is_hi ? line_other : line_side;
    // the two halves of the boundary
    std::vector<std::uint8_t> left_patch(cx.n_patches() + 1, 0);
    for (const HalfPatch hp : cx.block_patches[b.v]) {
        const auto [amin, amax] = v.range(hp.patch(), v.a);
        if (amax <= v.a0) left_patch[hp.patch().v] = 1;
        else if (amin < v.a0) return str("block ", b.v, ": patch ", hp.patch().v, " crosses the cycle");
    }
    std::vector<Tet> left_tets;
    if (m) {
        std::vector<std::uint8_t> cycle_arc(cx.n_arcs(), 0);
        for (const auto* line : {&line_lo, &line_hi})
            for (const HalfArc h : *line) cycle_arc[h.arc().v] = 1;
        Carver carver(*m, *emb, b, left_patch, cycle_arc, v.a, st, dirty);
        why = carver.run(left_tets);
        if (!why.empty()) return str("block bisection of ", b.v, " failed: ", why);
        res.surface = carver.method();
    }
    split_block_connectivity(cx, v, line_lo, line_hi, x, y, left_patch, res);
    if (m) adopt_split(*m, *emb, b, res, left_tets);
    return "";
}

// ---- block bisection along a 2-cycle of zero arcs (Sec. 6.2) -----------------------------------------

namespace {

/// The cut of a line block (zero extent along two axes, L > 0 along a) at a = a0 through the 2-cycle.
struct CycleCut {
    int a = -1, l = -1, t = -1;  ///< e_l x e_t = +e_a
    std::int64_t a0 = 0;
    /// The node at a0 on the a-edge from corner c (a-bit 0), indexed by (l-bit) + 2 (t-bit).
    std::array<Node, 4> cut;
    /// The cut face's edge runs (empty or one halfarc, + axis order): along l at t = 0, 1; along t at l = 0, 1.
    std::array<std::vector<HalfArc>, 2> run_l, run_t;
    std::vector<std::uint8_t> left_patch;  ///< by patch id: b's patches with a <= a0
};

/// Whether arc x lies on a patch of side s of the frame.
bool on_side(const Complex& cx, const BlockFrame& f, int s, Arc x) {
    for (const Patch p : f.side_patches[s])
        for (const HalfArc h : cx.patch_arcs[p.v])
            if (h.arc() == x) return true;
    return false;
}

std::string plan_cycle_cut(const Complex& cx, Block b, Arc a1, Arc a2, CycleCut& cut) {
    if (!b.valid() || b.v >= cx.n_blocks() || !cx.alive(b)) return "not a live block";
    for (const Arc x : {a1, a2})
        if (!x.valid() || x.v >= cx.n_arcs() || !cx.alive(x)) return "not a live arc";
    if (a1 == a2) return "one arc, not a 2-cycle";
    const Node X = cx.arc_node[a1.v][0], Y = cx.arc_node[a1.v][1];
    if (X == Y) return str("arc ", a1.v, " is a loop");
    const auto& n2 = cx.arc_node[a2.v];
    if (!((n2[0] == X && n2[1] == Y) || (n2[0] == Y && n2[1] == X)))
        return str("arcs ", a1.v, " and ", a2.v, " do not join the same two nodes");
    if (cx.arc_length[a1.v] != 0 || cx.arc_length[a2.v] != 0) return str("arcs ", a1.v, " and ", a2.v, " are not both zero arcs");
    for (const Patch q : cx.arc_patches[a1.v])
        for (const HalfArc h : cx.patch_arcs[q.v])
            if (h.arc() == a2) return str("patch ", q.v, " holds both arcs ", a1.v, " and ", a2.v, " (a patch collapse, not a bisection)");
    const auto& hps = cx.block_patches[b.v];
    std::vector<Patch> ps;
    for (const HalfPatch hp : hps) ps.push_back(hp.patch());
    std::sort(ps.begin(), ps.end());
    if (std::adjacent_find(ps.begin(), ps.end()) != ps.end())
        return str("block ", b.v, " is self-adjacent (a patch on both sides): not supported");
    const auto on_b = [&](Arc x) {
        return std::any_of(cx.arc_patches[x.v].begin(), cx.arc_patches[x.v].end(),
                           [&](Patch q) { return std::binary_search(ps.begin(), ps.end(), q); });
    };
    if (!on_b(a1) || !on_b(a2)) return str("arcs ", a1.v, " and ", a2.v, " are not both on block ", b.v);
    const BlockFrame& f = cx.block_frame[b.v];
    std::array<std::int64_t, 3> len{};
    for (int ax = 0; ax < 3; ++ax) len[ax] = run_length(cx, f.edge_arcs[4 * ax]);
    cut.a = -1;
    for (int ax = 0; ax < 3; ++ax)
        if (len[ax] != 0) {
            if (cut.a >= 0) return str("block ", b.v, " is not a line block (zero extent along two axes)");
            cut.a = ax;
        }
    if (cut.a < 0) return str("block ", b.v, " has no extent: not a line block");
    cut.l = (cut.a + 1) % 3;
    cut.t = (cut.a + 2) % 3;
    const BlockNodes bn = block_nodes(cx, b);
    if (!bn.inconsistency.empty()) return str("block ", b.v, ": ", bn.inconsistency);
    if (bn.find(X) == NONE || bn.find(Y) == NONE) return str("nodes ", X.v, " and ", Y.v, " are not on block ", b.v);
    cut.a0 = bn.at(X)[cut.a];
    if (!(0 < cut.a0 && cut.a0 < len[cut.a])) return str("the 2-cycle is at an end of block ", b.v);
    // the two parts of the boundary: patches joined across arcs other than the cycle's, each on one side of a0
    std::vector<int> comp(ps.size(), -1);
    int parts = 0;
    for (std::size_t s0 = 0; s0 < ps.size(); ++s0) {
        if (comp[s0] >= 0) continue;
        if (parts == 2) return str("the 2-cycle does not split the boundary of block ", b.v, " in two");
        std::vector<std::size_t> queue{s0};
        comp[s0] = parts;
        while (!queue.empty()) {
            const std::size_t i = queue.back();
            queue.pop_back();
            for (const HalfArc h : cx.patch_arcs[ps[i].v]) {
                if (h.arc() == a1 || h.arc() == a2) continue;
                for (const Patch q : cx.arc_patches[h.arc().v]) {
                    const auto it = std::lower_bound(ps.begin(), ps.end(), q);
                    if (it == ps.end() || *it != q) continue;
                    const auto j = static_cast<std::size_t>(it - ps.begin());
                    if (comp[j] < 0) comp[j] = parts, queue.push_back(j);
                }
            }
        }
        ++parts;
    }
    if (parts != 2) return str("the 2-cycle does not split the boundary of block ", b.v, " in two");
    std::array<bool, 2> below{true, true}, above{true, true};
    for (std::size_t i = 0; i < ps.size(); ++i)
        for (const HalfArc h : cx.patch_arcs[ps[i].v]) {
            const std::int64_t pa = bn.at(cx.halfarc_from(h))[cut.a];
            below[comp[i]] = below[comp[i]] && pa <= cut.a0;
            above[comp[i]] = above[comp[i]] && pa >= cut.a0;
        }
    int left = -1;
    if (below[0] && above[1]) left = 0;
    else if (below[1] && above[0]) left = 1;
    else return str("the parts of block ", b.v, "'s boundary cross the cycle's plane");
    cut.left_patch.assign(cx.n_patches() + 1, 0);
    for (std::size_t i = 0; i < ps.size(); ++i)
        if (comp[i] == left) cut.left_patch[ps[i].v] = 1;
    // each a-edge crosses a0 at X or Y, and only there
    for (int k = 0; k < 4; ++k) {
        const int c = (((k & 1) != 0) << cut.l) | (((k & 2) != 0) << cut.t);
        const auto& run = f.edge_arcs[edge_index(cut.a, c)];
        Node at;
        int hits = 0;
        for (std::size_t i = 0; i + 1 < run.size(); ++i) {
            const Node n = cx.halfarc_to(run[i]);
            if (bn.at(n)[cut.a] == cut.a0) at = n, ++hits;
        }
        if (hits != 1 || (at != X && at != Y))
            return str("an edge of block ", b.v, " along its extent does not cross the cycle's plane at one of nodes ", X.v,
                       " and ", Y.v);
        cut.cut[k] = at;
    }
    // the cut face's four runs: two empty (equal ends), the two cycle arcs on the two others, each on a patch
    // of the side of b its run borders
    struct Slot {
        std::vector<HalfArc>* run;
        Node from, to;
        int side;
    };
    std::array<Slot, 4> slots{{{&cut.run_l[0], cut.cut[0], cut.cut[1], side_index(cut.t, true)},
                               {&cut.run_l[1], cut.cut[2], cut.cut[3], side_index(cut.t, false)},
                               {&cut.run_t[0], cut.cut[0], cut.cut[2], side_index(cut.l, true)},
                               {&cut.run_t[1], cut.cut[1], cut.cut[3], side_index(cut.l, false)}}};
    std::vector<Slot*> busy;
    for (Slot& sl : slots) {
        sl.run->clear();
        if (sl.from != sl.to) busy.push_back(&sl);
    }
    if (busy.size() != 2) return str("block ", b.v, ": the cut face does not close with the two arcs");
    const auto fits = [&](const Slot& sl, Arc x) { return on_side(cx, f, sl.side, x); };
    Arc first = a1, second = a2;
    if (!(fits(*busy[0], first) && fits(*busy[1], second))) std::swap(first, second);
    if (!(fits(*busy[0], first) && fits(*busy[1], second)))
        return str("block ", b.v, ": the arcs ", a1.v, " and ", a2.v, " do not lie on the sides the cut face borders");
    for (const auto& [sl, x] : {std::pair{busy[0], first}, std::pair{busy[1], second}})
        sl->run->push_back(HalfArc(x, cx.arc_node[x.v][0] != sl->from));
    return "";
}

/// Splits b at the cut: b keeps the left part and the new patch on its +a side, a new block the rest, both
/// in b's chart. Post: check_tmesh (degenerate) holds when it held before.
void split_cycle_connectivity(Complex& cx, Block b, const CycleCut& cut, BlockBisectResult& res) {
    const int a = cut.a, l = cut.l, t = cut.t;
    const BlockFrame old = cx.block_frame[b.v];
    const Block nb = cx.add_block(cx.block_flags[b.v] & static_cast<std::uint8_t>(~flag_boundary));
    // the new patch: normal +a out of b, cycle counter-clockwise about +a: +l at t = 0, +t at l = 1, -l at
    // t = 1, -t at l = 0
    std::vector<HalfArc> cyc = cut.run_l[0];
    cyc.insert(cyc.end(), cut.run_t[1].begin(), cut.run_t[1].end());
    for (const HalfArc h : reversed_line(cut.run_l[1])) cyc.push_back(h);
    for (const HalfArc h : reversed_line(cut.run_t[0])) cyc.push_back(h);
    const std::size_t n = cyc.size();
    const std::size_t b1 = cut.run_l[0].size(), b2 = b1 + cut.run_t[1].size(), b3 = b2 + cut.run_l[1].size();
    const Patch np = cx.add_patch(std::move(cyc), b, nb, 0);
    cx.patch_side_begin[np.v] = {0, static_cast<std::uint8_t>(b1 % n), static_cast<std::uint8_t>(b2 % n),
                                 static_cast<std::uint8_t>(b3 % n)};
    cx.patch_side_dir[np.v] = {make_dir(l, false), make_dir(t, false), make_dir(l, true), make_dir(t, true)};
    res.new_patch = np;
    res.new_block = nb;
    hand_over_halfpatches(cx, b, nb, np, cut.left_patch);
    const auto cut_node = [&](int c) { return cut.cut[((c >> l) & 1) + 2 * ((c >> t) & 1)]; };
    for (const bool right : {false, true}) {
        const auto mine = [&](Patch p) { return (cut.left_patch[p.v] != 0) != right; };
        BlockFrame f;
        for (int c = 0; c < 8; ++c) f.corner[c] = (((c >> a) & 1) != 0) != right ? cut_node(c) : old.corner[c];
        for (int c = 0; c < 8; ++c) {
            if ((c >> a) & 1) continue;
            const int e = edge_index(a, c);
            const auto& run = old.edge_arcs[e];
            std::size_t i = 0;
            while (i < run.size() && cx.halfarc_to(run[i]) != cut_node(c)) ++i;
            const auto mid = run.begin() + static_cast<std::ptrdiff_t>(std::min(i + 1, run.size()));
            if (right) f.edge_arcs[e].assign(mid, run.end());
            else f.edge_arcs[e].assign(run.begin(), mid);
        }
        for (int c = 0; c < 8; ++c) {
            const bool at_cut = (((c >> a) & 1) != 0) != right;
            if (!((c >> l) & 1)) f.edge_arcs[edge_index(l, c)] = at_cut ? cut.run_l[(c >> t) & 1] : old.edge_arcs[edge_index(l, c)];
            if (!((c >> t) & 1)) f.edge_arcs[edge_index(t, c)] = at_cut ? cut.run_t[(c >> l) & 1] : old.edge_arcs[edge_index(t, c)];
        }
        for (int e = 0; e < 12; ++e) f.edge_nodes[e] = run_nodes(cx, f.edge_arcs[e]);
        for (int s = 0; s < 6; ++s) {
            if (s == side_index(a, !right)) {  // the cut: the new patch alone
                f.side_patches[s].push_back(np);
                continue;
            }
            std::vector<Patch> here;
            for (const Patch p : old.side_patches[s])
                if (mine(p)) here.push_back(p);
            const auto on_here = [&](auto&& pred) {
                return std::any_of(here.begin(), here.end(), [&](Patch p) {
                    return std::any_of(cx.patch_arcs[p.v].begin(), cx.patch_arcs[p.v].end(), pred);
                });
            };
            for (const Arc x : old.side_arcs[s])
                if (on_here([&](HalfArc h) { return h.arc() == x; })) f.side_arcs[s].push_back(x);
            for (const Node x : old.side_nodes[s])
                if (on_here([&](HalfArc h) { return cx.halfarc_from(h) == x; })) f.side_nodes[s].push_back(x);
            f.side_patches[s] = std::move(here);
        }
        install_frame(cx, b, right ? nb : b, std::move(f));
    }
}

}  // namespace

std::string can_bisect_block_at_cycle(const Complex& cx, Block b, Arc a1, Arc a2) {
    CycleCut cut;
    return plan_cycle_cut(cx, b, a1, a2, cut);
}

std::string bisect_block_at_cycle(Complex& cx, TetMesh* m, Embedding* emb, Block b, Arc a1, Arc a2, ShiftStats& st,
                                  DirtyVerts& dirty, BlockBisectResult* out) {
    BlockBisectResult local;
    BlockBisectResult& res = out ? *out : local;
    res = {};
    if ((m == nullptr) != (emb == nullptr)) return "bisect_block_at_cycle: a mesh without its embedding (or the reverse)";
    CycleCut cut;
    if (const std::string why = plan_cycle_cut(cx, b, a1, a2, cut); !why.empty()) return why;
    std::vector<Tet> left_tets;
    if (m) {
        std::vector<std::uint8_t> cycle_arc(cx.n_arcs(), 0);
        cycle_arc[a1.v] = cycle_arc[a2.v] = 1;
        Carver carver(*m, *emb, b, cut.left_patch, cycle_arc, cut.a, st, dirty);
        if (const std::string why = carver.run(left_tets); !why.empty())
            return str("block bisection of ", b.v, " along the 2-cycle of arcs ", a1.v, " and ", a2.v, " failed: ", why);
        res.surface = carver.method();
    }
    split_cycle_connectivity(cx, b, cut, res);
    if (m) adopt_split(*m, *emb, b, res, left_tets);
    return "";
}

}  // namespace hexc::collapse
