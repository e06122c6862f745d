#pragma once
/// TagChannels: per-element integer tags (one per tet, half-face, edge, vertex) kept in sync with the
/// mesh through MeshListener. This is the mechanism the inverse embedding (tet_block, hf_patch,
/// edge_arc, vert_node) rides on: children inherit their parent's tag, elements created inside a
/// parent of higher dimension get NONE, collapses merge.
///
/// Rules, per MeshDelta:
///  - tet_from (child, parent): child takes parent's tag.
///  - hf_from (dst, src): dst takes src's tag; hf_fresh: NONE. (Both sides of a face are listed.)
///  - edge_from (dst, src): dst takes src's tag; edge_fresh: NONE. New vertices: NONE.
///  - collapse: a glued face takes the stationary side's tag if set, else the moving side's, on both
///    sides; a merged edge keeps its tag if set, else takes the freed edge's. Freed elements: NONE.
/// Conflicting tags on a merge are the veto's business (the embedding forbids such collapses).
///
/// Paired half-face mode (the embedding's halfpatches): opposite half-faces carry values that differ in
/// the lowest bit (2p and 2p+1), so a glued face gets t on one side and t ^ 1 on the other. The glued face
/// takes the tag of the ring tet's face (to, c, d) if set, else of (from, c, d), read from the freed ring
/// tet's own half-faces (MeshDelta::ring), so a boundary face's tag survives when its face moves.
#include <cstdint>
#include <vector>

#include "mesh/tet_mesh.hpp"

namespace hexc {

class TagChannels final : public MeshListener {
public:
    std::vector<std::uint32_t> tet, hf, edge, vert;

    /// Sizes every channel to the mesh's capacity, all NONE.
    explicit TagChannels(const TetMesh& m, bool paired_hf = false);

    void on_change(const TetMesh& m, const MeshDelta& d) override;
    void on_compact(const TetMesh& m, const Compaction& c) override;
    /// Grows every channel to the mesh's capacity (new slots NONE).
    void fit(const TetMesh& m);

private:
    bool paired_hf_;
    std::vector<std::uint32_t> tmp_;
};

}  // namespace hexc
