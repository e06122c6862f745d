#include "mesh/subdivide.hpp"

#include <algorithm>
#include <stdexcept>

#include "core/predicates.hpp"
#include "core/str.hpp"

namespace hexc {

namespace subdiv {

namespace {

using Points = std::array<std::array<std::array<std::uint8_t, 4>, 8>, 3>;
using Faces = std::array<std::array<std::array<ChildFace, 4>, 4>, 3>;
using SubTris = std::array<std::array<std::array<std::uint8_t, 3>, 4>, 4>;
using IVec = std::array<int, 3>;

/// Point p of the reference tet (0,0,0), (2,0,0), (0,2,0), (0,0,2) — doubled so midpoints are integers.
constexpr IVec ref_point(int p) {
    constexpr std::array<IVec, 4> corner{{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 2}}};
    if (p < 4) return corner[static_cast<std::size_t>(p)];
    const auto& e = local::edge_vert[static_cast<std::size_t>(p - 4)];
    const IVec a = corner[e[0]], b = corner[e[1]];
    return {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
}

constexpr int ref_orient(const std::array<std::uint8_t, 4>& q) {
    const IVec a = ref_point(q[0]), b = ref_point(q[1]), c = ref_point(q[2]), d = ref_point(q[3]);
    const IVec u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{c[0] - a[0], c[1] - a[1], c[2] - a[2]},
        w{d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    const int det =
        u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0]);
    return (det > 0) - (det < 0);
}

constexpr std::uint8_t mid(int a, int b) {
    return static_cast<std::uint8_t>(4 + local::edge_of[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)]);
}

/// Pre: a and b are edge midpoints (4..9). True iff their edges share a vertex (octahedron neighbours).
constexpr bool adjacent(int a, int b) {
    return a != b && a - 4 != 5 - (b - 4);
}

constexpr Points make_points() {
    Points t{};
    for (int d = 0; d < 3; ++d) {
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) t[d][i][j] = j == i ? static_cast<std::uint8_t>(i) : mid(i, j);
        // The equator: the four midpoints off the diagonal, in cyclic order (neighbours share a vertex).
        const int p = 4 + d, q = 4 + 5 - d;
        std::array<int, 4> ring{};
        int n = 0;
        for (int k = 4; k < 10; ++k)
            if (k != p && k != q) ring[static_cast<std::size_t>(n++)] = k;
        if (!adjacent(ring[0], ring[1])) std::swap(ring[1], ring[2]);
        if (!adjacent(ring[1], ring[2])) std::swap(ring[2], ring[3]);
        for (int i = 0; i < 4; ++i) {
            std::array<std::uint8_t, 4> c{static_cast<std::uint8_t>(p), static_cast<std::uint8_t>(q),
                                          static_cast<std::uint8_t>(ring[static_cast<std::size_t>(i)]),
                                          static_cast<std::uint8_t>(ring[static_cast<std::size_t>((i + 1) % 4)])};
            if (ref_orient(c) < 0) std::swap(c[2], c[3]);
            t[d][4 + i] = c;
        }
    }
    return t;
}

constexpr Points points_table = make_points();

constexpr bool all_positive(const Points& t) {
    for (const auto& d : t)
        for (const auto& c : d)
            if (ref_orient(c) <= 0) return false;
    return true;
}
static_assert(all_positive(points_table), "every child of the 1:8 split is positive on the reference tet");

constexpr SubTris make_sub_triangles() {
    SubTris s{};
    for (int lf = 0; lf < 4; ++lf) {
        const auto& f = local::face_vert[static_cast<std::size_t>(lf)];
        for (int j = 0; j < 3; ++j) {
            const int a = f[static_cast<std::size_t>(j)], b = f[static_cast<std::size_t>((j + 1) % 3)],
                      c = f[static_cast<std::size_t>((j + 2) % 3)];
            // corner triangle at a, rotated so that it starts at position j of the cycle: (a, m_ab, m_ca)
            std::array<std::uint8_t, 3> tri{static_cast<std::uint8_t>(a), mid(a, b), mid(c, a)};
            s[lf][j] = tri;
        }
        s[lf][3] = {mid(f[0], f[1]), mid(f[1], f[2]), mid(f[2], f[0])};
    }
    return s;
}

constexpr SubTris sub_triangle_table = make_sub_triangles();

constexpr Faces make_faces() {
    Faces t{};
    for (int d = 0; d < 3; ++d)
        for (int lf = 0; lf < 4; ++lf) {
            for (int s = 0; s < 3; ++s)
                t[d][lf][s] = {local::face_vert[static_cast<std::size_t>(lf)][static_cast<std::size_t>(s)],
                               static_cast<std::uint8_t>(lf)};
            // The middle triangle lies in the one octahedron child holding all three of its midpoints.
            const auto& m = sub_triangle_table[lf][3];
            for (int c = 4; c < 8; ++c) {
                const auto& q = points_table[d][c];
                int off = -1, hits = 0;
                for (int i = 0; i < 4; ++i) {
                    const bool in = q[i] == m[0] || q[i] == m[1] || q[i] == m[2];
                    hits += in;
                    if (!in) off = i;
                }
                if (hits == 3) t[d][lf][3] = {static_cast<std::uint8_t>(c), static_cast<std::uint8_t>(off)};
            }
        }
    return t;
}

constexpr Faces faces_table = make_faces();

}  // namespace

const Points& child_points() {
    return points_table;
}
const Faces& child_faces() {
    return faces_table;
}
const SubTris& sub_triangle_points() {
    return sub_triangle_table;
}

}  // namespace subdiv

namespace {

/// The ten points of parent t (corners, then midpoints of local edges 0..5) in XYZ.
std::array<Vec3, 10> parent_points(const TetMesh& m, const std::vector<Vec3>& pos, Tet t) {
    std::array<Vec3, 10> p;
    for (int i = 0; i < 4; ++i) p[static_cast<std::size_t>(i)] = pos[m.vert(t, i).v];
    for (int k = 0; k < 6; ++k) p[static_cast<std::size_t>(4 + k)] = pos[m.n_verts() + m.edge(t, k).v];
    return p;
}

bool positive(const std::array<Vec3, 10>& p, const std::array<std::uint8_t, 4>& c) {
    return orient3d(p[c[0]], p[c[1]], p[c[2]], p[c[3]]) > 0;
}

/// The diagonal of t: the shortest whose octahedron children are all positive on the rounded midpoints;
/// ties to the lowest index. -1 when none is. O(1).
int choose_diagonal(const std::array<Vec3, 10>& p) {
    std::array<std::pair<double, int>, 3> by_length;
    for (int d = 0; d < 3; ++d) by_length[static_cast<std::size_t>(d)] = {(p[4 + d] - p[4 + 5 - d]).squaredNorm(), d};
    std::sort(by_length.begin(), by_length.end());  // pairs: ties broken by d
    const auto& table = subdiv::child_points();
    for (const auto& [len, d] : by_length) {
        bool ok = true;
        for (int c = 4; c < 8 && ok; ++c)
            ok = positive(p, table[static_cast<std::size_t>(d)][static_cast<std::size_t>(c)]);
        if (ok) return d;
    }
    return -1;
}

}  // namespace

Subdivision subdivide_1to8(const TetMesh& m) {
    if (m.tet_capacity() != m.n_tets() || m.vert_capacity() != m.n_verts() || m.edge_capacity() != m.n_edges())
        throw std::invalid_argument("subdivide_1to8: the mesh has dead elements; compact() it first");
    const std::uint64_t nt = m.n_tets(), nv = m.n_verts(), ne = m.n_edges();
    if (8 * nt > (NONE - 3) / 4 || nv + ne >= NONE)
        throw std::invalid_argument(str("subdivide_1to8: ", nt, " tets give ", 8 * nt,
                                        " children, more than the 32-bit half-face ids allow (", (NONE - 3) / 4, ")"));
    Subdivision s;
    s.n_parent_verts = m.n_verts();
    std::vector<Vec3> pos(m.vert_pos.begin(), m.vert_pos.end());
    pos.reserve(nv + ne);
    for (std::uint32_t e = 0; e < ne; ++e)
        pos.push_back((m.pos(m.edge_v(Edge{e}, 0)) + m.pos(m.edge_v(Edge{e}, 1))) * 0.5);

    const auto& table = subdiv::child_points();
    std::vector<std::array<std::uint32_t, 4>> tets(8 * nt);
    s.diagonal.resize(nt);
    for (std::uint32_t t = 0; t < nt; ++t) {
        const std::array<Vec3, 10> p = parent_points(m, pos, Tet{t});
        const int d = choose_diagonal(p);
        if (d < 0)
            throw MeshError(str("tet ", t, ": every diagonal of its 1:8 split gives a flat or inverted child in XYZ ",
                                "after rounding the midpoints (a near-degenerate tet)"));
        s.n_diagonal_fallbacks +=
            (p[4 + d] - p[4 + 5 - d]).squaredNorm() >
            std::min({(p[4] - p[9]).squaredNorm(), (p[5] - p[8]).squaredNorm(), (p[6] - p[7]).squaredNorm()});
        s.diagonal[t] = static_cast<std::uint8_t>(d);
        std::array<std::uint32_t, 10> id;
        for (int i = 0; i < 4; ++i) id[static_cast<std::size_t>(i)] = m.vert(Tet{t}, i).v;
        for (int k = 0; k < 6; ++k) id[static_cast<std::size_t>(4 + k)] = m.n_verts() + m.edge(Tet{t}, k).v;
        for (int c = 0; c < 8; ++c) {
            const auto& q = table[static_cast<std::size_t>(d)][static_cast<std::size_t>(c)];
            if (c < 4 && !positive(p, q))
                throw MeshError(str("tet ", t, ": its corner child ", c, " is flat or inverted in XYZ after rounding ",
                                    "the midpoints (a near-degenerate tet)"));
            tets[8 * t + static_cast<std::uint32_t>(c)] = {id[q[0]], id[q[1]], id[q[2]], id[q[3]]};
        }
    }
    // Identity charts first (no uvw copy held twice), then the parents' charts written in place.
    s.mesh = TetMesh::from_arrays(pos, tets, {}, OrientationPolicy::reject);
    std::vector<std::array<std::uint32_t, 4>>().swap(tets);
    for (std::uint32_t t = 0; t < nt; ++t) {
        std::array<Vec3, 10> u;
        for (int i = 0; i < 4; ++i) u[static_cast<std::size_t>(i)] = m.tet_uvw[4 * t + static_cast<std::uint32_t>(i)];
        for (int k = 0; k < 6; ++k) {
            const auto& e = local::edge_vert[static_cast<std::size_t>(k)];
            u[static_cast<std::size_t>(4 + k)] = (u[e[0]] + u[e[1]]) * 0.5;
        }
        const auto& rows = table[s.diagonal[t]];
        for (int c = 0; c < 8; ++c)
            for (int i = 0; i < 4; ++i)
                s.mesh.tet_uvw[4 * (8 * t + static_cast<std::uint32_t>(c)) + static_cast<std::uint32_t>(i)] =
                    u[rows[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)]];
    }
    return s;
}

}  // namespace hexc
