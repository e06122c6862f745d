#include "core/predicates.hpp"

#include <gmpxx.h>

#include <cmath>
#include <initializer_list>

namespace hexc {

double det3(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    return (b - a).dot((c - a).cross(d - a));
}

namespace {

int orient3d_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    // Every finite double is an exact rational, so this is the true sign.
    mpq_class m[3][3];
    for (int i = 0; i < 3; ++i) {
        m[0][i] = mpq_class(b[i]) - mpq_class(a[i]);
        m[1][i] = mpq_class(c[i]) - mpq_class(a[i]);
        m[2][i] = mpq_class(d[i]) - mpq_class(a[i]);
    }
    const mpq_class det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                          m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                          m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    return sgn(det);
}

}  // namespace

int orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    // Shewchuk's static filter (errboundA) on the differences to a; see "Adaptive Precision Floating-Point
    // Arithmetic and Fast Robust Geometric Predicates" (1997). Written here from the published bound.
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
    for (const Vec3* p : {&a, &b, &c, &d})
        if (!p->allFinite()) return 0;  // NB: no sign exists; callers treat 0 as "not positive"
    return orient3d_exact(a, b, c, d);
}

}  // namespace hexc
