#include "complex/complex.hpp"

#include <algorithm>

namespace hexc {

const char* to_string(Dir d) {
    switch (d) {
        case Dir::pu: return "+U";
        case Dir::mu: return "-U";
        case Dir::pv: return "+V";
        case Dir::mv: return "-V";
        case Dir::pw: return "+W";
        case Dir::mw: return "-W";
        case Dir::none: return "none";
    }
    return "?";
}

Node Complex::add_node(std::uint8_t flags) {
    node_flags.push_back(flags);
    node_halfarcs.emplace_back();
    return Node{n_nodes() - 1};
}

Arc Complex::add_arc(Node from, Node to, std::uint8_t flags) {
    arc_node.push_back({from, to});
    arc_flags.push_back(flags);
    arc_length.push_back(kUnset);
    arc_param_length.push_back(0.0);
    arc_patches.emplace_back();
    const Arc a{n_arcs() - 1};
    if (from.valid() && from.v < node_halfarcs.size()) node_halfarcs[from.v].emplace_back(a, false);
    if (to.valid() && to.v < node_halfarcs.size()) node_halfarcs[to.v].emplace_back(a, true);
    return a;
}

Patch Complex::add_patch(std::vector<HalfArc> cycle, Block b0, Block b1, std::uint8_t flags) {
    for (const HalfArc h : cycle)
        if (h.arc().v < arc_patches.size()) arc_patches[h.arc().v].push_back(Patch{n_patches()});
    patch_arcs.push_back(std::move(cycle));
    patch_block.push_back({b0, b1});
    patch_side_begin.push_back({0, 0, 0, 0});
    patch_side_dir.push_back({Dir::none, Dir::none, Dir::none, Dir::none});
    patch_flags.push_back(flags);
    patch_rotation.push_back(kRotIdentity);
    return Patch{n_patches() - 1};
}

Block Complex::add_block(std::uint8_t flags) {
    block_patches.emplace_back();
    block_frame.emplace_back();
    block_flags.push_back(flags);
    return Block{n_blocks() - 1};
}

void Complex::rebuild_incidence() {
    node_halfarcs.assign(n_nodes(), {});
    arc_patches.assign(n_arcs(), {});
    for (std::uint32_t a = 0; a < n_arcs(); ++a)
        for (int end = 0; end < 2 && alive(Arc{a}); ++end) {
            const Node n = arc_node[a][end];
            if (n.valid() && n.v < n_nodes()) node_halfarcs[n.v].emplace_back(Arc{a}, end == 1);
        }
    for (std::uint32_t p = 0; p < n_patches(); ++p)
        for (const HalfArc h : patch_arcs[p])
            if (h.arc().v < n_arcs() && alive(Patch{p})) arc_patches[h.arc().v].push_back(Patch{p});
}

std::vector<HalfArc> Complex::halfpatch_arcs(HalfPatch h) const {
    std::vector<HalfArc> c = patch_arcs[h.patch().v];
    if (h.side() == 1) {
        std::reverse(c.begin(), c.end());
        for (auto& x : c) x = x.opp();
    }
    return c;
}

std::size_t Complex::patch_side_size(Patch p, int k) const {
    const std::size_t n = patch_arcs[p.v].size();
    if (n == 0) return 0;
    const auto& b = patch_side_begin[p.v];
    // side k is [b[k], b[k+1]) cyclically; equal begins mean an empty side (the checker verifies that the
    // four sides wind once around the cycle)
    std::size_t len = (b[(k + 1) % 4] + n - b[k] % n) % n;
    if (len == 0) {
        bool all_equal = true;
        for (int j = 0; j < 4; ++j) all_equal = all_equal && b[j] % n == b[k] % n;
        if (all_equal && k == 0) len = n;  // NB: malformed (or a one-sided cycle); keeps patch_side total
    }
    return len;
}

std::vector<HalfArc> Complex::patch_side(Patch p, int k) const {
    const auto& c = patch_arcs[p.v];
    std::vector<HalfArc> out;
    const std::size_t n = c.size(), len = patch_side_size(p, k);
    for (std::size_t i = 0; i < len; ++i) out.push_back(c[(patch_side_begin[p.v][k] + i) % n]);
    return out;
}

std::int64_t Complex::patch_side_length(Patch p, int k) const {
    std::int64_t s = 0;
    for (const HalfArc h : patch_side(p, k)) {
        const std::int32_t l = arc_length[h.arc().v];
        if (l == kUnset) return kUnset;
        s += l;
    }
    return s;
}

}  // namespace hexc
