/// check_tmesh: hand-built T-meshes (a cube, two cubes sharing a patch, a T-junction of three blocks) are
/// valid; one mutation per rule makes exactly that rule fire.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "check/check_tmesh.hpp"
#include "core/str.hpp"

using namespace hexc;

namespace {

using P3 = std::array<int, 3>;

/// Builds a transition-free T-mesh from axis-aligned integer boxes: every frame, side table and arc length
/// (the L1 length, so the quantization is valid) is derived from the node coordinates, independently of
/// the checker's own reasoning about directions.
struct TBuilder {
    Complex c;
    std::vector<P3> pos;  ///< per node
    std::map<P3, Node> node_at;
    std::map<std::pair<std::uint32_t, std::uint32_t>, Arc> arc_at;
    std::vector<std::array<P3, 2>> box;   ///< per block
    std::vector<std::array<P3, 2>> rect;  ///< per patch, as given
    std::vector<Dir> normal;              ///< per patch: outward normal of patch_block[p][0]

    Node node(P3 p) {
        if (const auto it = node_at.find(p); it != node_at.end()) return it->second;
        const Node n = c.add_node();
        pos.push_back(p);
        node_at[p] = n;
        return n;
    }

    /// Creates the block and its 8 corner nodes.
    Block block(P3 lo, P3 hi) {
        for (int k = 0; k < 8; ++k) node({k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]});
        box.push_back({lo, hi});
        return c.add_block();
    }

    /// The halfarc from a to b, creating the arc (with its L1 length) on first use.
    HalfArc halfarc(Node a, Node b) {
        const auto key = std::minmax(a.v, b.v);
        if (const auto it = arc_at.find(key); it != arc_at.end())
            return HalfArc(it->second, c.arc_node[it->second.v][0] != a);
        const Arc x = c.add_arc(a, b);
        int len = 0;
        for (int k = 0; k < 3; ++k) len += std::abs(pos[a.v][k] - pos[b.v][k]);
        c.arc_length[x.v] = len;
        arc_at[key] = x;
        return HalfArc(x, false);
    }

    /// Existing nodes on the axis-aligned segment [p, q], sorted from p to q.
    [[nodiscard]] std::vector<Node> on_segment(P3 p, P3 q) const {
        std::vector<std::pair<int, Node>> hits;
        for (const auto& [x, n] : node_at) {
            bool on = true;
            int t = 0;
            for (int k = 0; k < 3; ++k) {
                if (p[k] == q[k]) {
                    on = on && x[k] == p[k];
                } else {
                    on = on && std::min(p[k], q[k]) <= x[k] && x[k] <= std::max(p[k], q[k]);
                    t = std::abs(x[k] - p[k]);
                }
            }
            if (on) hits.emplace_back(t, n);
        }
        std::sort(hits.begin(), hits.end());
        std::vector<Node> out;
        for (const auto& h : hits) out.push_back(h.second);
        return out;
    }

    /// The patch on the rectangle [lo, hi] (flat along axis(n)), counter-clockwise about n, the outward
    /// normal of b0. Existing nodes on its boundary become T-nodes of its sides.
    Patch rectangle(P3 lo, P3 hi, Dir n, Block b0, Block b1) {
        const int a = axis(n), e1 = (a + 1) % 3, e2 = (a + 2) % 3;
        const std::array<Dir, 4> d =
            negative(n) ? std::array{make_dir(e2, false), make_dir(e1, false), make_dir(e2, true), make_dir(e1, true)}
                        : std::array{make_dir(e1, false), make_dir(e2, false), make_dir(e1, true), make_dir(e2, true)};
        std::vector<Node> loop;
        std::array<std::uint8_t, 4> begin{};
        P3 cur = lo;
        for (int k = 0; k < 4; ++k) {
            P3 next = cur;
            next[axis(d[k])] = negative(d[k]) ? lo[axis(d[k])] : hi[axis(d[k])];
            begin[k] = static_cast<std::uint8_t>(loop.size());
            const auto seg = on_segment(cur, next);
            loop.insert(loop.end(), seg.begin(), seg.end() - 1);
            cur = next;
        }
        std::vector<HalfArc> cycle;
        for (std::size_t i = 0; i < loop.size(); ++i) cycle.push_back(halfarc(loop[i], loop[(i + 1) % loop.size()]));
        const Patch p = c.add_patch(std::move(cycle), b0, b1);
        c.patch_side_begin[p.v] = begin;
        c.patch_side_dir[p.v] = d;
        c.block_patches[b0.v].push_back(HalfPatch(p, 0));
        if (b1.valid()) c.block_patches[b1.v].push_back(HalfPatch(p, 1));
        rect.push_back({lo, hi});
        normal.push_back(n);
        return p;
    }

    /// Side n of block b, shared with `other` (NONE: boundary); b is on the patch's side 0.
    Patch side(Block b, Dir n, Block other = Block{}) {
        P3 lo = box[b.v][0], hi = box[b.v][1];
        const int a = axis(n);
        lo[a] = hi[a] = negative(n) ? box[b.v][0][a] : box[b.v][1][a];
        return rectangle(lo, hi, n, b, other);
    }

    [[nodiscard]] Arc arc(P3 p, P3 q) const { return arc_at.at(std::minmax(node_at.at(p).v, node_at.at(q).v)); }
    [[nodiscard]] Patch patch(P3 lo, P3 hi) const {
        for (std::uint32_t p = 0; p < rect.size(); ++p)
            if (rect[p][0] == lo && rect[p][1] == hi) return Patch{p};
        FAIL("no such patch");
        return Patch{};
    }

    /// Fills every block frame from the geometry. Pre: all patches added.
    void finish() {
        for (std::uint32_t b = 0; b < c.n_blocks(); ++b) frame(Block{b});
    }

private:
    [[nodiscard]] P3 corner_pos(Block b, int k) const {
        const auto& [lo, hi] = box[b.v];
        return {k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]};
    }

    void frame(Block b) {
        BlockFrame& f = c.block_frame[b.v];
        for (int k = 0; k < 8; ++k) f.corner[k] = node_at.at(corner_pos(b, k));
        for (int e = 0; e < 12; ++e) {
            const int ax = e / 4, lo_o = ax == 0 ? 1 : 0, hi_o = ax == 2 ? 1 : 2;
            const int k0 = (e & 2 ? 1 << lo_o : 0) | (e & 1 ? 1 << hi_o : 0);
            const auto seg = on_segment(corner_pos(b, k0), corner_pos(b, k0 | 1 << ax));
            for (std::size_t i = 0; i + 1 < seg.size(); ++i) f.edge_arcs[e].push_back(halfarc(seg[i], seg[i + 1]));
            f.edge_nodes[e].assign(seg.begin() + 1, seg.end() - 1);
        }
        const auto& [lo, hi] = box[b.v];
        for (const HalfPatch hp : c.block_patches[b.v]) {
            const Patch p = hp.patch();
            const Dir n = hp.side() == 0 ? normal[p.v] : flip(normal[p.v]);
            const int s = static_cast<int>(n), a = axis(n);
            REQUIRE(rect[p.v][0][a] == (negative(n) ? lo[a] : hi[a]));
            f.side_patches[s].push_back(p);
            for (const HalfArc h : c.patch_arcs[p.v]) {
                const P3 x = pos[c.halfarc_from(h).v], y = pos[c.halfarc_to(h).v];
                bool inside_arc = true, inside_node = true;
                for (int k = 0; k < 3; ++k) {
                    if (k == a) continue;
                    const bool strict = lo[k] < x[k] && x[k] < hi[k];
                    inside_node = inside_node && strict;
                    if (x[k] == y[k]) inside_arc = inside_arc && strict;  // the arc's fixed in-plane coordinate
                }
                if (inside_arc) f.side_arcs[s].push_back(h.arc());
                if (inside_node) f.side_nodes[s].push_back(c.halfarc_from(h));
            }
        }
        for (auto& v : f.side_arcs) {
            std::sort(v.begin(), v.end());
            v.erase(std::unique(v.begin(), v.end()), v.end());
        }
        for (auto& v : f.side_nodes) {
            std::sort(v.begin(), v.end());
            v.erase(std::unique(v.begin(), v.end()), v.end());
        }
    }
};

/// One block [0,1]^3, its 6 boundary patches in Dir order (patch s is side s).
TBuilder cube() {
    TBuilder t;
    const Block b = t.block({0, 0, 0}, {1, 1, 1});
    for (int s = 0; s < 6; ++s) t.side(b, static_cast<Dir>(s));
    t.finish();
    return t;
}

/// Blocks 0 = [0,1]^3 and 1 = [1,2]x[0,1]x[0,1] sharing the patch at u = 1 (patch 0, block 0 on side 0).
TBuilder two_cubes() {
    TBuilder t;
    const Block b0 = t.block({0, 0, 0}, {1, 1, 1}), b1 = t.block({1, 0, 0}, {2, 1, 1});
    t.side(b0, Dir::pu, b1);
    for (const Dir d : {Dir::mu, Dir::pv, Dir::mv, Dir::pw, Dir::mw}) t.side(b0, d);
    for (const Dir d : {Dir::pu, Dir::pv, Dir::mv, Dir::pw, Dir::mw}) t.side(b1, d);
    t.finish();
    return t;
}

/// A T-junction: block 0 = [0,1]x[0,2]x[0,1] next to blocks 1 = [1,2]x[0,1]x[0,1] and 2 = [1,2]x[1,2]x[0,1].
/// Block 0's side +U holds 2 patches and the T-junction arc (1,1,0)-(1,1,1); its edges along V at u = 1
/// have 2 arcs each (T-node at v = 1); its sides -W and +W are patches with 5 arcs.
TBuilder t_junction() {
    TBuilder t;
    const Block b0 = t.block({0, 0, 0}, {1, 2, 1}), b1 = t.block({1, 0, 0}, {2, 1, 1}),
                b2 = t.block({1, 1, 0}, {2, 2, 1});
    for (const Dir d : {Dir::mu, Dir::pv, Dir::mv, Dir::pw, Dir::mw}) t.side(b0, d);
    t.rectangle({1, 0, 0}, {1, 1, 1}, Dir::pu, b0, b1);
    t.rectangle({1, 1, 0}, {1, 2, 1}, Dir::pu, b0, b2);
    for (const Dir d : {Dir::pu, Dir::mv, Dir::pw, Dir::mw}) t.side(b1, d);
    t.side(b1, Dir::pv, b2);
    for (const Dir d : {Dir::pu, Dir::pv, Dir::pw, Dir::mw}) t.side(b2, d);
    t.finish();
    return t;
}

std::string listing(const std::vector<Violation>& v) {
    std::string s;
    for (const Violation& x : v) s += str("  ", x.rule, ": ", x.detail, "\n");
    return s;
}

bool has_rule(const std::vector<Violation>& v, const std::string& rule) {
    return std::any_of(v.begin(), v.end(), [&](const Violation& x) { return x.rule == rule; });
}

constexpr TMeshCheckOptions kAll{.all = true};
constexpr TMeshCheckOptions kQuant{.all = true, .require_quantization = true};
constexpr TMeshCheckOptions kCollapsed{.all = true, .require_quantization = true, .after_collapse = true};

struct Mutation {
    const char* rule;
    const char* what;
    TBuilder (*fixture)();
    std::function<void(TBuilder&)> mutate;
    TMeshCheckOptions opt = kAll;
};

/// A valid quantization with zeros: the 4 U edges of the cube get length 0.
void flatten_u(TBuilder& t) {
    for (const int e : {0, 1, 2, 3}) t.c.arc_length[t.c.block_frame[0].edge_arcs[e][0].arc().v] = 0;
}

/// A valid quantization with zeros: every arc along W of the T-junction gets length 0.
void flatten_w(TBuilder& t) {
    for (std::uint32_t a = 0; a < t.c.n_arcs(); ++a)
        if (t.pos[t.c.arc_node[a][0].v][2] != t.pos[t.c.arc_node[a][1].v][2]) t.c.arc_length[a] = 0;
}

/// One mutation per rule (some rules have several). Each fixture is valid before its mutation.
std::vector<Mutation> mutations() {
    return {
        {"store.size", "arc_length one short", cube, [](TBuilder& t) { t.c.arc_length.pop_back(); }},
        {"store.size", "block_flags one long", cube, [](TBuilder& t) { t.c.block_flags.push_back(0); }},
        {"arc.node", "arc end out of range", cube, [](TBuilder& t) { t.c.arc_node[0][1] = Node{99}; }},
        {"patch.arc", "cycle names arc 99", cube, [](TBuilder& t) { t.c.patch_arcs[0][1] = HalfArc(Arc{99}, false); }},
        {"patch.arc", "empty cycle", cube, [](TBuilder& t) { t.c.patch_arcs[2].clear(); }},
        {"patch.block", "interior patch with NONE on side 0", two_cubes,
         [](TBuilder& t) { t.c.patch_block[0][0] = Block{}; }},
        {"patch.block", "block id out of range", two_cubes, [](TBuilder& t) { t.c.patch_block[0][1] = Block{7}; }},
        {"patch.block", "boundary patch stored as {NONE, b}", cube,
         [](TBuilder& t) {
             t.c.patch_block[3] = {Block{}, Block{0}};
         }},
        {"patch.sides", "begins out of cyclic order", cube,
         [](TBuilder& t) {
             t.c.patch_side_begin[0] = {0, 2, 1, 3};
         }},
        {"patch.sides", "begin past the cycle", cube,
         [](TBuilder& t) {
             t.c.patch_side_begin[0] = {0, 1, 2, 9};
         }},
        {"patch.sides", "two sides start together", cube,
         [](TBuilder& t) {
             t.c.patch_side_begin[1] = {0, 1, 1, 2};
         }},
        {"block.corner", "corner out of range", cube, [](TBuilder& t) { t.c.block_frame[0].corner[5] = Node{99}; }},
        {"patch.cycle", "two halfarcs swapped", cube,
         [](TBuilder& t) { std::swap(t.c.patch_arcs[0][0], t.c.patch_arcs[0][1]); }},
        {"patch.cycle", "one halfarc reversed", cube,
         [](TBuilder& t) { t.c.patch_arcs[4][2] = t.c.patch_arcs[4][2].opp(); }},
        {"block.patches", "a halfpatch missing", cube, [](TBuilder& t) { t.c.block_patches[0].pop_back(); }},
        {"block.patches", "a halfpatch twice", cube,
         [](TBuilder& t) { t.c.block_patches[0].push_back(t.c.block_patches[0].front()); }},
        {"block.patches", "the other block's halfpatch", two_cubes,
         [](TBuilder& t) { t.c.block_patches[0].push_back(HalfPatch(Patch{0}, 1)); }},
        {"patch.dirs", "opposite sides not opposite", cube,
         [](TBuilder& t) { t.c.patch_side_dir[0][2] = t.c.patch_side_dir[0][0]; }},
        {"patch.dirs", "adjacent sides parallel", cube,
         [](TBuilder& t) { t.c.patch_side_dir[1][1] = flip(t.c.patch_side_dir[1][0]); }},
        {"patch.dirs", "unset direction", cube, [](TBuilder& t) { t.c.patch_side_dir[5][3] = Dir::none; }},
        {"arc.used", "an arc on no patch", cube, [](TBuilder& t) { t.c.add_arc(Node{0}, Node{7}); }},
        {"node.used", "a node on no arc", cube, [](TBuilder& t) { t.c.add_node(); }},
        {"dead.ref", "a deleted node still ends an arc", cube,
         [](TBuilder& t) { t.c.node_flags[0] |= flag_dead; }},
        {"incidence.up", "a node's halfarc list loses one", cube, [](TBuilder& t) { t.c.node_halfarcs[0].pop_back(); }},
        {"incidence.up", "a cycle edited without rebuild_incidence", cube,
         [](TBuilder& t) { std::swap(t.c.patch_arcs[0], t.c.patch_arcs[1]); }},
        {"arc.dir", "a 5-arc patch's side shifted past its T-node", t_junction,
         [](TBuilder& t) {
             const Patch p = t.patch({0, 0, 0}, {1, 2, 0});
             REQUIRE(t.c.patch_arcs[p.v].size() == 5);
             REQUIRE(t.c.patch_side_begin[p.v] == std::array<std::uint8_t, 4>{0, 1, 2, 4});
             t.c.patch_side_begin[p.v] = {0, 1, 3, 4};
         }},
        {"arc.dir", "a patch's directions rotated (normal kept)", cube,
         [](TBuilder& t) {
             auto& d = t.c.patch_side_dir[2];
             std::rotate(d.begin(), d.begin() + 1, d.end());
         }},
        {"arc.dir", "block 1's +V patch with every direction reversed (normal kept)", two_cubes,
         [](TBuilder& t) {
             // it now runs the arc (1,1,0)-(1,1,1), which block 1 also sees through the shared patch, -W
             const Patch p = t.patch({1, 1, 0}, {2, 1, 1});
             auto& d = t.c.patch_side_dir[p.v];
             std::swap(d[0], d[2]);
             std::swap(d[1], d[3]);
         }},
        {"block.edge", "the 2-arc edge run out of order", t_junction,
         [](TBuilder& t) {
             auto& run = t.c.block_frame[0].edge_arcs[block_edge_index(1, true, false)];
             REQUIRE(run.size() == 2);
             std::swap(run[0], run[1]);
         }},
        {"block.edge", "edge_nodes missing the T-node", t_junction,
         [](TBuilder& t) { t.c.block_frame[0].edge_nodes[block_edge_index(1, true, true)].clear(); }},
        {"block.edge", "a halfarc running -axis", cube,
         [](TBuilder& t) { t.c.block_frame[0].edge_arcs[4][0] = t.c.block_frame[0].edge_arcs[4][0].opp(); }},
        {"block.edge", "corners swapped", cube,
         [](TBuilder& t) { std::swap(t.c.block_frame[0].corner[0], t.c.block_frame[0].corner[7]); }},
        {"block.edge", "an empty run", cube, [](TBuilder& t) { t.c.block_frame[0].edge_arcs[9].clear(); }},
        {"block.side", "a patch on the opposite side", cube,
         [](TBuilder& t) {
             auto& s = t.c.block_frame[0].side_patches;
             s[1].push_back(s[0].front());
             s[0].clear();
         }},
        {"block.side", "a patch listed twice", t_junction,
         [](TBuilder& t) {
             auto& s = t.c.block_frame[0].side_patches[static_cast<int>(Dir::pu)];
             s.push_back(s.front());
         }},
        {"block.tiling", "the T-junction arc missing from side_arcs", t_junction,
         [](TBuilder& t) {
             auto& a = t.c.block_frame[0].side_arcs[static_cast<int>(Dir::pu)];
             REQUIRE(a.size() == 1);
             a.clear();
         }},
        {"block.tiling", "the T-junction arc listed twice", t_junction,
         [](TBuilder& t) {
             auto& a = t.c.block_frame[0].side_arcs[static_cast<int>(Dir::pu)];
             a.push_back(a.front());
         }},
        {"block.tiling", "a side node that is not inside", cube,
         [](TBuilder& t) { t.c.block_frame[0].side_nodes[2].push_back(Node{0}); }},
        {"block.tiling", "a side missing one of its two patches", t_junction,
         [](TBuilder& t) {
             const Patch p = t.patch({1, 1, 0}, {1, 2, 1});
             auto& s = t.c.block_frame[0].side_patches[static_cast<int>(Dir::pu)];
             s.erase(std::find(s.begin(), s.end(), p));  // block.side fires too: its halfpatch is unlisted
         }},
        {"quant.unset", "an arc without length", cube, [](TBuilder& t) { t.c.arc_length[3] = Complex::kUnset; },
         kQuant},
        {"quant.negative", "a negative length", cube, [](TBuilder& t) { t.c.arc_length[3] = -2; }, kQuant},
        {"quant.patch", "one arc longer", cube, [](TBuilder& t) { t.c.arc_length[0] = 2; }, kQuant},
        {"quant.patch", "the T-junction arc longer", t_junction,
         [](TBuilder& t) {
             t.c.arc_length[t.arc({1, 1, 0}, {1, 1, 1}).v] = 3;
         },
         kQuant},
        {"quant.block", "one arc longer", cube, [](TBuilder& t) { t.c.arc_length[0] = 2; }, kQuant},
        {"quant.block", "one arc of a 2-arc edge longer", t_junction,
         [](TBuilder& t) {
             t.c.arc_length[t.arc({1, 0, 0}, {1, 1, 0}).v] = 2;
         },
         kQuant},
        {"zero.arc", "the cube flattened along U", cube, flatten_u, kCollapsed},
        {"zero.patch", "the cube flattened along U", cube, flatten_u, kCollapsed},
        {"zero.block", "the cube flattened along U", cube, flatten_u, kCollapsed},
        {"zero.patch", "the T-junction flattened along W", t_junction, flatten_w, kCollapsed},
    };
}

}  // namespace

TEST_CASE("check_tmesh/hand-built fixtures are valid T-meshes") {
    for (auto* make : {cube, two_cubes, t_junction}) {
        const TBuilder t = make();
        const auto v = check_tmesh(t.c, kCollapsed);
        CHECK_MESSAGE(v.empty(), listing(v));
    }
    const TBuilder t = t_junction();
    CHECK(t.c.n_blocks() == 3);
    CHECK(t.c.n_patches() == 16);
    const BlockFrame& f = t.c.block_frame[0];
    CHECK(f.side_patches[static_cast<int>(Dir::pu)].size() == 2);
    CHECK(f.side_arcs[static_cast<int>(Dir::pu)].size() == 1);
    CHECK(f.edge_arcs[block_edge_index(1, true, false)].size() == 2);
    CHECK(f.edge_nodes[block_edge_index(1, true, true)].size() == 1);
    CHECK(t.c.patch_arcs[t.patch({0, 0, 1}, {1, 2, 1}).v].size() == 5);
    const TBuilder one = cube();
    CHECK(one.c.n_nodes() == 8);
    CHECK(one.c.n_arcs() == 12);
    CHECK(one.c.n_patches() == 6);
}

TEST_CASE("check_tmesh/every rule fires on its mutation") {
    std::set<std::string> covered;
    for (const Mutation& m : mutations()) {
        const std::string rule = m.rule, what = m.what;
        CAPTURE(rule);
        CAPTURE(what);
        TBuilder t = m.fixture();
        const auto before = check_tmesh(t.c, m.opt);
        REQUIRE_MESSAGE(before.empty(), listing(before));
        m.mutate(t);
        const auto all = check_tmesh(t.c, m.opt);
        CHECK_MESSAGE(has_rule(all, m.rule), listing(all));
        TMeshCheckOptions first = m.opt;
        first.all = false;
        CHECK(check_tmesh(t.c, first).size() == 1);
        covered.insert(m.rule);
    }
    for (const char* rule : tmesh_rules()) CHECK_MESSAGE(covered.count(rule), "no mutation makes ", rule, " fire");
}

TEST_CASE("check_tmesh/details name the cells") {
    TBuilder t = cube();
    t.c.arc_length[0] = 2;
    const auto v = check_tmesh(t.c, kQuant);
    REQUIRE(!v.empty());
    CHECK(v.front().rule == "quant.patch");
    // arc 0 is the first arc of patch 0 (side +U): its side 0 now sums to 2, side 2 to 1
    CHECK(v.front().detail == "patch 0: side 0 sum 2 != side 2 sum 1");
    CHECK(first_violation(v) == "quant.patch: patch 0: side 0 sum 2 != side 2 sum 1");
}

TEST_CASE("check_tmesh/quantization rules only on request") {
    TBuilder t = t_junction();
    for (auto& l : t.c.arc_length) l = Complex::kUnset;
    CHECK(check_tmesh(t.c, kAll).empty());
    CHECK(has_rule(check_tmesh(t.c, kQuant), "quant.unset"));
}

TEST_CASE("check_tmesh/a valid quantization with zeros passes until after_collapse") {
    // The cube flattened along U: its 4 U edges have length 0. Valid, but nothing is collapsed yet.
    TBuilder t = cube();
    flatten_u(t);
    const auto quant = check_tmesh(t.c, kQuant);
    CHECK_MESSAGE(quant.empty(), listing(quant));
    const auto v = check_tmesh(t.c, kCollapsed);
    CHECK(has_rule(v, "zero.arc"));
    CHECK(has_rule(v, "zero.patch"));
    CHECK(has_rule(v, "zero.block"));
    CHECK_FALSE(has_rule(v, "quant.patch"));
    // 4 zero arcs, the 4 patches ±V ±W, the one block
    CHECK(std::count_if(v.begin(), v.end(), [](const Violation& x) { return x.rule == "zero.arc"; }) == 4);
    CHECK(std::count_if(v.begin(), v.end(), [](const Violation& x) { return x.rule == "zero.patch"; }) == 4);
    CHECK(std::count_if(v.begin(), v.end(), [](const Violation& x) { return x.rule == "zero.block"; }) == 1);
    TBuilder tj = t_junction();
    flatten_w(tj);
    const auto flat = check_tmesh(tj.c, kQuant);
    CHECK_MESSAGE(flat.empty(), listing(flat));
    CHECK(check_tmesh(tj.c, {.require_quantization = true, .after_collapse = true}).size() == 1);  // stops at the first
}
