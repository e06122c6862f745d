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

int detail::orient3d_exact_sign(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    for (const Vec3* p : {&a, &b, &c, &d})
        if (!p->allFinite()) return 0;  // NB: no sign exists; callers treat 0 as "not positive"
    return orient3d_exact(a, b, c, d);
}

}  // namespace hexc
