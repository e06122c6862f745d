#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "core/predicates.hpp"

using namespace hexc;

TEST_CASE("orient3d/signs of simple configurations") {
    const Vec3 o{0, 0, 0}, x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
    CHECK(orient3d(o, x, y, z) == 1);
    CHECK(orient3d(o, y, x, z) == -1);
    CHECK(orient3d(o, x, y, Vec3{0.3, 0.4, 0}) == 0);
}

TEST_CASE("orient3d/exact on nearly coplanar points where double rounding lies") {
    // d is on the plane through a, b, c up to one ulp-scale perturbation: the filter cannot decide.
    const Vec3 a{0.1, 0.1, 0.1}, b{0.7, 0.3, 0.1}, c{0.2, 0.9, 0.1};
    const Vec3 on{0.4, 0.5, 0.1};
    CHECK(orient3d(a, b, c, on) == 0);
    const Vec3 up{0.4, 0.5, std::nextafter(0.1, 1.0)};
    const Vec3 down{0.4, 0.5, std::nextafter(0.1, 0.0)};
    CHECK(orient3d(a, b, c, up) == 1);
    CHECK(orient3d(a, b, c, down) == -1);
    // collinear-ish large coordinates: (1e15 + k) stays exact in double, products do not
    const Vec3 p{1e15, 1e15, 0}, q{1e15 + 1, 1e15 + 2, 0}, r{1e15 + 2, 1e15 + 4, 0};
    CHECK(orient3d(p, q, r, Vec3{0, 0, 1}) == 0);
}

TEST_CASE("orient3d/exact where double products overflow or underflow") {
    for (const double scale : {1e103, 1e150, 1e-103, 1e-150}) {
        CAPTURE(scale);
        const Vec3 o{0, 0, 0}, x{scale, 0, 0}, y{0, scale, 0}, z{0, 0, scale};
        CHECK(orient3d(o, x, y, z) == 1);
        CHECK(orient3d(o, y, x, z) == -1);
        // nearly coplanar: lift the fourth point by one ulp of the scale
        const Vec3 on{0.25 * scale, 0.5 * scale, 0}, up{0.25 * scale, 0.5 * scale, scale * 1e-16};
        CHECK(orient3d(o, x, y, on) == 0);
        CHECK(orient3d(o, x, y, up) == 1);
    }
    const double inf = std::numeric_limits<double>::infinity();
    CHECK(orient3d(Vec3{0, 0, 0}, Vec3{inf, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}) == 0);
}
