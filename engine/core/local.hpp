#pragma once
/// The one local numbering of a tetrahedron, used by every table-driven operation.
///
///              3
///             /|\          vertices 0..3; the tet is positive when
///            / | \         det(p1-p0, p2-p0, p3-p0) > 0.
///          e2  |  e5
///          /  e4   \       face lf is opposite vertex lf, its vertex triple
///         /    |    \      ordered so the right-hand normal points OUT of the tet:
///        0 ----|---- 2       f0 = (1,2,3)  f1 = (0,3,2)  f2 = (0,1,3)  f3 = (0,2,1)
///         \  e1|    /
///          e0  |  e3       local edges (low, high):
///            \ | /           e0 = (0,1) e1 = (0,2) e2 = (0,3) e3 = (1,2) e4 = (1,3) e5 = (2,3)
///              1           edge k is opposite edge 5-k.
#include <array>
#include <cstdint>

namespace hexc::local {

inline constexpr std::array<std::array<std::uint8_t, 3>, 4> face_vert{{{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};
inline constexpr std::array<std::array<std::uint8_t, 2>, 6> edge_vert{{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}};
/// edge_of[a][b]: local edge joining local vertices a != b (0xff on the diagonal).
inline constexpr std::array<std::array<std::uint8_t, 4>, 4> edge_of{
    {{0xff, 0, 1, 2}, {0, 0xff, 3, 4}, {1, 3, 0xff, 5}, {2, 4, 5, 0xff}}};
/// The two faces containing local edge k: those opposite the two vertices not on k.
inline constexpr std::array<std::array<std::uint8_t, 2>, 6> edge_face{{{2, 3}, {1, 3}, {1, 2}, {0, 3}, {0, 2}, {0, 1}}};
/// The three edges of face lf (the edges avoiding vertex lf).
inline constexpr std::array<std::array<std::uint8_t, 3>, 4> face_edge{{{3, 4, 5}, {1, 2, 5}, {0, 2, 4}, {0, 1, 3}}};
inline constexpr std::uint8_t opposite_edge(std::uint8_t k) { return static_cast<std::uint8_t>(5 - k); }

/// For the ordered pair (a, b) of local vertices, the other two (c, d) such that (a, b, c, d) is an even
/// permutation of (0, 1, 2, 3); then (a, b, c, d) has the tet's orientation. Entry [a][b] for a != b.
inline constexpr std::array<std::array<std::array<std::uint8_t, 2>, 4>, 4> others_even = [] {
    std::array<std::array<std::array<std::uint8_t, 2>, 4>, 4> t{};
    for (int a = 0; a < 4; ++a) {
        for (int b = 0; b < 4; ++b) {
            if (a == b) continue;
            int c = -1, d = -1;
            for (int x = 0; x < 4; ++x) {
                if (x == a || x == b) continue;
                (c < 0 ? c : d) = x;
            }
            // parity of permutation (a,b,c,d) by counting inversions
            const int p[4] = {a, b, c, d};
            int inv = 0;
            for (int i = 0; i < 4; ++i)
                for (int j = i + 1; j < 4; ++j) inv += p[i] > p[j];
            if (inv % 2) { const int s = c; c = d; d = s; }
            t[a][b] = {static_cast<std::uint8_t>(c), static_cast<std::uint8_t>(d)};
        }
    }
    return t;
}();

}  // namespace hexc::local
