#include "param/singular.hpp"

#include <cmath>
#include <numbers>

#include "core/str.hpp"

namespace hexc {

namespace {

/// Dihedral angle at edge (a, b) of the positive tet (a, b, c, d): the angle from the half-plane through
/// c to the one through d, in (0, π). Post: atan2 of |e|·det(e, u, w) and (e×u)·(e×w).
double dihedral(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    const Vec3 e = b - a, u = c - a, w = d - a;
    const Vec3 n1 = e.cross(u), n2 = e.cross(w);
    return std::atan2(e.norm() * e.dot(u.cross(w)), n1.dot(n2));
}

/// The axis of d when exactly one coordinate is non-zero, else -1; `neg` tells its sign.
int exact_axis(const Vec3Q& d, bool& neg) {
    int axis = -1;
    for (int k = 0; k < 3; ++k) {
        if (sgn(d[k]) == 0) continue;
        if (axis >= 0) return -1;
        axis = k;
        neg = sgn(d[k]) < 0;
    }
    return axis;
}

/// The edge's direction a -> b in the chart of the ring's first tet.
Vec3Q ring_dir(std::span<const Vec3Q> uvw, const RingTet& r) {
    const Vec3Q &a = uvw[4 * r.t.v + r.la], &b = uvw[4 * r.t.v + r.lb];
    return {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
}

int quarter_turns_of(double angle) { return static_cast<int>(std::lround(angle / (std::numbers::pi / 2))); }

}  // namespace

double param_angle_sum(const TetMesh& m, Edge e) {
    std::vector<RingTet> ring;
    m.edge_ring(e, ring);
    double sum = 0.0;
    for (const RingTet& r : ring) {
        const Vec3* u = &m.tet_uvw[4 * r.t.v];
        sum += dihedral(u[r.la], u[r.lb], u[r.lc], u[r.ld]);
    }
    return sum;
}

RotId edge_holonomy(const TetMesh& m, const FaceTransitions& tr, Edge e) {
    std::vector<RingTet> ring;
    m.edge_ring(e, ring);
    RotId h = kRotIdentity;
    for (const RingTet& r : ring) h = rot_chain(h, tr.at(hf(r.t, r.lc)).rot);
    return h;
}

SingularEdges find_singular_edges(const TetMesh& m, std::span<const Vec3Q> uvw, const FaceTransitions& tr) {
    SingularEdges out;
    out.edge_index.assign(m.edge_capacity(), 0);
    out.edge_boundary.assign(m.edge_capacity(), 0);
    std::vector<RingTet> ring;
    for (std::uint32_t i = 0; i < m.edge_capacity(); ++i) {
        const Edge e{i};
        if (!m.alive(e)) continue;
        m.edge_ring(e, ring);
        double sum = 0.0;
        RotId hol = kRotIdentity;
        for (const RingTet& r : ring) {
            const Vec3* u = &m.tet_uvw[4 * r.t.v];
            sum += dihedral(u[r.la], u[r.lb], u[r.lc], u[r.ld]);
            hol = rot_chain(hol, tr.at(hf(r.t, r.lc)).rot);
        }
        const bool boundary = m.is_boundary(hf(ring.back().t, ring.back().lc));
        out.edge_boundary[i] = boundary;
        const int index = quarter_turns_of(sum) - (boundary ? 2 : 4);
        if (index == 0 && (boundary || hol == kRotIdentity)) continue;
        const Vec3Q d = ring_dir(uvw, ring.front());
        bool neg = false;
        const int axis = exact_axis(d, neg);
        if (axis < 0)
            throw ParamError(str(edge_name(m, e), ": singular (", boundary ? "boundary, index " : "valence ",
                                 boundary ? index : index + 4, ") but not axis-aligned in the chart of tet ",
                                 ring.front().t.v, " (direction ", to_string(d), ")"));
        if (!boundary) {
            const int q = rot_quarter_turns(hol, axis, neg), want = ((-index) % 4 + 4) % 4;
            if (q != want)
                throw ParamError(str(edge_name(m, e), ": the holonomy ", rot_name(hol),
                                     q < 0 ? " is no rotation about the edge's direction " : " turns by ", q < 0 ? "" : str(q * 90, "° about "),
                                     to_string(d), " but the parametric angle sum ", sum * 180 / std::numbers::pi,
                                     "° means valence ", index + 4));
            ++out.interior;
            out.valence3 += index == -1;
            out.valence5 += index == 1;
        } else {
            out.boundary_90 += index == -1;
            out.boundary_270 += index == 1;
            out.boundary_other += index != -1 && index != 1;
        }
        out.edge_index[i] = static_cast<std::int8_t>(index);
    }
    return out;
}

}  // namespace hexc
