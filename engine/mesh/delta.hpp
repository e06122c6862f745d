#pragma once
/// MeshDelta: the complete record of one committed local operation, handed to MeshListener::on_change.
/// It is enough to keep any per-element data in sync without searching (see mesh/tags.hpp):
///  - a split lists, for every half-face and edge it (re)wrote, which old element it lies in (or none);
///  - a collapse lists what it glued and merged, and what it freed;
///  - a flip lists each new tet with a parent of the cavity (tet_from), each outer half-face with the old
///    half-face of the same face (hf_from), the cavity's inner half-faces (hf_fresh), the new edge of a 2-3
///    flip (edge_fresh), and the tet and edge a 3-2 flip freed (tets_freed, edges_freed).
/// Ids in `*_from` sources name elements as they were *before* the operation; a listener must read all
/// sources before writing any destination, because a slot may be both (a tet id is reused by a child).
#include <cstdint>
#include <utility>
#include <vector>

#include "core/ids.hpp"

namespace hexc {

/// flip_23 / flip_32: a face swap (two tets -> three around a new edge) and an edge removal (the three
/// tets around an edge -> two); both rewrite a cavity whose outer faces, edges and vertices are kept.
enum class MeshOp : std::uint8_t { none, split_tet, split_face, split_edge, collapse_edge, flip_23, flip_32 };

struct MeshDelta {
    MeshOp op = MeshOp::none;
    Vert new_vert;                                      ///< splits: the inserted vertex
    Vert removed_vert, kept_vert;                       ///< collapse: `from` (freed) and `to`
    std::vector<std::pair<Tet, Tet>> tet_from;          ///< (child, parent): every tet written by a split
    std::vector<std::pair<HalfFace, HalfFace>> hf_from; ///< (dst, src): dst lies in (or is) old face src
    std::vector<HalfFace> hf_fresh;                     ///< new half-faces inside a parent tet: no old face
    std::vector<std::pair<Edge, Edge>> edge_from;       ///< (dst, src): dst lies on old edge src
    std::vector<Edge> edge_fresh;                       ///< new edges lying on no old edge
    /// collapse: half-faces that became opposite; .first was the face containing `to` (stationary side),
    /// .second the one containing `from` (moved onto it). NONE on a side marks the boundary.
    std::vector<std::pair<HalfFace, HalfFace>> hf_glued;
    std::vector<std::pair<Edge, Edge>> edge_merged;     ///< collapse: (freed edge (from,c), kept edge (to,c))
    std::vector<Tet> tets_freed;                        ///< collapse: the ring tets, in ring order
    std::vector<Edge> edges_freed;                      ///< includes the collapsed edge itself
    /// collapse: what each freed ring tet (from, to, c, d) held, in the order of tets_freed and hf_glued,
    /// so listeners can update incidence counts. Half-face ids name the freed tet's own half-faces, whose
    /// per-element data the listener still has (it has not processed the delta yet).
    struct RingRecord {
        Vert c, d;
        HalfFace opp_c, opp_d;        ///< faces (from, to, d) and (from, to, c)
        HalfFace opp_from, opp_to;    ///< faces (to, c, d) -> glued .first; (from, c, d) -> glued .second
        Edge from_c, to_c, from_d, to_d, cd;
    };
    std::vector<RingRecord> ring;
    bool ring_open = false;  ///< collapse: the edge was on the boundary; ring[0]'s face opp_d is a boundary face

    void clear(MeshOp o) {
        op = o;
        new_vert = removed_vert = kept_vert = Vert{};
        tet_from.clear();
        hf_from.clear();
        hf_fresh.clear();
        edge_from.clear();
        edge_fresh.clear();
        hf_glued.clear();
        edge_merged.clear();
        tets_freed.clear();
        edges_freed.clear();
        ring.clear();
        ring_open = false;
    }
};

}  // namespace hexc
