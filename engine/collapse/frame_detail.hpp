#pragma once
/// Pieces of the T-mesh frame updates shared by the collapses (connectivity.cpp) and the bisections
/// (bisect.cpp, block_bisect.cpp); not part of the public API.
#include <initializer_list>
#include <string>
#include <vector>

#include "complex/complex.hpp"
#include "mesh/tet_mesh.hpp"
#include "shift/shift.hpp"

namespace hexc::collapse::detail {

/// The blocks whose frames may name the given nodes or arcs ending at them: the blocks of the patches of
/// every arc at the nodes. Sorted, unique, valid ids.
[[nodiscard]] std::vector<Block> blocks_around_nodes(const Complex& cx, std::initializer_list<Node> nodes);

/// Restores the frame's derived lists after cells were merged or split: T-nodes of an edge run that
/// became its corner leave edge_nodes, side nodes that are corners or on an edge leave side_nodes, side
/// arcs that are on an edge run leave side_arcs; every list is sorted and loses repeats.
void normalize_frame(BlockFrame& f, const Complex& cx);

/// Splits each edge of `edges` (repeats dropped) at its midpoint, counting the splits in st and pushing the
/// new vertices to dirty (the bisections' refinement). Returns "" or "splitting <what> failed: <why>".
[[nodiscard]] std::string split_edges_at_middle(TetMesh& m, std::vector<Edge> edges, ShiftStats& st, DirtyVerts& dirty,
                                                const std::string& what);

}  // namespace hexc::collapse::detail
