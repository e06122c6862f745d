#pragma once
/// Start meshes for the mesh fuzzers: TetGen shapes and a few hand-made ones whose boundary cases
/// (every vertex on the boundary, closed rings, coplanar grid points) the TetGen shapes rarely reach.
#include <cstdint>
#include <string>

#include "mesh/tet_mesh.hpp"

namespace hexc::fuzz {

/// One positive tet.
[[nodiscard]] TetMesh single_tet();
/// Two tets sharing one face.
[[nodiscard]] TetMesh two_tets();
/// k >= 3 tets around the interior edge (0,0,-1)-(0,0,1); a closed ring, all vertices on the boundary.
[[nodiscard]] TetMesh edge_ring(int k);
/// k >= 1 tets in an open fan around the boundary edge (0,0,-1)-(0,0,1).
[[nodiscard]] TetMesh boundary_fan(int k);
/// The n x n x n unit-cube grid, each cube cut into 6 Kuhn tets along its (0,0,0)-(1,1,1) diagonal.
/// Many coplanar and collinear vertex sets: the exact orientation fallback gets exercised.
[[nodiscard]] TetMesh kuhn_grid(int n);

/// The libFuzzer entry's start mesh for a selector byte (built once per selector, then shared).
/// `name` receives a short description such as "tetgen box 312 tets".
[[nodiscard]] const TetMesh& start_mesh(std::uint8_t selector, std::string* name = nullptr);

}  // namespace hexc::fuzz
