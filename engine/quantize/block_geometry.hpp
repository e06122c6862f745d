#pragma once
/// The integer geometry a quantization gives one block: the block is the box [0, L_u] x [0, L_v] x [0, L_w]
/// of its own chart, corner 0 at the origin, and every node on its boundary gets integer coordinates by
/// walking the arcs of the block's patches (an arc on side k of a patch runs along that side's direction,
/// length arc_length). Shared by the separation check and the quantizer's cuts.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "complex/complex.hpp"

namespace hexc {

using IVec3 = std::array<std::int64_t, 3>;

/// Unit step along d.
[[nodiscard]] inline IVec3 unit(Dir d) {
    IVec3 u{0, 0, 0};
    u[axis(d)] = negative(d) ? -1 : 1;
    return u;
}

/// Direction of side k of patch p in block b's frame. Pre: b is one of p's blocks.
[[nodiscard]] inline Dir side_dir_in(const Complex& cx, Patch p, int k, Block b) {
    const Dir d = cx.patch_side_dir[p.v][k];
    return cx.patch_block[p.v][0] == b ? d : rotate(cx.patch_rotation[p.v], d);
}

/// The nodes on one block's boundary with their integer positions, as a spanning tree from corner 0 (a
/// breadth-first search over the arcs of the block's patches, in block_patches order: deterministic).
struct BlockNodes {
    std::vector<Node> nodes;      ///< search order; nodes[0] = corner 0
    std::vector<IVec3> pos;       ///< per entry
    std::vector<std::uint32_t> parent;  ///< entry it was reached from (NONE for corner 0)
    std::vector<Arc> via;         ///< arc walked from the parent
    std::vector<Dir> via_dir;     ///< direction of that step in the block's frame
    std::string inconsistency;    ///< empty when every arc of the block agrees with the positions

    /// Entry of node n, or NONE. O(log n) (sorted index).
    [[nodiscard]] std::uint32_t find(Node n) const;
    [[nodiscard]] const IVec3& at(Node n) const { return pos[find(n)]; }

    std::vector<std::pair<Node, std::uint32_t>> index;  ///< sorted (node, entry)
};

/// Pre: every arc_length of the block's arcs is set and non-negative; b is not self-adjacent.
/// Post: inconsistency names an arc whose ends disagree with its length (only for invalid quantizations).
/// Cost: O(arcs of the block's patches · log).
[[nodiscard]] BlockNodes block_nodes(const Complex& cx, Block b);

}  // namespace hexc
