#include "param/charts.hpp"

#include <bit>
#include <cmath>
#include <limits>

#include "core/str.hpp"

namespace hexc {

std::vector<Vec3Q> exact_charts(const TetMesh& m, std::span<const Vec3Q> exact) {
    const std::size_t n = 4 * std::size_t{m.tet_capacity()};
    if (!exact.empty()) {
        if (exact.size() != n)
            throw ParamError(str("exact charts: ", exact.size(), " corner values for ", m.tet_capacity(),
                                 " tet slots (4 per tet expected)"));
        return {exact.begin(), exact.end()};
    }
    std::vector<Vec3Q> out(n);
    for (std::size_t i = 0; i < n && i < m.tet_uvw.size(); ++i)
        for (int k = 0; k < 3; ++k) out[i][k] = m.tet_uvw[i][k];
    return out;
}

double round_to_double(const mpq_class& q) {
    const double d = q.get_d();  // |d| <= |q| < |d| + 1 ulp
    const mpq_class dq(d);
    if (dq == q) return d;
    const double up = std::nextafter(d, q > 0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity());
    if (!std::isfinite(up)) return d;
    const mpq_class lo = abs(q - dq), hi = abs(mpq_class(up) - q);
    if (lo != hi) return lo < hi ? d : up;
    return (std::bit_cast<std::uint64_t>(d) & 1u) == 0 ? d : up;  // a tie: the even mantissa
}

Vec3 round_to_double(const Vec3Q& x) { return {round_to_double(x[0]), round_to_double(x[1]), round_to_double(x[2])}; }

std::string face_name(const TetMesh& m, HalfFace h) {
    const auto v = m.hf_verts(h);
    return str("tet ", tet_of(h).v, " face ", lf_of(h), " (vertices ", v[0].v, ' ', v[1].v, ' ', v[2].v, ')');
}

std::string edge_name(const TetMesh& m, Edge e) {
    return str("edge ", e.v, " (vertices ", m.edge_v(e, 0).v, ' ', m.edge_v(e, 1).v, ')');
}

std::array<Vec3Q, 3> face_uvw(const TetMesh& m, std::span<const Vec3Q> uvw, HalfFace h, Tet t) {
    const auto v = m.hf_verts(h);
    std::array<Vec3Q, 3> out;
    for (int i = 0; i < 3; ++i) out[i] = uvw[4 * t.v + m.local_vert(t, v[i])];
    return out;
}

bool same_face_uvw(const TetMesh& m, std::span<const Vec3Q> uvw, HalfFace h, Tet t, Tet u) {
    for (const Vert v : m.hf_verts(h))
        if (uvw[4 * t.v + m.local_vert(t, v)] != uvw[4 * u.v + m.local_vert(u, v)]) return false;
    return true;
}

FaceTransitions face_transitions(const TetMesh& m, std::span<const Vec3Q> uvw) {
    FaceTransitions out;
    out.hf_index_.assign(4 * std::size_t{m.tet_capacity()}, NONE);
    for (std::uint32_t h = 0; h < 4 * m.tet_capacity(); ++h) {
        const HalfFace x{h};
        const HalfFace o = m.opp(x);
        if (!m.alive(tet_of(x)) || !o.valid() || o.v < h) continue;
        if (same_face_uvw(m, uvw, x, tet_of(x), tet_of(o))) continue;
        const auto a = face_uvw(m, uvw, x, tet_of(x)), b = face_uvw(m, uvw, x, tet_of(o));
        const auto tr = fit_transition(a, b);
        if (!tr)
            throw ParamError(str(face_name(m, x), ": the charts of tets ", tet_of(x).v, " and ", tet_of(o).v,
                                 " disagree across the face and no cube rotation + translation relates them exactly (",
                                 to_string(a[0]), ' ', to_string(a[1]), ' ', to_string(a[2]), " vs ", to_string(b[0]), ' ',
                                 to_string(b[1]), ' ', to_string(b[2]), ')'));
        out.hf_index_[h] = static_cast<std::uint32_t>(out.list_.size());
        out.list_.push_back(*tr);
        out.hf_index_[o.v] = static_cast<std::uint32_t>(out.list_.size());
        out.list_.push_back(inverse(*tr));
        out.faces_.push_back(x);
    }
    return out;
}

}  // namespace hexc
