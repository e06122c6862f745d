#pragma once
/// Built-in shapes tetrahedralized by TetGen: inputs for tests, fuzzers, benchmarks and `demo`.
/// Deterministic: the same arguments give the same mesh.
#include <cstdint>

#include "mesh/tet_mesh.hpp"

namespace hexc::synth {

enum class Shape { box, ball };

struct ShapeOptions {
    Shape shape = Shape::box;
    std::uint32_t target_tets = 10000;  ///< approximate: TetGen's max-volume bound is derived from it
    double radius_edge = 1.414;         ///< TetGen quality bound (-q)
    bool spatial_sort = true;           ///< renumber along a Hilbert curve (mesh/spatial_sort.hpp); false: TetGen's order
};

/// Unit cube [0,1]^3 or unit ball (an icosphere PLC, refined with the tet count). Identity parametrization.
/// Ids follow a Hilbert curve unless opt.spatial_sort is false (TetGen's output order).
/// Throws std::runtime_error if TetGen fails.
[[nodiscard]] TetMesh tetgen_shape(const ShapeOptions& opt);

[[nodiscard]] const char* to_string(Shape s);

}  // namespace hexc::synth
