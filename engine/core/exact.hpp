#pragma once
/// Exact parametric values: GMP rationals where decisions depend on them (reading, transitions,
/// singularities, building the complex); doubles everywhere else (ARCHITECTURE decision 4).
#include <gmpxx.h>

#include <array>

namespace hexc {

/// A parametric point with exact rational coordinates (canonicalized).
using Vec3Q = std::array<mpq_class, 3>;

}  // namespace hexc
