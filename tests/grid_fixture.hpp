#pragma once
/// Structured-grid fixtures for the complex builder: n × m × k unit cubes at integer coordinates, each cut
/// into the 6 Kuhn (Freudenthal) tets around its main diagonal, with the identity chart (uvw = position,
/// exact integers), plus helpers that pick wall faces on grid planes; and a ring of k such grids around
/// a common vertical edge, each in its own chart, whose centre edge has valence k (sector_ring).
#include <algorithm>
#include <cmath>
#include <numbers>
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

/// k sectors around the vertical centre edge, each an n × n × h grid of unit cubes of its own chart
/// (s, t, l) in [0, n]² × [0, h], placed in XYZ by (s, t, l) -> s Q_i + t Q_{i+1} + (0, 0, l) with Q_i the
/// unit vector at angle 2πi/k (k >= 3). Sector i's plane t = 0 is sector (i-1)'s plane s = 0 (the seam
/// between them), where the charts are related by a quarter turn about W; around the centre edge the
/// parametric angle sum is k · 90°, so the centre column has valence k (3 and 5: singular; 4: regular,
/// with k non-identity transitions composing to the identity). `hole`: without the cubes touching the
/// centre column (s < 1 and t < 1), so the ring is a solid torus whose chart turns by (4 - k) · 90°.
struct SectorRing {
    int k = 0, n = 0, h = 0;
    TetMesh mesh;
    std::vector<int> tet_sector;  ///< per tet
};

inline SectorRing sector_ring(int k, int n, int h, bool hole = false) {
    SectorRing r;
    r.k = k, r.n = n, r.h = h;
    // Vertex ids: the centre column, then per sector the points with s >= 1 (t = 0 lies on this sector's
    // seam with the previous one and is owned here; s = 0 is owned by the next sector as its t = 0).
    const int col = h + 1, per = n * (n + 1) * col;
    auto vid = [&](int i, int s, int t, int l) -> std::uint32_t {
        if (s == 0 && t == 0) return static_cast<std::uint32_t>(l);
        if (s == 0) return static_cast<std::uint32_t>(col + ((i + 1) % k) * per + ((t - 1) * (n + 1) + 0) * col + l);
        return static_cast<std::uint32_t>(col + i * per + ((s - 1) * (n + 1) + t) * col + l);
    };
    std::vector<Vec3> pos(static_cast<std::size_t>(col + k * per));
    for (int i = 0; i < k; ++i) {
        const double a0 = 2 * std::numbers::pi * i / k, a1 = 2 * std::numbers::pi * (i + 1) / k;
        const Vec3 q0(std::cos(a0), std::sin(a0), 0), q1(std::cos(a1), std::sin(a1), 0);
        for (int s = 0; s <= n; ++s)
            for (int t = 0; t <= n; ++t)
                for (int l = 0; l <= h; ++l) pos[vid(i, s, t, l)] = s * q0 + t * q1 + Vec3(0, 0, l);
    }
    std::vector<std::array<std::uint32_t, 4>> tets;
    std::vector<Vec3> uvw;
    for (int i = 0; i < k; ++i)
        for (int l = 0; l < h; ++l)
            for (int t = 0; t < n; ++t)
                for (int s = 0; s < n; ++s) {
                    if (hole && s == 0 && t == 0) continue;
                    std::array<int, 3> perm{0, 1, 2};
                    do {
                        std::array<int, 3> c{s, t, l};
                        std::array<std::uint32_t, 4> tet{};
                        tet[0] = vid(i, c[0], c[1], c[2]);
                        uvw.emplace_back(c[0], c[1], c[2]);
                        for (int j = 0; j < 3; ++j) {
                            ++c[perm[j]];
                            tet[j + 1] = vid(i, c[0], c[1], c[2]);
                            uvw.emplace_back(c[0], c[1], c[2]);
                        }
                        tets.push_back(tet);
                        r.tet_sector.push_back(i);
                    } while (std::next_permutation(perm.begin(), perm.end()));
                }
    if (hole) {  // the centre column's vertices are unused: drop them (ids shift down by `col`)
        pos.erase(pos.begin(), pos.begin() + col);
        for (auto& t : tets)
            for (auto& v : t) v -= static_cast<std::uint32_t>(col);
    }
    r.mesh = TetMesh::from_arrays(pos, tets, uvw, OrientationPolicy::fix);
    return r;
}

/// The faces of sector ring r on the seams between sectors (chart plane s = 0 of each sector), one
/// half-face each (the lower), increasing.
inline std::vector<HalfFace> seam_faces(const SectorRing& r) {
    std::vector<HalfFace> out;
    const TetMesh& m = r.mesh;
    for (std::uint32_t h = 0; h < 4 * m.tet_capacity(); ++h) {
        const HalfFace x{h};
        const HalfFace o = m.opp(x);
        if (!o.valid() || o.v < h) continue;
        if (r.tet_sector[tet_of(x).v] == r.tet_sector[tet_of(o).v]) continue;
        out.push_back(x);
    }
    return out;
}

/// Concatenation helper for wall lists.
inline std::vector<HalfFace> concat(std::vector<HalfFace> a, const std::vector<HalfFace>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

}  // namespace hexc::fixtures
