#pragma once
/// Exact chart transitions (REFERENCE-NOTES §2.2): y = R x + t, with R one of the 24 cube rotations
/// (param/rotation.hpp) and t a rational translation. Between the charts of two tets sharing a face, the
/// seamless map makes such a transition exist exactly; fit_transition finds it on the rationals, so no
/// tolerance is involved anywhere (the reference picks the rotation by least residual on doubles).
#include <array>
#include <optional>
#include <string>

#include "core/exact.hpp"
#include "param/rotation.hpp"

namespace hexc {

struct Transition {
    RotId rot = kRotIdentity;
    Vec3Q shift{};  ///< mpq_class default-constructs to 0

    [[nodiscard]] bool is_identity() const { return rot == kRotIdentity && shift[0] == 0 && shift[1] == 0 && shift[2] == 0; }
    bool operator==(const Transition&) const = default;
};

/// R x for the rotation part alone (directions, differences). Exact; O(1).
[[nodiscard]] Vec3Q rotate(RotId r, const Vec3Q& x);
/// R x + t. Exact; O(1).
[[nodiscard]] Vec3Q map_point(const Transition& tr, const Vec3Q& x);
/// "Apply a, then b": x -> b(a(x)) = (Rb Ra) x + (Rb ta + tb).
[[nodiscard]] Transition chain(const Transition& a, const Transition& b);
/// The inverse map: R⁻¹ y - R⁻¹ t.
[[nodiscard]] Transition inverse(const Transition& a);

/// The transition T with T(x[i]) == y[i] for i = 0, 1, 2, found exactly; nullopt when no rotation fits.
/// Pre: x spans a triangle (x[1]-x[0], x[2]-x[0] independent), so at most one rotation fits.
/// Post: identity when x == y (no arithmetic). Cost: O(1) rational operations (24 rotations tried on
/// the two edge vectors, each a signed comparison).
[[nodiscard]] std::optional<Transition> fit_transition(const std::array<Vec3Q, 3>& x, const std::array<Vec3Q, 3>& y);

/// "rotation (+U +V +W), shift (0 0 5)".
[[nodiscard]] std::string to_string(const Transition& tr);
/// "(u v w)" with exact rationals.
[[nodiscard]] std::string to_string(const Vec3Q& x);

}  // namespace hexc
