#pragma once
/// write_complex_vtu: an embedded complex as one VTK XML UnstructuredGrid (.vtu, ASCII) for ParaView.
///
/// Points are the live vertices (point data "vert_id": the mesh id). Cells, in this order:
///   dim 3  every live tet                          VTK_TETRA (10)   cell = its block
///   dim 2  every patch face, once (the half-face   VTK_TRIANGLE (5) cell = its patch
///          of halfpatch 2p+0, outward of block 0)
///   dim 1  every arc edge                          VTK_LINE (3)     cell = its arc
///   dim 0  every node vertex                       VTK_VERTEX (1)   cell = its node
/// Cell data (Int32): "dim"; "cell" (the cell id, -1 where the embedding has none); "mesh_id" (tet,
/// half-face, edge or vertex id); "length" (arc_length on dim 1, else -1); "zero" (1 where the cell has
/// zero extent under the quantization: an arc of length 0, a patch with a side summing to 0, a block with
/// an edge run summing to 0; 0 where not, or where lengths are unset). In ParaView, Threshold on "dim"
/// separates the layers.
#include <filesystem>
#include <ostream>

#include "complex/complex.hpp"
#include "complex/embedding.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc::io {

/// Writes the .vtu to `os`.
/// Pre: checked; throws std::invalid_argument before writing anything if emb does not embed cx or a
/// live tet has a dead corner. Malformed cell tables (sides, frames) only turn the "zero" flag off.
/// Cost: O(capacity + output size + Σ cycle and frame lengths).
void write_complex_vtu(std::ostream& os, const TetMesh& m, const Complex& cx, const Embedding& emb);

/// Writes atomically (io/atomic_file.hpp): on failure std::runtime_error naming `path`, no file changed;
/// invalid input throws std::invalid_argument without touching the file system.
void write_complex_vtu(const std::filesystem::path& path, const TetMesh& m, const Complex& cx, const Embedding& emb);

}  // namespace hexc::io
