#include "build/transition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hexc {

namespace {

/// The 24 signed permutations with determinant +1; the identity first (permutations in lexicographic
/// order, sign patterns by bit pattern, so (0 1 2, + + +) comes first).
std::array<Rotation, 24> make_rotations() {
    std::array<Rotation, 24> out{};
    std::array<std::uint8_t, 3> p{0, 1, 2};
    int n = 0;
    do {
        int inversions = 0;
        for (int i = 0; i < 3; ++i)
            for (int j = i + 1; j < 3; ++j) inversions += p[i] > p[j];
        for (int s = 0; s < 8; ++s) {
            int det = inversions % 2 ? -1 : 1;
            Rotation r{p, {1, 1, 1}};
            for (int i = 0; i < 3; ++i)
                if (s >> i & 1) r.sign[i] = -1, det = -det;
            if (det > 0) out[n++] = r;
        }
    } while (std::next_permutation(p.begin(), p.end()));
    return out;
}

/// Corner uvw of tet t at vertex v (Pre: v is a corner of t).
const Vec3& corner_uvw(const TetMesh& m, Tet t, Vert v) { return m.tet_uvw[4 * t.v + m.local_vert(t, v)]; }

}  // namespace

const std::array<Rotation, 24>& cube_rotations() {
    static const std::array<Rotation, 24> table = make_rotations();
    return table;
}

Vec3 Transition::rotate(const Vec3& x) const {
    const Rotation& r = cube_rotations()[rot];
    return {r.sign[0] * x[r.src[0]], r.sign[1] * x[r.src[1]], r.sign[2] * x[r.src[2]]};
}

Vec3 Transition::apply(const Vec3& x) const { return rotate(x) + shift; }

ChartRelation face_chart_relation(const TetMesh& m, HalfFace h) {
    ChartRelation out;
    const HalfFace o = m.opp(h);
    if (!o.valid()) return out;
    const Tet t = tet_of(h), u = tet_of(o);
    const auto v = m.hf_verts(h);
    std::array<Vec3, 3> x, y;
    for (int i = 0; i < 3; ++i) x[i] = corner_uvw(m, t, v[i]), y[i] = corner_uvw(m, u, v[i]);
    if (x == y) {
        out.kind = ChartRelation::identical;
        return out;
    }
    // Best rotation on the two edge vectors, then the translation that matches vertex 0.
    double best = std::numeric_limits<double>::infinity();
    double scale = 0.0;
    for (int i = 1; i < 3; ++i) scale = std::max(scale, (x[i] - x[0]).cwiseAbs().maxCoeff());
    for (std::uint8_t r = 0; r < 24; ++r) {
        Transition tr{r, Vec3::Zero()};
        double res = 0.0;
        for (int i = 1; i < 3; ++i) res += (tr.rotate(x[i] - x[0]) - (y[i] - y[0])).cwiseAbs().sum();
        if (res < best) best = res, out.tr.rot = r;
    }
    out.tr.shift = y[0] - out.tr.rotate(x[0]);
    out.residual = best;
    out.kind = best <= 1e-9 * scale ? ChartRelation::transition : ChartRelation::mismatch;
    return out;
}

}  // namespace hexc
