#pragma once
/// Structured-grid fixture for the complex builder: n × m × k unit cubes at integer coordinates, each cut
/// into the 6 Kuhn (Freudenthal) tets around its main diagonal, with the identity chart (uvw = position,
/// exact integers), plus helpers that pick wall faces on grid planes.
#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "mesh/tet_mesh.hpp"

namespace hexc::fixtures {

struct Grid {
    int n = 0, m = 0, k = 0;  ///< cubes per axis
    TetMesh mesh;
    [[nodiscard]] Vert vert(int i, int j, int l) const {
        return Vert{static_cast<std::uint32_t>(i + (n + 1) * (j + (m + 1) * l))};
    }
};

/// The grid; `keep(i, j, l)` drops cubes (all cubes by default). Pre: every vertex stays used.
/// Tets are numbered cube by cube (i fastest), 6 per kept cube; vertices as Grid::vert.
inline Grid kuhn_grid(int n, int m, int k, const std::function<bool(int, int, int)>& keep = {}) {
    Grid g;
    g.n = n, g.m = m, g.k = k;
    std::vector<Vec3> pos;
    for (int l = 0; l <= k; ++l)
        for (int j = 0; j <= m; ++j)
            for (int i = 0; i <= n; ++i) pos.emplace_back(i, j, l);
    std::vector<std::array<std::uint32_t, 4>> tets;
    for (int l = 0; l < k; ++l)
        for (int j = 0; j < m; ++j)
            for (int i = 0; i < n; ++i) {
                if (keep && !keep(i, j, l)) continue;
                std::array<int, 3> perm{0, 1, 2};
                do {
                    std::array<int, 3> c{i, j, l};
                    std::array<std::uint32_t, 4> t{};
                    t[0] = g.vert(c[0], c[1], c[2]).v;
                    for (int s = 0; s < 3; ++s) {
                        ++c[perm[s]];
                        t[s + 1] = g.vert(c[0], c[1], c[2]).v;
                    }
                    tets.push_back(t);
                } while (std::next_permutation(perm.begin(), perm.end()));
            }
    g.mesh = TetMesh::from_arrays(pos, tets, {}, OrientationPolicy::fix);
    return g;
}

/// One half-face per mesh face lying in the plane {position[axis] == value} whose centroid passes `keep`
/// (every such face by default), in increasing half-face order; the lower half-face of each face.
inline std::vector<HalfFace> plane_faces(const TetMesh& m, int axis, double value,
                                         const std::function<bool(const Vec3&)>& keep = {}) {
    std::vector<HalfFace> out;
    for (std::uint32_t h = 0; h < 4 * m.tet_capacity(); ++h) {
        const HalfFace hf{h};
        if (!m.alive(tet_of(hf))) continue;
        if (m.opp(hf).valid() && m.opp(hf).v < h) continue;
        const auto v = m.hf_verts(hf);
        if (!std::all_of(v.begin(), v.end(), [&](Vert x) { return m.pos(x)[axis] == value; })) continue;
        const Vec3 c = (m.pos(v[0]) + m.pos(v[1]) + m.pos(v[2])) / 3.0;
        if (!keep || keep(c)) out.push_back(hf);
    }
    return out;
}

/// Concatenation helper for wall lists.
inline std::vector<HalfFace> concat(std::vector<HalfFace> a, const std::vector<HalfFace>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

}  // namespace hexc::fixtures
