#include "quantize/block_geometry.hpp"

#include <algorithm>
#include <map>

#include "core/str.hpp"

namespace hexc {

namespace {

struct Step {
    Node from, to;
    Arc arc;
    Dir dir;  ///< from -> to, in the block's frame
};

/// Every arc of the block's patches as a step along its side's direction (both ways).
/// `order` receives the nodes by slot (slot 0 = corner 0); the result is indexed by slot.
std::vector<std::vector<Step>> block_steps(const Complex& cx, Block b, std::vector<Node>& order) {
    std::vector<std::vector<Step>> adj;
    std::map<Node, std::uint32_t> slot;
    auto slot_of = [&](Node n) {
        const auto [it, fresh] = slot.try_emplace(n, static_cast<std::uint32_t>(adj.size()));
        if (fresh) order.push_back(n), adj.emplace_back();
        return it->second;
    };
    slot_of(cx.block_frame[b.v].corner[0]);
    for (const HalfPatch hp : cx.block_patches[b.v]) {
        const Patch p = hp.patch();
        for (int k = 0; k < 4; ++k) {
            const Dir d = side_dir_in(cx, p, k, b);
            for (const HalfArc h : cx.patch_side(p, k)) {
                const Node f = cx.halfarc_from(h), t = cx.halfarc_to(h);
                adj[slot_of(f)].push_back({f, t, h.arc(), d});
                adj[slot_of(t)].push_back({t, f, h.arc(), flip(d)});
            }
        }
    }
    return adj;
}

}  // namespace

std::uint32_t BlockNodes::find(Node n) const {
    const auto it = std::lower_bound(index.begin(), index.end(), std::pair(n, std::uint32_t{0}));
    return it != index.end() && it->first == n ? it->second : NONE;
}

BlockNodes block_nodes(const Complex& cx, Block b) {
    BlockNodes bn;
    std::vector<Node> order;  // slot -> node
    const auto adj = block_steps(cx, b, order);
    std::vector<std::uint32_t> entry(order.size(), NONE);  // slot -> entry
    std::map<Node, std::uint32_t> slot;
    for (std::uint32_t i = 0; i < order.size(); ++i) slot.emplace(order[i], i);
    auto slot_of = [&](Node n) { return slot.at(n); };
    entry[0] = 0;
    bn.nodes.push_back(order[0]);
    bn.pos.push_back({0, 0, 0});
    bn.parent.push_back(NONE);
    bn.via.emplace_back();
    bn.via_dir.push_back(Dir::none);
    std::vector<std::uint32_t> slot_at{0};  // entry -> slot
    for (std::uint32_t q = 0; q < bn.nodes.size(); ++q) {
        for (const Step& s : adj[slot_at[q]]) {
            const std::uint32_t ts = slot_of(s.to);
            const IVec3 u = unit(s.dir);
            const std::int64_t l = cx.arc_length[s.arc.v];
            const IVec3 p{bn.pos[q][0] + l * u[0], bn.pos[q][1] + l * u[1], bn.pos[q][2] + l * u[2]};
            if (entry[ts] == NONE) {
                entry[ts] = static_cast<std::uint32_t>(bn.nodes.size());
                bn.nodes.push_back(s.to);
                bn.pos.push_back(p);
                bn.parent.push_back(q);
                bn.via.push_back(s.arc);
                bn.via_dir.push_back(s.dir);
                slot_at.push_back(ts);
            } else if (bn.pos[entry[ts]] != p && bn.inconsistency.empty()) {
                bn.inconsistency = str("block ", b.v, ": arc ", s.arc.v, " of length ", l, " does not join nodes ",
                                       s.from.v, " and ", s.to.v, " along ", to_string(s.dir));
            }
        }
    }
    for (std::uint32_t e = 0; e < bn.nodes.size(); ++e) bn.index.emplace_back(bn.nodes[e], e);
    std::sort(bn.index.begin(), bn.index.end());
    return bn;
}

}  // namespace hexc
