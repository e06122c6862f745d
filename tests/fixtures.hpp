#pragma once
/// Test fixtures: tiny hand-built meshes (the wmtk zoo) and a TetGen ball.
#include <cmath>
#include <numbers>
#include <vector>

#include "mesh/tet_mesh.hpp"
#include "synth/tetgen_shapes.hpp"

namespace hexc::fixtures {

/// One positive tet: (0,0,0) (1,0,0) (0,1,0) (0,0,1).
inline TetMesh single_tet() {
    const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const std::vector<std::array<std::uint32_t, 4>> t = {{0, 1, 2, 3}};
    return TetMesh::from_arrays(p, t);
}

/// k tets around the interior edge (0,0,-1)-(0,0,1) (vertices 0 and 1), ring vertices 2.. on a circle.
inline TetMesh edge_ring(int k) {
    std::vector<Vec3> p = {{0, 0, -1}, {0, 0, 1}};
    for (int i = 0; i < k; ++i) {
        const double a = 2 * std::numbers::pi * i / k;
        p.emplace_back(std::cos(a), std::sin(a), 0.0);
    }
    std::vector<std::array<std::uint32_t, 4>> t;
    for (int i = 0; i < k; ++i)
        t.push_back({0, 1, static_cast<std::uint32_t>(2 + i), static_cast<std::uint32_t>(2 + (i + 1) % k)});
    return TetMesh::from_arrays(p, t, {}, OrientationPolicy::fix);
}

/// k tets in an open fan around the boundary edge (0,0,-1)-(0,0,1): ring vertices on a half circle.
inline TetMesh boundary_fan(int k) {
    std::vector<Vec3> p = {{0, 0, -1}, {0, 0, 1}};
    for (int i = 0; i <= k; ++i) {
        const double a = std::numbers::pi * i / k;
        p.emplace_back(std::cos(a), std::sin(a), 0.0);
    }
    std::vector<std::array<std::uint32_t, 4>> t;
    for (int i = 0; i < k; ++i)
        t.push_back({0, 1, static_cast<std::uint32_t>(2 + i), static_cast<std::uint32_t>(3 + i)});
    return TetMesh::from_arrays(p, t, {}, OrientationPolicy::fix);
}

inline TetMesh tetgen_ball(std::uint32_t tets = 2000) {
    return synth::tetgen_shape({synth::Shape::ball, tets});
}

inline double total_volume6(const TetMesh& m) {
    double v = 0;
    for (std::uint32_t i = 0; i < m.tet_capacity(); ++i)
        if (m.alive(Tet{i})) v += m.volume6(Tet{i});
    return v;
}

}  // namespace hexc::fixtures
