#pragma once
/// Pieces shared by the shift operators' translation units (not part of the public API).
#include "complex/embedding.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc::shift_detail {

/// The toggle of PATCHSHIFT without its checks: every face of c in p leaves p, every other face except
/// local face `exclude_lf` (-1: none) joins p as seen from c's new block, and c moves to p's other block.
/// Pre: c has a face in p, seen from one side; no face of c that joins is in another patch; p interior.
/// Keeps the block anchor of the block c left and p's side-0 anchor, and re-expresses c's parameters in
/// its new block's chart (transport_chart).
void toggle_tet(TetMesh& m, Embedding& emb, Patch p, Tet c, int exclude_lf);

/// Rewrites tet c's four corner parameters into the chart of patch_block[p][1-s] (c is in block s now):
/// corners shared with a neighbour across a face of c in p take that neighbour's values, the others
/// follow by the rotation of the transition (patch_rotation), so the block stays in one chart.
void transport_chart(TetMesh& m, const Embedding& emb, Patch p, int s, Tet c);
/// The same with the neighbour across c's local face lf as the reference (it is already in the chart of
/// patch_block[p][1-s]): for tets that move together, like a dome.
void transport_chart_from(TetMesh& m, const Embedding& emb, Patch p, int s, Tet c, int lf);

/// Whether vertex v lies on no cell but a block: no node, no arc edge, no patch face.
[[nodiscard]] bool free_vertex(const Embedding& emb, Vert v);

}  // namespace hexc::shift_detail
