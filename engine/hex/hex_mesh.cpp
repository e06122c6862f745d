#include "hex/hex_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/Dense>

#include "core/str.hpp"

namespace hexc::hex {

namespace {

using igm::IVec3;
using igm::Vec2;

/// VTK corner order as (x, y, z) bits.
constexpr std::array<std::array<int, 3>, 8> kCorner{
    {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};
/// The six faces of a VTK hex, outward.
constexpr std::array<std::array<int, 4>, 6> kFace{
    {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};

int vtk_index(int x, int y, int z) { return (z ? 4 : 0) + (y ? (x ? 2 : 3) : (x ? 1 : 0)); }

std::uint64_t key(const IVec3& p) {
    // 21 bits per axis: a cuboid of up to 2^21 cells per axis
    return (std::uint64_t(p[0]) << 42) | (std::uint64_t(p[1]) << 21) | std::uint64_t(p[2]);
}

IVec3 at(const IVec3& o, const IVec3& es, std::int64_t i, const IVec3& et, std::int64_t j) {
    return {o[0] + i * es[0] + j * et[0], o[1] + i * es[1] + j * et[1], o[2] + i * es[2] + j * et[2]};
}

/// Best simplex per grid point: the largest least barycentric coordinate seen so far.
struct Best {
    double score = -std::numeric_limits<double>::infinity();
    Vec3 xyz = Vec3::Zero();
};

/// XYZ from barycentric coordinates, clamped to the simplex when the point lies outside it.
template <int N>
Vec3 interpolate(const Eigen::Matrix<double, N, 1>& lambda, const std::array<Vec3, N>& xyz) {
    Eigen::Matrix<double, N, 1> l = lambda.cwiseMax(0.0);
    const double s = l.sum();
    l = s > 0 ? Eigen::Matrix<double, N, 1>(l / s) : Eigen::Matrix<double, N, 1>::Constant(1.0 / N);
    Vec3 x = Vec3::Zero();
    for (int i = 0; i < N; ++i) x += l[i] * xyz[i];
    return x;
}

Eigen::Vector3d bary2(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c, double& area) {
    auto cross = [](const Vec2& u, const Vec2& v) { return u.x() * v.y() - u.y() * v.x(); };
    area = cross(b - a, c - a);
    return Eigen::Vector3d(cross(b - p, c - p), cross(c - p, a - p), cross(a - p, b - p)) / area;
}

Eigen::Vector4d bary3(const Vec3& p, const std::array<Vec3, 4>& x, double& det) {
    Eigen::Matrix3d D;
    D << x[1] - x[0], x[2] - x[0], x[3] - x[0];
    det = D.determinant();
    const Eigen::Vector3d l = D.partialPivLu().solve(p - x[0]);
    return Eigen::Vector4d(1 - l.sum(), l[0], l[1], l[2]);
}

/// Patch interior points (i, j), 0 < i < A, 0 < j < B, located among the patch's triangles.
std::vector<Vec3> locate_patch(const igm::PatchMap& pm, std::uint32_t& unlocated) {
    const std::int64_t A = pm.len_s, B = pm.len_t;
    if (A < 2 || B < 2) return {};
    std::vector<Best> best(static_cast<std::size_t>((A - 1) * (B - 1)));
    auto idx = [&](std::int64_t i, std::int64_t j) { return static_cast<std::size_t>((j - 1) * (A - 1) + (i - 1)); };
    auto visit = [&](const std::array<std::uint32_t, 3>& t, std::int64_t i, std::int64_t j, bool any_area) {
        double area = 0;
        const Eigen::Vector3d l = bary2(Vec2(double(i), double(j)), pm.st[t[0]], pm.st[t[1]], pm.st[t[2]], area);
        if (!(area > 0) && !any_area) return;
        if (!(area != 0) || !l.allFinite()) return;
        Best& b = best[idx(i, j)];
        if (l.minCoeff() > b.score) b = {l.minCoeff(), interpolate<3>(l, {pm.xyz[t[0]], pm.xyz[t[1]], pm.xyz[t[2]]})};
    };
    for (const auto& t : pm.tris) {
        if (!pm.st[t[0]].allFinite() || !pm.st[t[1]].allFinite() || !pm.st[t[2]].allFinite()) continue;
        Vec2 lo = pm.st[t[0]].cwiseMin(pm.st[t[1]]).cwiseMin(pm.st[t[2]]);
        Vec2 hi = pm.st[t[0]].cwiseMax(pm.st[t[1]]).cwiseMax(pm.st[t[2]]);
        const std::int64_t i0 = std::max<std::int64_t>(1, std::int64_t(std::ceil(lo.x() - 1e-9)));
        const std::int64_t i1 = std::min<std::int64_t>(A - 1, std::int64_t(std::floor(hi.x() + 1e-9)));
        const std::int64_t j0 = std::max<std::int64_t>(1, std::int64_t(std::ceil(lo.y() - 1e-9)));
        const std::int64_t j1 = std::min<std::int64_t>(B - 1, std::int64_t(std::floor(hi.y() + 1e-9)));
        for (std::int64_t j = j0; j <= j1; ++j)
            for (std::int64_t i = i0; i <= i1; ++i) visit(t, i, j, false);
    }
    std::vector<Vec3> out(best.size());
    for (std::int64_t j = 1; j < B; ++j)
        for (std::int64_t i = 1; i < A; ++i) {
            Best& b = best[idx(i, j)];
            if (b.score < -1e-9) {
                ++unlocated;
                for (const auto& t : pm.tris) visit(t, i, j, true);
            }
            out[idx(i, j)] = b.xyz;
        }
    return out;
}

/// Block interior points located among the block's positive mapped tets (fallback: any tet).
std::vector<Vec3> locate_block(const igm::BlockMap& bm, std::uint32_t& unlocated) {
    const IVec3 L = bm.size;
    if (L[0] < 2 || L[1] < 2 || L[2] < 2) return {};
    const std::size_t nx = std::size_t(L[0] - 1), ny = std::size_t(L[1] - 1), nz = std::size_t(L[2] - 1);
    std::vector<Best> best(nx * ny * nz);
    auto idx = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
        return (std::size_t(k - 1) * ny + std::size_t(j - 1)) * nx + std::size_t(i - 1);
    };
    auto visit = [&](const std::array<std::uint32_t, 4>& t, std::int64_t i, std::int64_t j, std::int64_t k,
                     bool any) {
        const std::array<Vec3, 4> x{bm.igm[t[0]], bm.igm[t[1]], bm.igm[t[2]], bm.igm[t[3]]};
        double det = 0;
        const Eigen::Vector4d l = bary3(Vec3(double(i), double(j), double(k)), x, det);
        if ((!(det > 0) && !any) || det == 0 || !l.allFinite()) return;
        Best& b = best[idx(i, j, k)];
        if (l.minCoeff() > b.score)
            b = {l.minCoeff(), interpolate<4>(l, {bm.xyz[t[0]], bm.xyz[t[1]], bm.xyz[t[2]], bm.xyz[t[3]]})};
    };
    for (const auto& t : bm.tets) {
        if (!bm.igm[t[0]].allFinite() || !bm.igm[t[1]].allFinite() || !bm.igm[t[2]].allFinite() ||
            !bm.igm[t[3]].allFinite())
            continue;  // (a failed solve) casting NaN bounds to integers would be undefined
        Vec3 lo = bm.igm[t[0]], hi = bm.igm[t[0]];
        for (int c = 1; c < 4; ++c) lo = lo.cwiseMin(bm.igm[t[c]]), hi = hi.cwiseMax(bm.igm[t[c]]);
        std::array<std::int64_t, 3> a{}, b{};
        for (int d = 0; d < 3; ++d) {
            a[d] = std::max<std::int64_t>(1, std::int64_t(std::ceil(lo[d] - 1e-9)));
            b[d] = std::min<std::int64_t>(L[d] - 1, std::int64_t(std::floor(hi[d] + 1e-9)));
        }
        for (std::int64_t k = a[2]; k <= b[2]; ++k)
            for (std::int64_t j = a[1]; j <= b[1]; ++j)
                for (std::int64_t i = a[0]; i <= b[0]; ++i) visit(t, i, j, k, false);
    }
    std::vector<Vec3> out(best.size());
    for (std::int64_t k = 1; k < L[2]; ++k)
        for (std::int64_t j = 1; j < L[1]; ++j)
            for (std::int64_t i = 1; i < L[0]; ++i) {
                Best& b = best[idx(i, j, k)];
                if (b.score < -1e-9) {
                    ++unlocated;
                    for (const auto& t : bm.tets) visit(t, i, j, k, true);
                }
                out[idx(i, j, k)] = b.xyz;
            }
    return out;
}

/// Global vertex numbering: nodes, then arc points, patch points, block points, each cell's in order.
struct Numbering {
    std::vector<std::uint32_t> arc_base, patch_base, block_base;
    std::uint32_t total = 0;
};

Numbering number(const igm::IntegerGridMap& map, const Complex& cx) {
    Numbering nb;
    for (std::size_t b = 0; b < map.blocks.size(); ++b)
        for (int k = 0; k < 3; ++k)
            if (map.blocks[b].size[k] >= (std::int64_t{1} << 21))
                throw std::runtime_error(str("hex: block ", b, " has ", map.blocks[b].size[k], " cells along axis ", k,
                                             ": more than the 2^21 - 1 the grid tables hold"));
    std::uint64_t n = cx.n_nodes();
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        nb.arc_base.push_back(static_cast<std::uint32_t>(n));
        n += std::uint64_t(cx.arc_length[a] - 1);
    }
    for (const auto& pm : map.patches) {
        nb.patch_base.push_back(static_cast<std::uint32_t>(n));
        n += std::uint64_t((pm.len_s - 1) * (pm.len_t - 1));
    }
    for (const auto& bm : map.blocks) {
        nb.block_base.push_back(static_cast<std::uint32_t>(n));
        n += std::uint64_t((bm.size[0] - 1) * (bm.size[1] - 1) * (bm.size[2] - 1));
    }
    if (n >= NONE) throw std::runtime_error(str("hex: ", n, " vertices exceed the 32-bit ids"));
    nb.total = static_cast<std::uint32_t>(n);
    return nb;
}

/// Grid point -> vertex id for one block: boundary points through a table of its nodes, arcs and patches.
class BlockGrid {
public:
    BlockGrid(const igm::BlockMap& bm, const Complex& cx, const Numbering& nb, Block b) : bm_(bm), b_(b), base_(nb.block_base[b.v]) {
        for (const auto& [n, p] : bm.nodes) put(p, n.v);
        std::vector<Arc> arcs;
        for (const HalfPatch hp : cx.block_patches[b.v])
            for (const HalfArc h : cx.patch_arcs[hp.patch().v]) arcs.push_back(h.arc());
        std::sort(arcs.begin(), arcs.end());
        arcs.erase(std::unique(arcs.begin(), arcs.end()), arcs.end());
        for (const Arc a : arcs) {
            const IVec3 p0 = node_pos(cx.arc_node[a.v][0]), p1 = node_pos(cx.arc_node[a.v][1]);
            const std::int64_t len = cx.arc_length[a.v];
            const IVec3 d{(p1[0] - p0[0]) / len, (p1[1] - p0[1]) / len, (p1[2] - p0[2]) / len};
            for (std::int64_t k = 1; k < len; ++k) put(at(p0, d, k, d, 0), nb.arc_base[a.v] + std::uint32_t(k - 1));
        }
        for (const igm::SideMap& s : bm.sides) {
            const std::int64_t A = cx.patch_side_length(s.patch, 0), B = cx.patch_side_length(s.patch, 1);
            for (std::int64_t j = 1; j < B; ++j)
                for (std::int64_t i = 1; i < A; ++i)
                    put(at(s.origin, s.es, i, s.et, j), nb.patch_base[s.patch.v] + std::uint32_t((j - 1) * (A - 1) + (i - 1)));
        }
    }
    [[nodiscard]] std::uint32_t id(const IVec3& p) const {
        const auto& L = bm_.size;
        if (p[0] > 0 && p[1] > 0 && p[2] > 0 && p[0] < L[0] && p[1] < L[1] && p[2] < L[2])
            return base_ + std::uint32_t(((p[2] - 1) * (L[1] - 1) + (p[1] - 1)) * (L[0] - 1) + (p[0] - 1));
        const auto it = table_.find(key(p));
        if (it == table_.end())
            throw std::runtime_error(str("hex: block ", b_.v, ": boundary grid point (", p[0], " ", p[1], " ", p[2],
                                         ") lies on no node, arc or patch"));
        return it->second;
    }

private:
    IVec3 node_pos(Node n) const {
        for (const auto& [m, p] : bm_.nodes)
            if (m == n) return p;
        throw std::runtime_error(str("hex: block ", b_.v, ": node ", n.v, " has no position"));
    }
    void put(const IVec3& p, std::uint32_t v) {
        const auto [it, fresh] = table_.emplace(key(p), v);
        if (!fresh && it->second != v)
            throw std::runtime_error(str("hex: block ", b_.v, ": grid point (", p[0], " ", p[1], " ", p[2],
                                         ") lies on two cells: the map is inconsistent"));
    }
    const igm::BlockMap& bm_;
    Block b_;
    std::uint32_t base_;
    std::unordered_map<std::uint64_t, std::uint32_t> table_;  // lookups only: order never reaches output
};

}  // namespace

std::uint64_t expected_hexes(const igm::IntegerGridMap& map) {
    std::uint64_t n = 0;
    for (const auto& bm : map.blocks) n += std::uint64_t(bm.size[0] * bm.size[1] * bm.size[2]);
    return n;
}

HexMesh extract_hexes(const igm::IntegerGridMap& map, const Complex& cx) {
    const Numbering nb = number(map, cx);
    HexMesh h;
    h.pos.assign(nb.total, Vec3::Zero());
    h.vert_dim.assign(nb.total, 0);
    h.vert_cell.assign(nb.total, NONE);
    h.vert_flags.assign(nb.total, 0);
    auto set = [&](std::uint32_t v, int dim, std::uint32_t cell, std::uint8_t flags, const Vec3& x) {
        h.pos[v] = x;
        h.vert_dim[v] = static_cast<std::uint8_t>(dim);
        h.vert_cell[v] = cell;
        h.vert_flags[v] = flags;
    };
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        const igm::ArcMap& am = map.arcs[a];
        for (int e = 0; e < 2; ++e) {
            const Node n = cx.arc_node[a][e];
            set(n.v, 0, n.v, cx.node_flags[n.v], e ? am.xyz.back() : am.xyz.front());
        }
        const std::int64_t len = cx.arc_length[a];
        for (std::int64_t k = 1; k < len; ++k) {
            const double f = double(k) / double(len);
            const std::size_t i = std::min<std::size_t>(
                am.frac.size() - 2,
                static_cast<std::size_t>(std::upper_bound(am.frac.begin(), am.frac.end(), f) - am.frac.begin()) - 1);
            const double span = am.frac[i + 1] - am.frac[i];
            const double s = span > 0 ? std::clamp((f - am.frac[i]) / span, 0.0, 1.0) : 0.0;
            set(nb.arc_base[a] + std::uint32_t(k - 1), 1, a, cx.arc_flags[a], (1 - s) * am.xyz[i] + s * am.xyz[i + 1]);
        }
    }
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
        const std::vector<Vec3> x = locate_patch(map.patches[p], h.unlocated);
        for (std::size_t i = 0; i < x.size(); ++i) set(nb.patch_base[p] + std::uint32_t(i), 2, p, cx.patch_flags[p], x[i]);
    }
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) {
        const std::vector<Vec3> x = locate_block(map.blocks[b], h.unlocated);
        for (std::size_t i = 0; i < x.size(); ++i) set(nb.block_base[b] + std::uint32_t(i), 3, b, cx.block_flags[b], x[i]);
    }
    std::vector<BlockGrid> grids;
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) grids.emplace_back(map.blocks[b], cx, nb, Block{b});
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) {
        const IVec3 L = map.blocks[b].size;
        for (std::int64_t k = 0; k < L[2]; ++k)
            for (std::int64_t j = 0; j < L[1]; ++j)
                for (std::int64_t i = 0; i < L[0]; ++i) {
                    std::array<std::uint32_t, 8> q{};
                    for (int c = 0; c < 8; ++c)
                        q[c] = grids[b].id({i + kCorner[c][0], j + kCorner[c][1], k + kCorner[c][2]});
                    h.hexes.push_back(q);
                    h.hex_block.push_back(Block{b});
                }
    }
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
        const Block b0 = cx.patch_block[p][0];
        const igm::BlockMap& bm = map.blocks[b0.v];
        const auto it = std::find_if(bm.sides.begin(), bm.sides.end(), [&](const igm::SideMap& s) { return s.patch.v == p; });
        if (it == bm.sides.end()) throw std::runtime_error(str("hex: patch ", p, " has no map in block ", b0.v));
        const std::int64_t A = map.patches[p].len_s, B = map.patches[p].len_t;
        for (std::int64_t j = 0; j < B; ++j)
            for (std::int64_t i = 0; i < A; ++i) {
                h.quads.push_back({grids[b0.v].id(at(it->origin, it->es, i, it->et, j)),
                                   grids[b0.v].id(at(it->origin, it->es, i + 1, it->et, j)),
                                   grids[b0.v].id(at(it->origin, it->es, i + 1, it->et, j + 1)),
                                   grids[b0.v].id(at(it->origin, it->es, i, it->et, j + 1))});
                h.quad_patch.push_back(Patch{p});
                h.quad_flags.push_back(cx.patch_flags[p]);
            }
    }
    return h;
}

namespace {

/// Per corner of a VTK hex: det of the three unit edge vectors leaving it along +axes (0 for a zero edge).
std::array<double, 8> corner_jacobians(const std::array<Vec3, 8>& p) {
    std::array<double, 8> j{};
    for (int c = 0; c < 8; ++c) {
        const auto& b = kCorner[c];
        std::array<Vec3, 3> e;
        for (int d = 0; d < 3; ++d) {
            std::array<int, 3> o = b;
            o[d] = 1 - o[d];
            e[d] = (p[vtk_index(o[0], o[1], o[2])] - p[c]) * (b[d] ? -1.0 : 1.0);
        }
        const double l = e[0].norm() * e[1].norm() * e[2].norm();
        j[c] = l > 0 ? e[0].dot(e[1].cross(e[2])) / l : 0.0;
    }
    return j;
}

}  // namespace

double scaled_jacobian(const std::array<Vec3, 8>& p) {
    const std::array<double, 8> j = corner_jacobians(p);
    return *std::min_element(j.begin(), j.end());
}

Quality hex_quality(const HexMesh& h) {
    Quality q;
    q.hexes = h.n_hexes();
    if (h.hexes.empty()) return q;
    double sum = 0, mn = std::numeric_limits<double>::infinity();
    for (const auto& x : h.hexes) {
        std::array<Vec3, 8> p;
        for (int c = 0; c < 8; ++c) p[c] = h.pos[x[c]];
        const double sj = scaled_jacobian(p);
        sum += sj;
        mn = std::min(mn, sj);
        q.inverted += sj > 0 ? 0 : 1;
        // clamped before the cast (a NaN from a collapsed hex goes to the lowest bin, like a flat one)
        const double at = std::isfinite(sj) ? std::clamp((sj + 1.0) * (Quality::kSjBins / 2.0), 0.0, 1e6) : 0.0;
        const int bin = static_cast<int>(std::floor(at));
        q.sj_histogram[static_cast<std::size_t>(std::clamp(bin, 0, Quality::kSjBins - 1))] += 1;
    }
    q.min_scaled_jacobian = mn;
    q.avg_scaled_jacobian = sum / double(h.hexes.size());
    return q;
}

namespace {

using QuadKey = std::array<std::uint32_t, 4>;

/// Every face of every hex by its corners in increasing order, the list sorted: a face of one hex is on
/// the mesh's boundary, of two interior. O(hexes log hexes).
std::vector<QuadKey> sorted_hex_faces(const HexMesh& h) {
    std::vector<QuadKey> faces;
    faces.reserve(6 * h.hexes.size());
    for (const auto& x : h.hexes)
        for (const auto& f : kFace) {
            QuadKey k{x[f[0]], x[f[1]], x[f[2]], x[f[3]]};
            std::sort(k.begin(), k.end());
            faces.push_back(k);
        }
    std::sort(faces.begin(), faces.end());
    return faces;
}

}  // namespace

namespace {

/// Closest point to p on triangle abc (the Voronoi-region walk of Ericson, Real-Time Collision Detection
/// §5.1.5). Degenerate triangles give a point on an edge.
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return a;
    const Vec3 bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
    const Vec3 cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    const double sum = va + vb + vc;
    if (!(sum > 0)) return a;  // flat: every region test above failed only by rounding
    return a + ab * (vb / sum) + ac * (vc / sum);
}

Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
    const Vec3 d = b - a;
    const double l = d.squaredNorm();
    if (!(l > 0)) return a;
    return a + d * std::clamp((p - a).dot(d) / l, 0.0, 1.0);
}

/// Where a kept vertex may slide: nowhere, along its arc's image (a polyline), or on its patch's image
/// (triangles in XYZ) — so a boundary or feature vertex stays on its cell, hence on the surface or curve.
enum class Slide : std::uint8_t { none, arc, patch };

Vec3 project_on_arc(const igm::ArcMap& am, const Vec3& p) {
    Vec3 best = p;
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i + 1 < am.xyz.size(); ++i) {
        const Vec3 q = closest_on_segment(p, am.xyz[i], am.xyz[i + 1]);
        if (const double e = (q - p).squaredNorm(); e < d) d = e, best = q;
    }
    return best;
}

/// A patch's triangles bucketed in a uniform grid (about one cell per triangle across the patch's extent),
/// so that a projection looks at the triangles near the point, not at all of them.
class TriangleGrid {
public:
    explicit TriangleGrid(const igm::PatchMap& pm) : pm_(pm) {
        lo_ = hi_ = pm.xyz[pm.tris[0][0]];
        for (const auto& t : pm.tris)
            for (const std::uint32_t i : t) lo_ = lo_.cwiseMin(pm.xyz[i]), hi_ = hi_.cwiseMax(pm.xyz[i]);
        const double extent = (hi_ - lo_).maxCoeff();
        cell_ = extent > 0 ? extent / std::ceil(std::sqrt(double(pm.tris.size()))) : 1.0;
        for (int k = 0; k < 3; ++k) n_[k] = std::max(1, static_cast<int>(std::ceil((hi_[k] - lo_[k]) / cell_)));
        cells_.resize(std::size_t(n_[0]) * n_[1] * n_[2]);
        for (std::uint32_t t = 0; t < pm.tris.size(); ++t) {
            Vec3 a = pm.xyz[pm.tris[t][0]], b = a;
            for (const std::uint32_t i : pm.tris[t]) a = a.cwiseMin(pm.xyz[i]), b = b.cwiseMax(pm.xyz[i]);
            const auto ca = index(a), cb = index(b);
            for (int x = ca[0]; x <= cb[0]; ++x)
                for (int y = ca[1]; y <= cb[1]; ++y)
                    for (int z = ca[2]; z <= cb[2]; ++z) cells_[flat(x, y, z)].push_back(t);
        }
    }

    /// The closest point to p on the patch's triangles: rings of cells around p's cell, until the nearest
    /// point found is closer than any cell of the next ring can be.
    [[nodiscard]] Vec3 project(const Vec3& p) const {
        const auto c = index(p);
        Vec3 best = p;
        double d = std::numeric_limits<double>::infinity();
        const int rings = std::max({n_[0], n_[1], n_[2]});
        for (int r = 0; r <= rings; ++r) {
            for (int x = c[0] - r; x <= c[0] + r; ++x)
                for (int y = c[1] - r; y <= c[1] + r; ++y)
                    for (int z = c[2] - r; z <= c[2] + r; ++z) {
                        if (std::max({std::abs(x - c[0]), std::abs(y - c[1]), std::abs(z - c[2])}) != r) continue;
                        if (x < 0 || y < 0 || z < 0 || x >= n_[0] || y >= n_[1] || z >= n_[2]) continue;
                        for (const std::uint32_t t : cells_[flat(x, y, z)]) {
                            const auto& tri = pm_.tris[t];
                            const Vec3 q = closest_on_triangle(p, pm_.xyz[tri[0]], pm_.xyz[tri[1]], pm_.xyz[tri[2]]);
                            if (const double e = (q - p).squaredNorm(); e < d) d = e, best = q;
                        }
                    }
            // p lies in (or is clamped to) cell c: cells of ring r + 1 are at least r cells away
            if (d <= (r * cell_) * (r * cell_)) break;
        }
        return best;
    }

private:
    std::array<int, 3> index(const Vec3& p) const {
        std::array<int, 3> c{};
        for (int k = 0; k < 3; ++k)
            c[k] = std::clamp(static_cast<int>(std::floor((p[k] - lo_[k]) / cell_)), 0, n_[k] - 1);
        return c;
    }
    std::size_t flat(int x, int y, int z) const { return (std::size_t(z) * n_[1] + y) * n_[0] + x; }

    const igm::PatchMap& pm_;
    Vec3 lo_, hi_;
    double cell_ = 1;
    std::array<int, 3> n_{1, 1, 1};
    std::vector<std::vector<std::uint32_t>> cells_;
};

void sort_unique(std::vector<std::uint32_t>& n) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
}

/// Where a node vertex may slide (its cells into `cells`): a feature, singular or critical node stays; a
/// node on exactly two fixed arcs (a crease, a feature or singular curve through it) slides along them; one
/// with no fixed arc slides on its boundary and feature patches; otherwise it stays.
Slide node_slide(const Complex& cx, const igm::IntegerGridMap& map, Node n, std::vector<std::uint32_t>& cells) {
    constexpr std::uint8_t kFixedCell = flag_feature | flag_singular | flag_critical;
    cells.clear();
    if (n.v >= cx.n_nodes() || (cx.node_flags[n.v] & kFixedCell)) return Slide::none;
    std::vector<std::uint32_t> arcs, patches;
    for (const HalfArc g : cx.node_halfarcs[n.v]) {
        const Arc a = g.arc();
        if (cx.arc_node[a.v][0] == cx.arc_node[a.v][1]) return Slide::none;  // a loop: leave it
        if (cx.arc_flags[a.v] & kFixedCell) arcs.push_back(a.v);
        for (const Patch p : cx.arc_patches[a.v])
            if (cx.is_boundary(p) || (cx.patch_flags[p.v] & flag_feature)) patches.push_back(p.v);
    }
    sort_unique(arcs);
    sort_unique(patches);
    if (!arcs.empty()) {
        if (arcs.size() != 2) return Slide::none;
        for (const std::uint32_t a : arcs)
            if (a >= map.arcs.size() || map.arcs[a].xyz.size() < 2) return Slide::none;
        cells = arcs;
        return Slide::arc;
    }
    for (const std::uint32_t p : patches)
        if (p >= map.patches.size() || map.patches[p].tris.empty()) return Slide::none;
    if (patches.empty()) return Slide::none;
    cells = patches;
    return Slide::patch;
}

/// smooth_hexes' state: the hex mesh's vertex adjacency, which vertices are kept on their cell and where
/// they may slide, and the moves (hex_mesh.hpp states the rules).
class Smoother {
public:
    Smoother(HexMesh& h, const igm::IntegerGridMap* surfaces, const Complex* cx)
        : h_(h), surfaces_(surfaces), nv_(h.n_verts()), hexes_of_(nv_), nbrs_(nv_), fixed_(nv_, 0),
          slide_(nv_, Slide::none), slide_cells_(nv_), on_cell_(nv_),
          grids_(surfaces ? surfaces->patches.size() : 0) {
        build_adjacency();
        mark_kept();
        if (surfaces_) find_slides(cx);
    }

    /// `rounds` rounds of averaging and compass steps, then the rescue where hexes stay inverted.
    /// Returns the moves kept.
    std::uint32_t run(std::uint32_t rounds) {
        for (std::uint32_t r = 0; r < rounds; ++r) {
            for (std::uint32_t v = 0; v < nv_; ++v) average_move(v);
            // the corners of hexes still inverted: a compass search on each (axis and diagonal steps from half
            // the mean neighbour distance, halved when none helps) on the tangle measure, never adding an
            // inverted hex — the average alone stalls where every neighbour pulls the same wrong way
            (void)gather_tangled();
            for (const std::uint32_t v : tangled_)
                if (movable(v)) compass(v, &Smoother::untangler);
        }
        if (rounds > 0) rescue(rounds);
        return kept_;
    }

    /// The diagnosis of explain_inverted (hex_mesh.hpp) at the current positions.
    [[nodiscard]] std::vector<InvertedHex> explain(std::uint64_t max_tries) const {
        std::vector<InvertedHex> out;
        for (std::uint32_t i = 0; i < h_.n_hexes(); ++i) {
            std::array<Vec3, 8> p;
            for (int c = 0; c < 8; ++c) p[c] = h_.pos[h_.hexes[i][c]];
            const std::array<double, 8> j = corner_jacobians(p);
            const double sj = *std::min_element(j.begin(), j.end());
            if (sj > 0) continue;
            InvertedHex r;
            r.hex = i;
            r.block = i < h_.hex_block.size() ? h_.hex_block[i] : Block{};
            r.scaled_jacobian = r.best = sj;
            std::vector<int> moving;
            bool arcs_only = true;
            for (int c = 0; c < 8; ++c) {
                const std::uint32_t v = h_.hexes[i][c];
                auto& k = r.corners[std::size_t(c)];
                k.vertex = v, k.dim = h_.vert_dim[v], k.jacobian = j[std::size_t(c)];
                k.freedom = !movable(v)                  ? InvertedHex::Freedom::fixed
                            : !fixed_[v]                 ? InvertedHex::Freedom::free
                            : slide_[v] == Slide::arc    ? InvertedHex::Freedom::arc
                                                         : InvertedHex::Freedom::patch;
                if (k.freedom == InvertedHex::Freedom::fixed) continue;
                moving.push_back(c);
                arcs_only = arcs_only && k.freedom == InvertedHex::Freedom::arc;
            }
            if (arcs_only && moving.size() <= 3) search_arc_points(r, p, moving, max_tries);
            out.push_back(r);
        }
        return out;
    }

private:
    /// explain's enumeration: every combination of polyline points of the arcs the moving corners slide on.
    void search_arc_points(InvertedHex& r, std::array<Vec3, 8> p, const std::vector<int>& moving,
                           std::uint64_t max_tries) const {
        std::vector<std::vector<Vec3>> cand(moving.size());
        std::uint64_t total = 1;
        for (std::size_t m = 0; m < moving.size(); ++m) {
            const std::uint32_t v = h_.hexes[r.hex][std::size_t(moving[m])];
            for (const std::uint32_t a : slide_cells_[v])
                cand[m].insert(cand[m].end(), surfaces_->arcs[a].xyz.begin(), surfaces_->arcs[a].xyz.end());
            total *= std::max<std::uint64_t>(1, cand[m].size());
            if (total > max_tries) return;
        }
        std::vector<std::size_t> at(moving.size(), 0);
        for (;;) {  // odometer over the candidates
            for (std::size_t m = 0; m < moving.size(); ++m) p[std::size_t(moving[m])] = cand[m][at[m]];
            r.best = std::max(r.best, scaled_jacobian(p));
            ++r.tried;
            std::size_t m = 0;
            while (m < moving.size() && ++at[m] == cand[m].size()) at[m++] = 0;
            if (m == moving.size()) break;
        }
        r.searched = true;
    }

    /// A vertex's hexes in one pass over their corners: minus how many are inverted, their least and summed
    /// scaled Jacobian, and how tangled they are — Σ over the corners of the squared shortfall below a
    /// small positive scaled Jacobian: it sees every corner, so a compass step can open one inverted corner
    /// while another hex of the vertex only gives up some slack.
    struct Score {
        int valid = 0;
        double least = std::numeric_limits<double>::infinity(), sum = 0, tangle = 0;
    };
    using Rule = bool (Smoother::*)(std::uint32_t, const Score&, const Score&) const;

    /// vertex -> hexes and vertex -> hex-edge neighbours, sorted
    void build_adjacency() {
        constexpr std::array<std::array<int, 2>, 12> kEdge{
            {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}}};
        for (std::uint32_t i = 0; i < h_.n_hexes(); ++i) {
            for (const std::uint32_t v : h_.hexes[i]) hexes_of_[v].push_back(i);
            for (const auto& e : kEdge) {
                nbrs_[h_.hexes[i][e[0]]].push_back(h_.hexes[i][e[1]]);
                nbrs_[h_.hexes[i][e[1]]].push_back(h_.hexes[i][e[0]]);
            }
        }
        for (auto& n : nbrs_) sort_unique(n);
    }

    /// kept: vertices on the domain's boundary (a face of one hex only) and on features (their cell's flags,
    /// or a quad of a feature patch); everything else may leave its cell's image, which inside the domain is
    /// no constraint on the hex mesh
    void mark_kept() {
        const std::vector<QuadKey> faces = sorted_hex_faces(h_);
        for (std::size_t a = 0; a < faces.size();) {
            std::size_t b = a + 1;
            while (b < faces.size() && faces[b] == faces[a]) ++b;
            if (b - a == 1)
                for (const std::uint32_t v : faces[a]) fixed_[v] = 1;
            a = b;
        }
        for (std::uint32_t v = 0; v < nv_; ++v)
            if (h_.vert_flags[v] & flag_feature) fixed_[v] = 1;
        for (std::size_t q = 0; q < h_.quads.size(); ++q)
            if (h_.quad_flags[q] & flag_feature)
                for (const std::uint32_t v : h_.quads[q]) fixed_[v] = 1;
    }

    /// With the cells' images, a kept vertex slides on its own cell towards its neighbours on that cell: a
    /// patch vertex among the patch's quads, an arc vertex between its arc neighbours; with the complex, a
    /// node too (node_slide), else nodes stay.
    void find_slides(const Complex* cx) {
        for (std::uint32_t v = 0; v < nv_; ++v) {
            if (!fixed_[v]) continue;
            const std::uint32_t c = h_.vert_cell[v];
            if (h_.vert_dim[v] == 2 && c < surfaces_->patches.size() && !surfaces_->patches[c].tris.empty())
                slide_[v] = Slide::patch, slide_cells_[v] = {c};
            if (h_.vert_dim[v] == 1 && c < surfaces_->arcs.size() && surfaces_->arcs[c].xyz.size() >= 2)
                slide_[v] = Slide::arc, slide_cells_[v] = {c};
            if (h_.vert_dim[v] == 0 && cx) slide_[v] = node_slide(*cx, *surfaces_, Node{c}, slide_cells_[v]);
        }
        // neighbours on the surface: the corners next to v in the quads of its patches
        for (std::size_t q = 0; q < h_.quads.size(); ++q)
            for (int c = 0; c < 4; ++c) {
                const std::uint32_t v = h_.quads[q][c];
                const auto& cells = slide_cells_[v];
                if (slide_[v] != Slide::patch || std::find(cells.begin(), cells.end(), h_.quad_patch[q].v) == cells.end()) continue;
                on_cell_[v].push_back(h_.quads[q][(c + 1) % 4]);
                on_cell_[v].push_back(h_.quads[q][(c + 3) % 4]);
            }
        // neighbours on the curve: points of its arcs, or the nodes where those arcs end
        for (std::uint32_t v = 0; v < nv_; ++v) {
            if (slide_[v] != Slide::arc) continue;
            for (const std::uint32_t a : slide_cells_[v]) {
                const igm::ArcMap& am = surfaces_->arcs[a];
                const double tol = 1e-12 * (1.0 + am.xyz.front().norm() + am.xyz.back().norm());
                for (const std::uint32_t u : nbrs_[v]) {
                    const bool same_arc = h_.vert_dim[u] == 1 && h_.vert_cell[u] == a;
                    const bool end_node = h_.vert_dim[u] == 0 && ((h_.pos[u] - am.xyz.front()).norm() <= tol ||
                                                                  (h_.pos[u] - am.xyz.back()).norm() <= tol);
                    if (same_arc || end_node) on_cell_[v].push_back(u);
                }
            }
        }
        for (auto& n : on_cell_) sort_unique(n);
    }

    [[nodiscard]] Score score(std::uint32_t v) const {
        constexpr double kMargin = 0.05;
        Score s;
        for (const std::uint32_t i : hexes_of_[v]) {
            std::array<Vec3, 8> p;
            for (int c = 0; c < 8; ++c) p[c] = h_.pos[h_.hexes[i][c]];
            const std::array<double, 8> j = corner_jacobians(p);
            const double sj = *std::min_element(j.begin(), j.end());
            s.valid -= sj > 0 ? 0 : 1;
            s.least = std::min(s.least, sj);
            s.sum += sj;
            for (const double x : j) s.tangle += x < kMargin ? (kMargin - x) * (kMargin - x) : 0.0;
        }
        return s;
    }

    // never more inverted hexes; for a node also no lower sum: a node shapes every hex around it (a coarse
    // mesh is nodes only), and lifting the worst of a handful of hexes at the others' expense made coarsest
    // averages fall (prism 0.099 -> 0.016)
    [[nodiscard]] bool no_loss(std::uint32_t v, const Score& after, const Score& before) const {
        return after.valid >= before.valid && node_keeps_sum(v, after, before);
    }
    [[nodiscard]] bool node_keeps_sum(std::uint32_t v, const Score& after, const Score& before) const {
        return h_.vert_dim[v] != 0 || after.sum >= before.sum;
    }
    // an averaging move: at the same count the least must not drop either
    [[nodiscard]] bool smoother(std::uint32_t v, const Score& after, const Score& before) const {
        if (after.valid != before.valid) return after.valid > before.valid;
        return after.least >= before.least && no_loss(v, after, before);
    }
    // a compass step: strictly less tangled
    [[nodiscard]] bool untangler(std::uint32_t v, const Score& after, const Score& before) const {
        return after.tangle < before.tangle && no_loss(v, after, before);
    }
    // the rescue's compass step: less tangled, whatever the count (the rescue as a whole is checked)
    [[nodiscard]] bool tangle_only(std::uint32_t v, const Score& after, const Score& before) const {
        return after.tangle < before.tangle && node_keeps_sum(v, after, before);
    }

    [[nodiscard]] bool movable(std::uint32_t v) const { return !nbrs_[v].empty() && !(fixed_[v] && slide_[v] == Slide::none); }

    [[nodiscard]] Vec3 average(const std::vector<std::uint32_t>& of) const {
        Vec3 avg = Vec3::Zero();
        for (const std::uint32_t u : of) avg += h_.pos[u];
        return Vec3(avg / double(of.size()));
    }

    /// p moved onto v's cells: the nearest point of their images (a kept vertex that cannot slide: false)
    bool constrain(std::uint32_t v, Vec3& p) {
        if (!fixed_[v]) return true;
        if (slide_[v] == Slide::none) return false;
        Vec3 best = p;
        double d = std::numeric_limits<double>::infinity();
        for (const std::uint32_t c : slide_cells_[v]) {
            Vec3 q;
            if (slide_[v] == Slide::patch) {
                auto& g = grids_[c];
                if (!g) g = std::make_unique<TriangleGrid>(surfaces_->patches[c]);
                q = g->project(p);
            } else {
                q = project_on_arc(surfaces_->arcs[c], p);
            }
            if (const double e = (q - p).squaredNorm(); e < d) d = e, best = q;
        }
        p = best;
        return true;
    }

    /// v moved to target, kept when the rule holds, else put back
    bool try_at(std::uint32_t v, const Vec3& target, Rule accept) {
        const Vec3 old = h_.pos[v];
        if (target == old) return false;
        const Score before = score(v);
        h_.pos[v] = target;
        if ((this->*accept)(v, score(v), before)) return true;
        h_.pos[v] = old;
        return false;
    }

    /// v to its neighbours' average (on its cell for a kept vertex), by the averaging rule
    void average_move(std::uint32_t v) {
        const std::vector<std::uint32_t>& of = fixed_[v] ? on_cell_[v] : nbrs_[v];
        if (of.empty() || (slide_[v] == Slide::arc && of.size() != 2)) return;
        Vec3 target = average(of);
        if (constrain(v, target) && try_at(v, target, &Smoother::smoother)) ++kept_;
    }

    /// 6 axis and 8 diagonal steps from half the mean neighbour distance, halved when none is accepted
    void compass(std::uint32_t v, Rule accept) {
        double step = 0;
        for (const std::uint32_t u : nbrs_[v]) step += (h_.pos[u] - h_.pos[v]).norm();
        step *= 0.5 / double(nbrs_[v].size());
        for (int level = 0, tries = 0; level < 6 && tries < 48; ++tries) {
            bool moved = false;
            for (int d = 0; d < 14 && !moved; ++d) {
                Vec3 target = h_.pos[v];
                if (d < 6)
                    target[d / 2] += d % 2 ? -step : step;
                else  // the cube's diagonals: a corner is often opened most by a move across two axes
                    for (int k = 0; k < 3; ++k) target[k] += ((d - 6) >> k & 1 ? -step : step) * 0.57735026918962573;
                moved = constrain(v, target) && try_at(v, target, accept);
            }
            if (moved)
                ++kept_;
            else
                step *= 0.5, ++level;
        }
    }

    /// The corners of the hexes inverted now into tangled_, sorted; returns how many hexes are inverted.
    std::uint64_t gather_tangled() {
        tangled_.clear();
        std::uint64_t n = 0;
        for (std::uint32_t i = 0; i < h_.n_hexes(); ++i) {
            std::array<Vec3, 8> p;
            for (int c = 0; c < 8; ++c) p[c] = h_.pos[h_.hexes[i][c]];
            if (scaled_jacobian(p) > 0) continue;
            ++n;
            tangled_.insert(tangled_.end(), h_.hexes[i].begin(), h_.hexes[i].end());
        }
        sort_unique(tangled_);
        return n;
    }

    /// Where hexes stay inverted, every single move may invert a neighbour's hex: the compass trades inverted
    /// hexes for a lower tangle on the inverted hexes' corners and their neighbours, then the averaging; the
    /// whole attempt is kept only if the mesh ends with fewer inverted hexes.
    void rescue(std::uint32_t rounds) {
        const std::uint64_t before = gather_tangled();
        if (before == 0) return;
        const std::vector<Vec3> saved = h_.pos;
        const std::uint32_t kept_before = kept_;
        std::uint64_t after = before;
        for (std::uint32_t r = 0; r < rounds && after > 0; ++r) {
            std::vector<std::uint32_t> ring = tangled_;
            for (const std::uint32_t v : tangled_) ring.insert(ring.end(), nbrs_[v].begin(), nbrs_[v].end());
            sort_unique(ring);
            for (const std::uint32_t v : ring)
                if (movable(v)) compass(v, &Smoother::tangle_only);
            for (const std::uint32_t v : ring) average_move(v);
            after = gather_tangled();
        }
        if (after >= before) h_.pos = saved, kept_ = kept_before;
    }

    HexMesh& h_;
    const igm::IntegerGridMap* surfaces_;
    const std::uint32_t nv_;
    std::vector<std::vector<std::uint32_t>> hexes_of_, nbrs_;
    std::vector<std::uint8_t> fixed_;
    std::vector<Slide> slide_;
    std::vector<std::vector<std::uint32_t>> slide_cells_, on_cell_;
    std::vector<std::unique_ptr<TriangleGrid>> grids_;
    std::vector<std::uint32_t> tangled_;
    std::uint32_t kept_ = 0;
};

}  // namespace

std::uint32_t smooth_hexes(HexMesh& h, std::uint32_t rounds, const igm::IntegerGridMap* surfaces, const Complex* cx) {
    return Smoother(h, surfaces, cx).run(rounds);
}

std::vector<InvertedHex> explain_inverted(const HexMesh& h, const igm::IntegerGridMap* surfaces, const Complex* cx,
                                          std::uint64_t max_tries) {
    HexMesh copy = h;  // the Smoother holds a mutable mesh; explain() moves nothing
    return Smoother(copy, surfaces, cx).explain(max_tries);
}

Conformity check_conforming(const HexMesh& h, const Complex& cx) {
    using Key = QuadKey;
    auto sorted = [](Key k) {
        std::sort(k.begin(), k.end());
        return k;
    };
    Conformity c;
    for (const auto& x : h.hexes) {
        std::array<std::uint32_t, 8> s = x;
        std::sort(s.begin(), s.end());
        if (std::adjacent_find(s.begin(), s.end()) != s.end()) ++c.bad_quads;
    }
    const std::vector<Key> faces = sorted_hex_faces(h);
    std::vector<Key> boundary;
    for (std::size_t i = 0; i < faces.size();) {
        std::size_t j = i;
        while (j < faces.size() && faces[j] == faces[i]) ++j;
        const std::size_t k = j - i;
        if (k == 1) {
            ++c.boundary_quads;
            boundary.push_back(faces[i]);
        } else if (k == 2) {
            ++c.interior_quads;
        } else {
            ++c.bad_quads;
        }
        i = j;
    }
    std::vector<Key> boundary_patch_quads;
    for (std::size_t q = 0; q < h.quads.size(); ++q) {
        const Key k = sorted(h.quads[q]);
        const auto [lo, hi] = std::equal_range(faces.begin(), faces.end(), k);
        const bool on_boundary = cx.is_boundary(h.quad_patch[q]);
        if (hi - lo != (on_boundary ? 1 : 2)) ++c.patch_quads_not_faces;
        if (on_boundary) boundary_patch_quads.push_back(k);
    }
    std::sort(boundary_patch_quads.begin(), boundary_patch_quads.end());
    for (const Key& k : boundary)
        if (!std::binary_search(boundary_patch_quads.begin(), boundary_patch_quads.end(), k)) ++c.boundary_not_on_patch;
    return c;
}

}  // namespace hexc::hex
