#pragma once
/// check_embedding: the exhaustive validator of an embedded cell complex (paper Sec. 3.2). O(mesh); never
/// called by operators. Assumes a valid TetMesh (run check_topology first).
///
/// Rules (each violation names the rule, the cell and the mesh element):
///   emb.size            tag channels and counters cover the mesh; anchors cover the complex
///   emb.range           every tag names an existing cell; complex incidences name existing cells
///   emb.dead            no element is tagged with a deleted cell (flag_dead: the collapses' tombstones,
///                       whose other rules are skipped)
///   emb.pair            opposite half-faces carry opposite halfpatches (2p+s / 2p+1-s) or both none
///   emb.counter         vert_arc_edges / vert_patch_faces / edge_patch_faces equal a recount
///   emb.anchor          every anchor is a live element of its cell (node_vert, arc ends, patch, block)
///   surj.tet            every live tet is in a block
///   surj.boundary       every boundary face is in a patch whose outside is the domain's outside
///   inj.face            a face in no patch has one block on both sides
///   inj.edge            an edge in no arc lies in at most one patch and then in exactly two of its faces
///   inj.vertex          a vertex in no node lies on at most one arc (two of its edges) and, if on none,
///                       on at most one patch
///   node.image          each node has exactly one vertex, and the vertex's arc edges are the ends of
///                       exactly the arcs incident to the node
///   arc.path            an arc is a simple path of edges from its first node's vertex to its second's,
///                       through vertices of no other cell; it holds every edge tagged with it
///   patch.side          a half-face of halfpatch 2p+s belongs to a tet of patch_block[p][s]
///   patch.connected     the half-faces of a patch are one edge-connected sheet (flood from the anchor)
///   patch.boundary      the oriented boundary of the patch's half-faces is exactly its halfarc cycle
///                       (structure preservation, as a chain: self-adjacent arcs count twice)
///   patch.manifold      each interior vertex's faces form one closed fan; open-cell Euler characteristic 1
///   block.connected     the tets of a block are face-connected through faces of no patch
///   block.patches       the halfpatches seen from a block's tets are exactly block_patches[b]
///   block.manifold      open-cell Euler characteristic -T + F - E + V = -1 (interior elements only)
#include <vector>

#include "check/check_topology.hpp"
#include "complex/embedding.hpp"

namespace hexc {

/// Returns no violation when the embedding is valid.
[[nodiscard]] std::vector<Violation> check_embedding(const TetMesh& m, const Embedding& emb, CheckOptions opt = {});

}  // namespace hexc
