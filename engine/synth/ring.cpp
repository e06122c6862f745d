#include "synth/ring.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/local.hpp"
#include "core/str.hpp"

namespace hexc::synth {

namespace {

void check_options(const RingOptions& opt) {
    if (opt.sectors < 6 || opt.radial < 1 || opt.layers < 1 || !(opt.r0 > 0 && opt.r1 > opt.r0 && opt.height > 0))
        throw std::invalid_argument(str("ring: needs sectors >= 6, radial >= 1, layers >= 1, 0 < r0 < r1, height > 0 (got ",
                                        opt.sectors, ' ', opt.radial, ' ', opt.layers, ')'));
    if (opt.shell && (opt.layers < 6 || opt.twist > 0 || opt.self_adjacent || opt.cross_walls))
        throw std::invalid_argument(str("ring: a shell needs layers >= 6 and no twist, cross or extra walls (got layers ", opt.layers, ')'));
    if (opt.twist > 3) throw std::invalid_argument(str("ring: twist is 0..3 quarter turns (got ", opt.twist, ')'));
    if (opt.twist > 0 && opt.radial != opt.layers)
        throw std::invalid_argument(str("ring: a twisted ring needs a square cross-section, radial == layers (got ", opt.radial,
                                        " and ", opt.layers, ')'));
    if (opt.cross_walls && (opt.radial % 2 || opt.layers % 2))
        throw std::invalid_argument(str("ring: cross walls need even radial and layers (got ", opt.radial, " and ", opt.layers, ')'));
    // the twisted square's corners reach sqrt(2)/2 of its side from the centre line, which must stay off the axis
    if (opt.twist > 0 && !((opt.r0 + opt.r1) / 2 > (opt.r1 - opt.r0) * std::numbers::sqrt2 / 2))
        throw std::invalid_argument("ring: a twisted ring needs r0 + r1 > sqrt(2)·(r1 - r0)");
}

/// The cross-section index (i, k) turned by one quarter turn about the centre of the n×n square:
/// (a, b) -> (-b, a) in centred coordinates.
std::array<std::uint32_t, 2> quarter_turn(std::array<std::uint32_t, 2> ik, std::uint32_t n) { return {n - ik[1], ik[0]}; }

}  // namespace

RingModel ring_model(const RingOptions& opt) {
    check_options(opt);
    const std::uint32_t ni = opt.radial + 1, nj = opt.sectors, nk = opt.shell ? opt.layers : opt.layers + 1;
    auto vid = [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) { return (i * nj + j) * nk + k; };
    // the vertex at chart corner (i, j, k), j <= sectors: at j = sectors the seam's vertex at angle 0,
    // whose cross-section index is (i, k) turned `twist` times
    auto corner = [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) {
        if (opt.shell) return vid(i, j % nj, k % nk);
        if (j < nj) return vid(i, j, k);
        std::array<std::uint32_t, 2> ik{i, k};
        for (std::uint32_t q = 0; q < opt.twist; ++q) ik = quarter_turn(ik, opt.radial);
        return vid(ik[0], 0, ik[1]);
    };
    const double side = (opt.r1 - opt.r0) / opt.radial;
    std::vector<Vec3> pos(std::size_t{ni} * nj * nk);
    for (std::uint32_t i = 0; i < ni; ++i)
        for (std::uint32_t j = 0; j < nj; ++j)
            for (std::uint32_t k = 0; k < nk; ++k) {
                const double a = 2 * std::numbers::pi * j / opt.sectors;
                double r = opt.r0 + (opt.r1 - opt.r0) * i / opt.radial, z = opt.height * k / opt.layers;
                if (opt.shell) {  // i: distance r from the tube's centre circle (radius 2·r1), k: angle round the tube
                    const double phi = 2 * std::numbers::pi * k / opt.layers;
                    z = r * std::sin(phi);
                    r = 2 * opt.r1 + r * std::cos(phi);
                }
                if (opt.twist > 0) {  // the square cross-section turned by twist·90°·j/sectors about its centre
                    // three quarter turns are one back: the same seam, with a third of the shear
                    const double turns = opt.twist == 3 ? -1.0 : opt.twist;
                    const double phi = turns * (std::numbers::pi / 2) * j / opt.sectors;
                    const double x = (i - opt.radial / 2.0) * side, y = (k - opt.layers / 2.0) * side;
                    r = (opt.r0 + opt.r1) / 2 + x * std::cos(phi) - y * std::sin(phi);
                    z = opt.radial * side / 2 + x * std::sin(phi) + y * std::cos(phi);
                }
                pos[vid(i, j, k)] = Vec3(r * std::cos(a), r * std::sin(a), z);
            }
    std::vector<std::array<std::uint32_t, 4>> tets;
    std::vector<Vec3> uvw;
    for (std::uint32_t i = 0; i < opt.radial; ++i)
        for (std::uint32_t j = 0; j < opt.sectors; ++j)
            for (std::uint32_t k = 0; k < opt.layers; ++k) {
                // An odd twist turns the seam's meridional faces by 90°, so their diagonals must form a pattern
                // that a quarter turn keeps: the cell is mirrored in i below the middle and in k below the
                // middle, which puts every meridional diagonal through the centre's quadrant corner (an "X").
                // A u-face's diagonal depends on the k mirror only, a w-face's on the i mirror only, a v-face's
                // on both, so neighbouring cells still agree on every shared face.
                const bool odd = opt.twist % 2 == 1;
                const bool mi = odd && 2 * i < opt.radial, mk = odd && 2 * k < opt.layers;
                std::array<int, 3> perm{0, 1, 2};
                do {
                    // the path (0,0,0) -> +e_perm0 -> +e_perm1 -> (1,1,1): positive for even permutations
                    std::array<std::array<std::uint32_t, 3>, 4> d{};
                    for (int s = 0; s < 3; ++s) {
                        d[s + 1] = d[s];
                        ++d[s + 1][perm[s]];
                    }
                    const int inversions = (perm[0] > perm[1]) + (perm[0] > perm[2]) + (perm[1] > perm[2]);
                    // det(e_p0, e_p1, e_p2) = sign of the permutation; each mirror flips it once more
                    if ((inversions + mi + mk) % 2) std::swap(d[2], d[3]);
                    std::array<std::array<std::uint32_t, 3>, 4> c{};
                    for (int s = 0; s < 4; ++s)
                        c[s] = {i + (mi ? 1 - d[s][0] : d[s][0]), j + d[s][1], k + (mk ? 1 - d[s][2] : d[s][2])};
                    std::array<std::uint32_t, 4> t{};
                    for (int s = 0; s < 4; ++s) {
                        t[s] = corner(c[s][0], c[s][1], c[s][2]);
                        uvw.emplace_back(c[s][0], c[s][1], c[s][2]);  // v = sectors at angle 0 in the last sector
                    }
                    tets.push_back(t);
                } while (std::next_permutation(perm.begin(), perm.end()));
            }
    RingModel out;
    out.mesh = TetMesh::from_arrays(pos, tets, uvw, OrientationPolicy::reject);
    const TetMesh& m = out.mesh;
    // a face is on the chart plane x[axis] = value when its three corners are, in its tet's chart
    auto on_plane = [&](HalfFace x, int axis, double value) {
        const auto& fv = local::face_vert[x.v % 4];
        return std::all_of(fv.begin(), fv.end(), [&](int lv) { return m.tet_uvw[4 * (x.v / 4) + lv][axis] == value; });
    };
    for (std::uint32_t h = 0; h < 4 * m.tet_capacity(); ++h) {
        const HalfFace x{h};
        const HalfFace o = m.opp(x);
        if (o.valid() && o.v < h) continue;
        bool wall = !o.valid();
        if (!wall && opt.self_adjacent) {
            const auto v = m.hf_verts(x);
            wall = std::all_of(v.begin(), v.end(), [&](Vert u) { return (u.v / nk) % nj == 0; });
        }
        if (!wall && opt.cross_walls) wall = on_plane(x, 0, opt.radial / 2.0) || on_plane(x, 2, opt.layers / 2.0);
        if (wall) out.walls.push_back(x);
    }
    return out;
}

}  // namespace hexc::synth
