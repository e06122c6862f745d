#include "synth/ring.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/str.hpp"

namespace hexc::synth {

RingModel ring_model(const RingOptions& opt) {
    if (opt.sectors < 6 || opt.radial < 1 || opt.layers < 1 || !(opt.r0 > 0 && opt.r1 > opt.r0 && opt.height > 0))
        throw std::invalid_argument(str("ring: needs sectors >= 6, radial >= 1, layers >= 1, 0 < r0 < r1, height > 0 (got ",
                                        opt.sectors, ' ', opt.radial, ' ', opt.layers, ')'));
    const std::uint32_t ni = opt.radial + 1, nj = opt.sectors, nk = opt.layers + 1;
    auto vid = [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) { return (i * nj + j % nj) * nk + k; };
    std::vector<Vec3> pos(std::size_t{ni} * nj * nk);
    for (std::uint32_t i = 0; i < ni; ++i)
        for (std::uint32_t j = 0; j < nj; ++j)
            for (std::uint32_t k = 0; k < nk; ++k) {
                const double r = opt.r0 + (opt.r1 - opt.r0) * i / opt.radial;
                const double a = 2 * std::numbers::pi * j / opt.sectors;
                pos[vid(i, j, k)] = Vec3(r * std::cos(a), r * std::sin(a), opt.height * k / opt.layers);
            }
    std::vector<std::array<std::uint32_t, 4>> tets;
    std::vector<Vec3> uvw;
    for (std::uint32_t i = 0; i < opt.radial; ++i)
        for (std::uint32_t j = 0; j < opt.sectors; ++j)
            for (std::uint32_t k = 0; k < opt.layers; ++k) {
                std::array<int, 3> perm{0, 1, 2};
                do {
                    // the path (0,0,0) -> +e_perm0 -> +e_perm1 -> (1,1,1): positive for even permutations
                    std::array<std::array<std::uint32_t, 3>, 4> c{};
                    c[0] = {i, j, k};
                    for (int s = 0; s < 3; ++s) {
                        c[s + 1] = c[s];
                        ++c[s + 1][perm[s]];
                    }
                    const int inversions = (perm[0] > perm[1]) + (perm[0] > perm[2]) + (perm[1] > perm[2]);
                    if (inversions % 2) std::swap(c[2], c[3]);  // det(e_p0, e_p1, e_p2) = sign of the permutation
                    std::array<std::uint32_t, 4> t{};
                    for (int s = 0; s < 4; ++s) {
                        t[s] = vid(c[s][0], c[s][1], c[s][2]);
                        uvw.emplace_back(c[s][0], c[s][1], c[s][2]);  // v = sectors at angle 0 in the last sector
                    }
                    tets.push_back(t);
                } while (std::next_permutation(perm.begin(), perm.end()));
            }
    RingModel out;
    out.mesh = TetMesh::from_arrays(pos, tets, uvw, OrientationPolicy::reject);
    const TetMesh& m = out.mesh;
    for (std::uint32_t h = 0; h < 4 * m.tet_capacity(); ++h) {
        const HalfFace x{h};
        const HalfFace o = m.opp(x);
        if (o.valid() && o.v < h) continue;
        bool wall = !o.valid();
        if (!wall && opt.self_adjacent) {
            const auto v = m.hf_verts(x);
            wall = std::all_of(v.begin(), v.end(), [&](Vert u) { return (u.v / nk) % nj == 0; });
        }
        if (wall) out.walls.push_back(x);
    }
    return out;
}

}  // namespace hexc::synth
