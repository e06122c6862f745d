#pragma once
/// The rotation group of the cube: the 24 orientation-preserving signed axis permutations, the rotation
/// part of every chart transition of a seamless map (REFERENCE-NOTES §2.2). Header-only and constexpr,
/// because the complex (patch transitions) and the checkers use it as well as engine/param.
///
/// A rotation is an id 0..23 into kCubeRotations; (R x)[i] = sign[i] * x[src[i]]. Id 0 is the identity.
/// Composition is written in application order, like the reference's `A.chain(B)`:
/// rot_chain(a, b) = "apply a, then b" = b ∘ a.
#include <algorithm>
#include <array>
#include <cstdint>
#include <string>

namespace hexc {

using RotId = std::uint8_t;

struct Rotation {
    std::array<std::uint8_t, 3> src;
    std::array<std::int8_t, 3> sign;
    constexpr bool operator==(const Rotation&) const = default;
};

namespace rotation_detail {

/// The 24 signed permutations with determinant +1; the identity first (permutations in lexicographic
/// order, sign patterns by bit pattern, so (0 1 2, + + +) comes first).
constexpr std::array<Rotation, 24> make_rotations() {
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

}  // namespace rotation_detail

inline constexpr std::array<Rotation, 24> kCubeRotations = rotation_detail::make_rotations();
inline constexpr RotId kRotIdentity = 0;

/// The id of r, or 24 when r is no proper rotation. O(24).
[[nodiscard]] constexpr RotId rot_id(const Rotation& r) {
    for (RotId i = 0; i < 24; ++i)
        if (kCubeRotations[i] == r) return i;
    return 24;
}

/// Where R sends the signed axis (axis, neg): R e_axis = ±e_i with src[i] == axis.
/// Post: out_axis is the image axis, the return value whether it points negative.
[[nodiscard]] constexpr bool rot_axis(RotId r, int axis, bool neg, int& out_axis) {
    const Rotation& x = kCubeRotations[r];
    for (int i = 0; i < 3; ++i)
        if (x.src[i] == axis) {
            out_axis = i;
            return (x.sign[i] < 0) != neg;
        }
    out_axis = -1;
    return false;
}

namespace rotation_detail {

/// b ∘ a as a signed permutation: (b(a x))[i] = sb[i] * (a x)[srcb[i]] = sb[i] * sa[srcb[i]] * x[srca[srcb[i]]].
constexpr Rotation compose(const Rotation& a, const Rotation& b) {
    Rotation out{};
    for (int i = 0; i < 3; ++i) {
        out.src[i] = a.src[b.src[i]];
        out.sign[i] = static_cast<std::int8_t>(b.sign[i] * a.sign[b.src[i]]);
    }
    return out;
}

constexpr std::array<std::array<RotId, 24>, 24> make_chain_table() {
    std::array<std::array<RotId, 24>, 24> t{};
    for (int a = 0; a < 24; ++a)
        for (int b = 0; b < 24; ++b) t[a][b] = rot_id(compose(kCubeRotations[a], kCubeRotations[b]));
    return t;
}

}  // namespace rotation_detail

inline constexpr std::array<std::array<RotId, 24>, 24> kRotChain = rotation_detail::make_chain_table();

/// "Apply a, then b". O(1).
[[nodiscard]] constexpr RotId rot_chain(RotId a, RotId b) { return kRotChain[a][b]; }

/// R⁻¹. O(24).
[[nodiscard]] constexpr RotId rot_inverse(RotId r) {
    for (RotId i = 0; i < 24; ++i)
        if (kRotChain[r][i] == kRotIdentity) return i;
    return 24;
}

/// Quarter turns k in 0..3 when R is the right-handed rotation by k·90° about the signed axis (axis, neg)
/// (a rotation fixing that axis); -1 when R moves the axis. Right-handed about +W sends +U to +V.
[[nodiscard]] constexpr int rot_quarter_turns(RotId r, int axis, bool neg) {
    int a = -1;
    if (rot_axis(r, axis, false, a) || a != axis) return -1;
    const int next = (axis + 1) % 3;  // (axis, next, last) is a cyclic order of (U, V, W)
    int img = -1;
    const bool img_neg = rot_axis(r, next, false, img);
    const int k = img == next ? (img_neg ? 2 : 0) : (img_neg ? 3 : 1);  // +e_next -> +e_last is a quarter turn
    return neg ? (4 - k) % 4 : k;
}

/// "(+U +V +W)"-style name: for each output coordinate, the signed input coordinate it takes.
[[nodiscard]] inline std::string rot_name(RotId r) {
    const Rotation& x = kCubeRotations[r];
    std::string s = "(";
    for (int i = 0; i < 3; ++i) {
        if (i) s += ' ';
        s += x.sign[i] < 0 ? '-' : '+';
        s += "UVW"[x.src[i]];
    }
    return s + ")";
}

}  // namespace hexc
