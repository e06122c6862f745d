#pragma once
/// Hex mesh writers: Medit `.mesh` (MeshVersionFormatted 2, 1-based; Vertices ref = the vertex cell's
/// CellFlag bits, Quadrilaterals = boundary and feature patch quads with ref = patch id + 1, Hexahedra ref
/// = block id + 1), VTK XML `.vtu` (hexes and the boundary/feature patch quads, cell arrays dim, block,
/// patch, boundary, feature, scaled_jacobian; point arrays cell_dim, cell, boundary, feature), and
/// OpenVolumeMesh ASCII `.ovm` (vertices, edges, faces by half-edges, cells by half-faces whose normals
/// point into the cell, OVM's convention). Vertex order of a hex: VTK's, which Medit shares.
/// Every file is written atomically (io/atomic_file.hpp); same mesh, same bytes.
#include <filesystem>
#include <ostream>

#include "complex/complex.hpp"
#include "hex/hex_mesh.hpp"

namespace hexc::io {

void write_hex_medit(std::ostream& os, const hex::HexMesh& h);
void write_hex_vtu(std::ostream& os, const hex::HexMesh& h);
void write_hex_ovm(std::ostream& os, const hex::HexMesh& h);

/// By the extension of `path`: .mesh, .vtu or .ovm. Throws std::invalid_argument for another extension
/// (before touching the file system), std::runtime_error if the file cannot be written.
void write_hex_mesh(const std::filesystem::path& path, const hex::HexMesh& h);

}  // namespace hexc::io
