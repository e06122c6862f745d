#include "mesh/spatial_sort.hpp"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace hexc {

namespace {

constexpr int kBits = 21;  // 3 x 21 = 63 bits

/// Skilling's transform ("Programming the Hilbert curve", AIP Conf. Proc. 707, 2004): the coordinates
/// become the "transposed" Hilbert index, whose bits interleaved (most significant first) are the key.
void axes_to_transpose(std::uint32_t (&x)[3]) {
    const std::uint32_t m = 1u << (kBits - 1);
    for (std::uint32_t q = m; q > 1; q >>= 1) {  // undo the excess work of the reflected Gray code
        const std::uint32_t p = q - 1;
        for (auto& xi : x) {
            if (xi & q) {
                x[0] ^= p;  // invert the low bits of axis 0
            } else {
                const std::uint32_t t = (x[0] ^ xi) & p;  // exchange the low bits of axes 0 and i
                x[0] ^= t;
                xi ^= t;
            }
        }
    }
    x[1] ^= x[0];  // Gray encode
    x[2] ^= x[1];
    std::uint32_t t = 0;
    for (std::uint32_t q = m; q > 1; q >>= 1)
        if (x[2] & q) t ^= q - 1;
    for (auto& xi : x) xi ^= t;
}

}  // namespace

std::uint64_t hilbert_key(const Vec3& p, const Vec3& lo, const Vec3& hi) {
    constexpr double kMax = static_cast<double>((1u << kBits) - 1);
    std::uint32_t x[3];
    for (int i = 0; i < 3; ++i) {
        const double ext = hi[i] - lo[i];
        const double s = ext > 0 ? (p[i] - lo[i]) / ext : 0.0;
        x[i] = static_cast<std::uint32_t>(std::clamp(s, 0.0, 1.0) * kMax);
    }
    axes_to_transpose(x);
    std::uint64_t key = 0;
    for (int b = kBits - 1; b >= 0; --b)
        for (const std::uint32_t xi : x) key = key << 1 | ((xi >> b) & 1u);
    return key;
}

namespace {

/// Ids 0..n-1 with alive(id), in increasing key order (ties by id).
template <class Id, class Key>
std::vector<std::uint32_t> sorted_live(const TetMesh& m, std::uint32_t n, Key key) {
    std::vector<std::uint32_t> ids;
    std::vector<std::uint64_t> k(n, 0);
    for (std::uint32_t i = 0; i < n; ++i)
        if (m.alive(Id{i})) {
            ids.push_back(i);
            k[i] = key(i);
        }
    std::stable_sort(ids.begin(), ids.end(), [&](std::uint32_t a, std::uint32_t b) { return k[a] < k[b]; });
    return ids;
}

}  // namespace

Compaction spatial_sort(TetMesh& m) {
    Vec3 lo = Vec3::Constant(0.0), hi = Vec3::Constant(0.0);
    bool first = true;
    for (std::uint32_t v = 0; v < m.vert_capacity(); ++v) {
        if (!m.alive(Vert{v})) continue;
        lo = first ? m.vert_pos[v] : Vec3(lo.cwiseMin(m.vert_pos[v]));
        hi = first ? m.vert_pos[v] : Vec3(hi.cwiseMax(m.vert_pos[v]));
        first = false;
    }
    const std::vector<std::uint32_t> vo = sorted_live<Vert>(m, m.vert_capacity(), [&](std::uint32_t v) {
        return hilbert_key(m.vert_pos[v], lo, hi);
    });
    const std::vector<std::uint32_t> to = sorted_live<Tet>(m, m.tet_capacity(), [&](std::uint32_t t) {
        Vec3 c = Vec3::Zero();
        for (int i = 0; i < 4; ++i) c += 0.25 * m.pos(m.vert(Tet{t}, i));
        return hilbert_key(c, lo, hi);
    });
    Compaction c;
    c.vert.assign(m.vert_capacity(), Vert{});
    c.tet.assign(m.tet_capacity(), Tet{});
    c.edge.assign(m.edge_capacity(), Edge{});
    std::vector<Vec3> pos(vo.size());
    for (std::uint32_t i = 0; i < vo.size(); ++i) {
        c.vert[vo[i]] = Vert{i};
        pos[i] = m.vert_pos[vo[i]];
    }
    std::vector<std::array<std::uint32_t, 4>> tets(to.size());
    std::vector<Vec3> uvw(4 * to.size());
    for (std::uint32_t i = 0; i < to.size(); ++i)
        for (int k = 0; k < 4; ++k) {
            tets[i][static_cast<std::size_t>(k)] = c.vert[m.vert(Tet{to[i]}, k).v].v;
            uvw[4 * i + k] = m.tet_uvw[4 * std::size_t{to[i]} + k];
            c.tet[to[i]] = Tet{i};
        }
    // NB: from_arrays cannot throw here: the live tets of a valid mesh are a valid input, in their order.
    TetMesh sorted = TetMesh::from_arrays(pos, tets, uvw, OrientationPolicy::reject);
    // Corner order is kept, so local edge k of a tet is the same edge before and after.
    for (std::uint32_t i = 0; i < to.size(); ++i)
        for (int k = 0; k < 6; ++k) c.edge[m.edge(Tet{to[i]}, k).v] = sorted.edge(Tet{i}, k);
    MeshListener* listener = m.listener;
    m = std::move(sorted);
    m.listener = listener;
    if (listener) listener->on_compact(m, c);
    return c;
}

}  // namespace hexc
