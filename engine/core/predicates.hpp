#pragma once
/// Robust geometric predicates: a floating-point filter with an exact GMP fallback.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

#include <cmath>

namespace hexc {

using Vec3 = Eigen::Vector3d;

namespace detail {

/// Shewchuk's static filter (errboundA) on the differences to a; see "Adaptive Precision Floating-Point
/// Arithmetic and Fast Robust Geometric Predicates" (1997), written here from the published bound.
/// Returns the sign when the double determinant decides it, 0 when it does not (then orient3d decides
/// exactly). Inline because the mesh operations call it several times per operation.
[[nodiscard]] inline int orient3d_filter(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    const double bx = b[0] - a[0], by = b[1] - a[1], bz = b[2] - a[2];
    const double cx = c[0] - a[0], cy = c[1] - a[1], cz = c[2] - a[2];
    const double dx = d[0] - a[0], dy = d[1] - a[1], dz = d[2] - a[2];
    const double m1 = cy * dz - cz * dy, m2 = cx * dz - cz * dx, m3 = cx * dy - cy * dx;
    const double det = bx * m1 - by * m2 + bz * m3;
    const double perm = std::abs(bx) * (std::abs(cy * dz) + std::abs(cz * dy)) +
                        std::abs(by) * (std::abs(cx * dz) + std::abs(cz * dx)) +
                        std::abs(bz) * (std::abs(cx * dy) + std::abs(cy * dx));
    constexpr double eps = 1.1102230246251565e-16;  // 2^-53
    constexpr double bound = (7.0 + 56.0 * eps) * eps;
    // The bound assumes no overflow and no underflow: outside that range decide exactly.
    constexpr double tiny = 1e-280;
    if (std::isfinite(perm) && perm > tiny) {
        if (det > bound * perm) return 1;
        if (-det > bound * perm) return -1;
    }
    return 0;
}

/// The undecided case of orient3d: 0 for non-finite input, else the exact GMP sign.
[[nodiscard]] int orient3d_exact_sign(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

}  // namespace detail

/// Sign of det(b-a, c-a, d-a): +1 when (a,b,c,d) is a positively oriented tet, 0 when coplanar, -1 when
/// inverted. Exact for all finite inputs (also where products over- or underflow); 0 for non-finite
/// input. Cost: a few ns when the (inline) filter decides; µs in the rare exact case.
[[nodiscard]] inline int orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    if (const int s = detail::orient3d_filter(a, b, c, d)) return s;
    return detail::orient3d_exact_sign(a, b, c, d);
}

/// det(b-a, c-a, d-a) in plain double (six times the signed volume); for measurements, not decisions.
[[nodiscard]] double det3(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

}  // namespace hexc
