#pragma once
/// Robust geometric predicates: a floating-point filter with an exact GMP fallback.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace hexc {

using Vec3 = Eigen::Vector3d;

/// Sign of det(b-a, c-a, d-a): +1 when (a,b,c,d) is a positively oriented tet, 0 when coplanar, -1 when
/// inverted. Exact for all finite inputs (also where products over- or underflow); 0 for non-finite
/// input. Cost: ~10 ns when the filter decides; µs in the rare exact case.
[[nodiscard]] int orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// det(b-a, c-a, d-a) in plain double (six times the signed volume); for measurements, not decisions.
[[nodiscard]] double det3(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

}  // namespace hexc
