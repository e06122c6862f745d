#pragma once
/// Complex: the abstract cell complex S = B ∪ P ∪ A ∪ N of paper Sec. 3.1, with the T-mesh structure of
/// Sec. 3.3 (patch sides, block sides/edges/corners, directions) and a quantization (integer arc
/// lengths). The embedding into the tet mesh lives in complex/embedding.hpp.
///
/// Orientation conventions (one, everywhere):
///  - HalfArc 2a+0 runs from arc_node[a][0] to arc_node[a][1]; 2a+1 runs back.
///  - HalfPatch 2p+s is the side of p facing block patch_block[p][s] (NONE outside the domain).
///    patch_arcs[p] is the boundary cycle of halfpatch 2p+0, ordered so that its right-hand normal
///    points OUT of patch_block[p][0] — like the half-faces of that block's tets (core/local.hpp).
///    Halfpatch 2p+1's cycle is the reverse with opposite halfarcs.
///  - Directions are the six signed parametric axes of a block's chart (Dir).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/ids.hpp"
#include "param/rotation.hpp"

namespace hexc {

struct NodeTag {};
struct ArcTag {};
struct PatchTag {};
struct BlockTag {};
using Node = Id<NodeTag>;
using Arc = Id<ArcTag>;
using Patch = Id<PatchTag>;
using Block = Id<BlockTag>;

struct HalfArc {
    std::uint32_t v = NONE;
    constexpr HalfArc() = default;
    constexpr HalfArc(Arc a, bool reversed) : v(2 * a.v + (reversed ? 1u : 0u)) {}
    [[nodiscard]] constexpr Arc arc() const { return Arc{v >> 1}; }
    [[nodiscard]] constexpr bool reversed() const { return v & 1u; }
    [[nodiscard]] constexpr HalfArc opp() const { return HalfArc(arc(), !reversed()); }
    [[nodiscard]] constexpr bool valid() const { return v != NONE; }
    constexpr auto operator<=>(const HalfArc&) const = default;
};

struct HalfPatch {
    std::uint32_t v = NONE;
    constexpr HalfPatch() = default;
    constexpr HalfPatch(Patch p, int side) : v(2 * p.v + static_cast<std::uint32_t>(side)) {}
    [[nodiscard]] constexpr Patch patch() const { return Patch{v >> 1}; }
    [[nodiscard]] constexpr int side() const { return static_cast<int>(v & 1u); }
    [[nodiscard]] constexpr HalfPatch opp() const { return HalfPatch(patch(), 1 - side()); }
    [[nodiscard]] constexpr bool valid() const { return v != NONE; }
    constexpr auto operator<=>(const HalfPatch&) const = default;
};

/// Signed parametric axis: +U -U +V -V +W -W.
enum class Dir : std::uint8_t { pu = 0, mu = 1, pv = 2, mv = 3, pw = 4, mw = 5, none = 0xff };
[[nodiscard]] constexpr int axis(Dir d) { return static_cast<int>(d) >> 1; }
[[nodiscard]] constexpr bool negative(Dir d) { return static_cast<int>(d) & 1; }
[[nodiscard]] constexpr Dir flip(Dir d) { return static_cast<Dir>(static_cast<int>(d) ^ 1); }
[[nodiscard]] constexpr Dir make_dir(int axis, bool neg) { return static_cast<Dir>(2 * axis + (neg ? 1 : 0)); }
[[nodiscard]] const char* to_string(Dir d);
/// R d for a cube rotation (param/rotation.hpp); none stays none.
[[nodiscard]] constexpr Dir rotate(RotId r, Dir d) {
    if (static_cast<int>(d) >= 6) return d;
    int a = -1;
    const bool neg = rot_axis(r, axis(d), negative(d), a);
    return make_dir(a, neg);
}

/// Cell flags (App. B): boundary, feature, singular, critical (must not move / must stay separated).
enum CellFlag : std::uint8_t {
    flag_boundary = 1,
    flag_feature = 2,
    flag_singular = 4,
    flag_critical = 8,
    /// A cell deleted by a collapse (engine/collapse): a tombstone that keeps the other ids stable until
    /// compact_complex renumbers. Dead cells hold no incidences and no embedding image.
    flag_dead = 0x80,
};

/// The T-mesh frame of one block in its own chart. Corner c has bit k set when it is on the + side of
/// axis k. Block edge index: 4*axis + 2*(hi of the lower other axis) + (hi of the higher other axis).
struct BlockFrame {
    std::array<Node, 8> corner;                          ///< corner nodes
    std::array<std::vector<HalfArc>, 12> edge_arcs;      ///< arcs along each block edge, in + axis order
    std::array<std::vector<Patch>, 6> side_patches;      ///< patches tiling side s, whose outward normal is Dir(s)
    std::array<std::vector<Arc>, 6> side_arcs;           ///< T-junction arcs inside a side (not on its edges)
    std::array<std::vector<Node>, 6> side_nodes;         ///< nodes inside a side
    std::array<std::vector<Node>, 12> edge_nodes;        ///< T-nodes strictly inside a block edge
};
[[nodiscard]] constexpr int block_edge_index(int axis, bool hi_lo_other, bool hi_hi_other) {
    return 4 * axis + 2 * (hi_lo_other ? 1 : 0) + (hi_hi_other ? 1 : 0);
}

class Complex {
public:
    // ---- nodes ----
    std::vector<std::uint8_t> node_flags;
    // ---- arcs ----
    std::vector<std::array<Node, 2>> arc_node;  ///< from, to (equal for a loop)
    std::vector<std::uint8_t> arc_flags;
    std::vector<std::int32_t> arc_length;       ///< quantization; kUnset when none
    std::vector<double> arc_param_length;       ///< parametric length (sum of edge lengths in UVW)
    // ---- patches ----
    std::vector<std::vector<HalfArc>> patch_arcs;      ///< boundary cycle of halfpatch 0
    std::vector<std::array<Block, 2>> patch_block;     ///< block of each halfpatch (NONE: outside)
    std::vector<std::array<std::uint8_t, 4>> patch_side_begin;  ///< index in patch_arcs where side k starts
    std::vector<std::array<Dir, 4>> patch_side_dir;    ///< direction of side k in patch_block[p][0]'s frame
    std::vector<std::uint8_t> patch_flags;
    /// The rotation part of the chart transition from patch_block[p][0]'s frame to patch_block[p][1]'s
    /// (a direction d of block 0 is rotate(patch_rotation[p], d) in block 1). The identity for boundary
    /// patches and wherever the two blocks share a chart; the translation part does not matter to the
    /// T-mesh and is not kept.
    std::vector<RotId> patch_rotation;
    // ---- blocks ----
    std::vector<std::vector<HalfPatch>> block_patches; ///< halfpatches facing the block
    std::vector<BlockFrame> block_frame;
    std::vector<std::uint8_t> block_flags;
    // ---- upward incidence (derived from arc_node and patch_arcs: add_* keep it, rebuild_incidence
    //      recomputes it after direct edits; check_tmesh verifies it) ----
    std::vector<std::vector<HalfArc>> node_halfarcs;   ///< halfarcs leaving each node (a loop: both halves)
    std::vector<std::vector<Patch>> arc_patches;       ///< patches whose cycle holds the arc, once per occurrence

    static constexpr std::int32_t kUnset = -1;

    [[nodiscard]] std::uint32_t n_nodes() const { return static_cast<std::uint32_t>(node_flags.size()); }
    [[nodiscard]] std::uint32_t n_arcs() const { return static_cast<std::uint32_t>(arc_node.size()); }
    [[nodiscard]] std::uint32_t n_patches() const { return static_cast<std::uint32_t>(patch_arcs.size()); }
    [[nodiscard]] std::uint32_t n_blocks() const { return static_cast<std::uint32_t>(block_patches.size()); }

    Node add_node(std::uint8_t flags = 0);
    Arc add_arc(Node from, Node to, std::uint8_t flags = 0);
    /// Pre: `cycle` is the closed boundary of halfpatch 0 (see the orientation conventions).
    Patch add_patch(std::vector<HalfArc> cycle, Block b0, Block b1, std::uint8_t flags = 0);
    Block add_block(std::uint8_t flags = 0);

    /// Recomputes node_halfarcs and arc_patches from arc_node and patch_arcs. O(cells + cycle lengths).
    void rebuild_incidence();

    [[nodiscard]] bool alive(Node n) const { return !(node_flags[n.v] & flag_dead); }
    [[nodiscard]] bool alive(Arc a) const { return !(arc_flags[a.v] & flag_dead); }
    [[nodiscard]] bool alive(Patch p) const { return !(patch_flags[p.v] & flag_dead); }
    [[nodiscard]] bool alive(Block b) const { return !(block_flags[b.v] & flag_dead); }
    /// Number of arcs in side k of patch p (sides may be empty in a complex being collapsed: a side of
    /// zero length whose arcs were collapsed).
    [[nodiscard]] std::size_t patch_side_size(Patch p, int k) const;

    [[nodiscard]] Node halfarc_from(HalfArc h) const { return arc_node[h.arc().v][h.reversed() ? 1 : 0]; }
    [[nodiscard]] Node halfarc_to(HalfArc h) const { return arc_node[h.arc().v][h.reversed() ? 0 : 1]; }
    [[nodiscard]] Block halfpatch_block(HalfPatch h) const { return patch_block[h.patch().v][h.side()]; }
    [[nodiscard]] bool is_boundary(Patch p) const {
        return !patch_block[p.v][0].valid() || !patch_block[p.v][1].valid();
    }
    /// Boundary cycle of a halfpatch (halfpatch 1: reversed, opposite halfarcs).
    [[nodiscard]] std::vector<HalfArc> halfpatch_arcs(HalfPatch h) const;
    /// Sum of arc_length over side k of patch p (kUnset if any arc is unset).
    [[nodiscard]] std::int64_t patch_side_length(Patch p, int k) const;
    /// Arcs of side k of patch p, in cycle order.
    [[nodiscard]] std::vector<HalfArc> patch_side(Patch p, int k) const;
};

}  // namespace hexc
