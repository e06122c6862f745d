#include "hex/hex_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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

double scaled_jacobian(const std::array<Vec3, 8>& p) {
    double sj = std::numeric_limits<double>::infinity();
    for (int c = 0; c < 8; ++c) {
        const auto& b = kCorner[c];
        std::array<Vec3, 3> e;
        for (int d = 0; d < 3; ++d) {
            std::array<int, 3> o = b;
            o[d] = 1 - o[d];
            e[d] = (p[vtk_index(o[0], o[1], o[2])] - p[c]) * (b[d] ? -1.0 : 1.0);
        }
        const double l = e[0].norm() * e[1].norm() * e[2].norm();
        sj = std::min(sj, l > 0 ? e[0].dot(e[1].cross(e[2])) / l : 0.0);
    }
    return sj;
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

std::uint32_t smooth_interior(HexMesh& h, std::uint32_t rounds) {
    // vertex -> hexes and vertex -> hex-edge neighbours, as sorted CSR-like lists
    const std::uint32_t nv = h.n_verts();
    std::vector<std::vector<std::uint32_t>> hexes_of(nv), nbrs(nv);
    constexpr std::array<std::array<int, 2>, 12> kEdge{
        {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}}};
    for (std::uint32_t i = 0; i < h.n_hexes(); ++i) {
        for (const std::uint32_t v : h.hexes[i]) hexes_of[v].push_back(i);
        for (const auto& e : kEdge) {
            nbrs[h.hexes[i][e[0]]].push_back(h.hexes[i][e[1]]);
            nbrs[h.hexes[i][e[1]]].push_back(h.hexes[i][e[0]]);
        }
    }
    for (auto& n : nbrs) {
        std::sort(n.begin(), n.end());
        n.erase(std::unique(n.begin(), n.end()), n.end());
    }
    // fixed: vertices on the domain's boundary (a face of one hex only) and on features (their cell's
    // flags, or a quad of a feature patch); everything else may leave its cell's image, which inside the
    // domain is no constraint on the hex mesh
    std::vector<std::uint8_t> fixed(nv, 0);
    const std::vector<QuadKey> faces = sorted_hex_faces(h);
    for (std::size_t a = 0; a < faces.size();) {
        std::size_t b = a + 1;
        while (b < faces.size() && faces[b] == faces[a]) ++b;
        if (b - a == 1)
            for (const std::uint32_t v : faces[a]) fixed[v] = 1;
        a = b;
    }
    for (std::uint32_t v = 0; v < nv; ++v)
        if (h.vert_flags[v] & flag_feature) fixed[v] = 1;
    for (std::size_t q = 0; q < h.quads.size(); ++q)
        if (h.quad_flags[q] & flag_feature)
            for (const std::uint32_t v : h.quads[q]) fixed[v] = 1;
    auto worst = [&](std::uint32_t v) {
        double w = std::numeric_limits<double>::infinity();
        for (const std::uint32_t i : hexes_of[v]) {
            std::array<Vec3, 8> p;
            for (int c = 0; c < 8; ++c) p[c] = h.pos[h.hexes[i][c]];
            w = std::min(w, scaled_jacobian(p));
        }
        return w;
    };
    std::uint32_t kept = 0;
    for (std::uint32_t r = 0; r < rounds; ++r)
        for (std::uint32_t v = 0; v < nv; ++v) {
            if (fixed[v] || nbrs[v].empty()) continue;
            Vec3 avg = Vec3::Zero();
            for (const std::uint32_t u : nbrs[v]) avg += h.pos[u];
            avg /= double(nbrs[v].size());
            const Vec3 old = h.pos[v];
            const double before = worst(v);
            h.pos[v] = avg;
            if (worst(v) >= before)
                ++kept;
            else
                h.pos[v] = old;
        }
    return kept;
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
