#include "mesh/tet_mesh.hpp"

#include "core/str.hpp"
#include "mesh/flood_set.hpp"

#ifdef __linux__
#include <sys/mman.h>
#endif
#include <cstdint>

#include <algorithm>
#include <cassert>
#include <numeric>

namespace hexc {

using local::edge_face;
using local::edge_of;

using local::face_vert;

namespace {

/// Cyclic-orientation-insensitive comparison helper: true if (a,b,c) and (x,y,z) are the same cycle.
bool same_cycle(const std::array<Vert, 3>& p, const std::array<Vert, 3>& q) {
    for (int r = 0; r < 3; ++r)
        if (p[0] == q[r] && p[1] == q[(r + 1) % 3] && p[2] == q[(r + 2) % 3]) return true;
    return false;
}

}  // namespace

TetMesh TetMesh::from_arrays(std::span<const Vec3> positions, std::span<const std::array<std::uint32_t, 4>> tets,
                             std::span<const Vec3> uvw, OrientationPolicy policy) {
    const auto nv = static_cast<std::uint32_t>(positions.size());
    const auto nt = static_cast<std::uint32_t>(tets.size());
    if (!uvw.empty() && uvw.size() != 4 * tets.size())
        throw MeshError(str("uvw has ", uvw.size(), " corners, expected 4 x ", nt, " tets"));
    TetMesh m;
    m.vert_pos.assign(positions.begin(), positions.end());
    for (std::uint32_t v = 0; v < nv; ++v)
        if (!m.vert_pos[v].allFinite()) throw MeshError(str("vertex ", v, ": non-finite position"));
    m.vert_hf.assign(nv, HalfFace{});
    m.vert_gen.assign(nv, 0);
    m.tet_vert.resize(4 * std::size_t{nt});
    m.tet_uvw.resize(4 * std::size_t{nt});
    m.tet_adj.assign(4 * std::size_t{nt}, HalfFace{});
    m.tet_edge.resize(6 * std::size_t{nt});
    m.tet_gen.assign(nt, 0);
    for (std::uint32_t t = 0; t < nt; ++t) {
        std::array<std::uint32_t, 4> q = tets[t];
        for (int i = 0; i < 4; ++i) {
            if (q[i] >= nv) throw MeshError(str("tet ", t, ": vertex index ", q[i], " out of range [0, ", nv, ")"));
            for (int j = 0; j < i; ++j)
                if (q[i] == q[j]) throw MeshError(str("tet ", t, ": vertex ", q[i], " repeated"));
        }
        std::array<Vec3, 4> c;
        for (int i = 0; i < 4; ++i) c[i] = uvw.empty() ? positions[q[i]] : uvw[4 * t + i];
        const int o = orient3d(positions[q[0]], positions[q[1]], positions[q[2]], positions[q[3]]);
        if (o == 0) throw MeshError(str("tet ", t, ": zero volume (degenerate)"));
        if (o < 0) {
            if (policy == OrientationPolicy::reject)
                throw MeshError(str("tet ", t, ": negative volume (inverted); vertices ", q[0], " ", q[1], " ", q[2], " ", q[3]));
            std::swap(q[2], q[3]);
            std::swap(c[2], c[3]);
        }
        for (int i = 0; i < 4; ++i) {
            m.tet_vert[4 * t + i] = Vert{q[i]};
            m.tet_uvw[4 * t + i] = c[i];
        }
    }
    // Faces: sort the 4T sorted vertex triples; equal keys are the two sides of one face.
    struct FaceKey {
        std::array<std::uint32_t, 3> k;
        std::uint32_t h;
    };
    std::vector<FaceKey> faces(4 * std::size_t{nt});
    for (std::uint32_t t = 0; t < nt; ++t)
        for (int lf = 0; lf < 4; ++lf) {
            std::array<std::uint32_t, 3> k;
            for (int i = 0; i < 3; ++i) k[i] = m.tet_vert[4 * t + face_vert[lf][i]].v;
            std::sort(k.begin(), k.end());
            faces[4 * t + lf] = {k, 4 * t + lf};
        }
    std::sort(faces.begin(), faces.end(), [](const FaceKey& a, const FaceKey& b) {
        return a.k != b.k ? a.k < b.k : a.h < b.h;
    });
    for (std::size_t i = 0; i < faces.size();) {
        std::size_t j = i + 1;
        while (j < faces.size() && faces[j].k == faces[i].k) ++j;
        if (j - i > 2)
            throw MeshError(str("face (", faces[i].k[0], " ", faces[i].k[1], " ", faces[i].k[2], ") is shared by ", j - i, " tets (non-manifold), e.g. tets ", faces[i].h / 4, " and ", faces[i + 1].h / 4, " and ", faces[i + 2].h / 4));
        if (j - i == 2) {
            const HalfFace h0{faces[i].h}, h1{faces[i + 1].h};
            if (same_cycle(m.hf_verts(h0), m.hf_verts(h1)))
                throw MeshError(str("tets ", h0.v / 4, " and ", h1.v / 4, " lie on the same side of their shared face (overlap)"));
            m.tet_adj[h0.v] = h1;
            m.tet_adj[h1.v] = h0;
        }
        i = j;
    }
    // Edges: the same with sorted vertex pairs.
    struct EdgeKey {
        std::uint32_t a, b, slot;
    };
    std::vector<EdgeKey> edges(6 * std::size_t{nt});
    for (std::uint32_t t = 0; t < nt; ++t)
        for (int k = 0; k < 6; ++k) {
            std::uint32_t a = m.tet_vert[4 * t + local::edge_vert[k][0]].v, b = m.tet_vert[4 * t + local::edge_vert[k][1]].v;
            if (a > b) std::swap(a, b);
            edges[6 * t + k] = {a, b, 6 * t + static_cast<std::uint32_t>(k)};
        }
    std::sort(edges.begin(), edges.end(), [](const EdgeKey& x, const EdgeKey& y) {
        return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.slot < y.slot;
    });
    for (std::size_t i = 0; i < edges.size();) {
        const Edge e{static_cast<std::uint32_t>(m.edge_gen.size())};
        m.edge_vert.push_back(Vert{edges[i].a});
        m.edge_vert.push_back(Vert{edges[i].b});
        const std::uint32_t t = edges[i].slot / 6, k = edges[i].slot % 6;
        m.edge_hf.push_back(hf(Tet{t}, edge_face[k][0]));
        m.edge_gen.push_back(0);
        std::size_t j = i;
        for (; j < edges.size() && edges[j].a == edges[i].a && edges[j].b == edges[i].b; ++j)
            m.tet_edge[edges[j].slot] = e;
        i = j;
    }
    for (std::uint32_t t = 0; t < nt; ++t)
        for (int i = 0; i < 4; ++i) m.vert_hf[m.tet_vert[4 * t + i].v] = hf(Tet{t}, (i + 1) & 3);
    for (std::uint32_t v = 0; v < nv; ++v)
        if (!m.vert_hf[v].valid()) throw MeshError(str("vertex ", v, " is not used by any tet"));
    m.n_tets_ = nt;
    m.n_verts_ = nv;
    m.n_edges_ = static_cast<std::uint32_t>(m.edge_gen.size());
    return m;
}

std::uint32_t TetMesh::n_faces() const {
    std::uint64_t boundary = 0;
    for (std::uint32_t t = 0; t < tet_capacity(); ++t)
        if (alive(Tet{t}))
            for (int lf = 0; lf < 4; ++lf) boundary += !tet_adj[4 * t + lf].valid();
    return static_cast<std::uint32_t>((4 * std::uint64_t{n_tets_} + boundary) / 2);
}

std::size_t TetMesh::memory_bytes() const {
    auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
    return b(tet_vert) + b(tet_adj) + b(tet_edge) + b(tet_uvw) + b(tet_gen) + b(edge_vert) + b(edge_hf) +
           b(edge_gen) + b(vert_pos) + b(vert_hf) + b(vert_gen);
}

namespace {

/// Reserves and asks the kernel for transparent huge pages on the reserved range: bulk refinement
/// then takes ~10x fewer page faults (measured: bench/, BM_refine_derefine_cycle). Advisory only.
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
    v.reserve(n);
#ifdef __linux__
    constexpr std::uintptr_t page = 4096;
    const auto begin = (reinterpret_cast<std::uintptr_t>(v.data()) + page - 1) & ~(page - 1);
    const auto end = (reinterpret_cast<std::uintptr_t>(v.data() + v.capacity())) & ~(page - 1);
    if (end > begin + (std::uintptr_t{2} << 20)) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#endif
}

}  // namespace

void TetMesh::reserve(std::size_t verts, std::size_t edges, std::size_t tets) {
    reserve_huge(tet_vert, 4 * tets);
    reserve_huge(tet_adj, 4 * tets);
    reserve_huge(tet_edge, 6 * tets);
    reserve_huge(tet_uvw, 4 * tets);
    reserve_huge(tet_gen, tets);
    reserve_huge(edge_vert, 2 * edges);
    reserve_huge(edge_hf, edges);
    reserve_huge(edge_gen, edges);
    reserve_huge(vert_pos, verts);
    reserve_huge(vert_hf, verts);
    reserve_huge(vert_gen, verts);
}

double TetMesh::volume6(Tet t) const {
    return det3(pos(vert(t, 0)), pos(vert(t, 1)), pos(vert(t, 2)), pos(vert(t, 3)));
}

Edge TetMesh::find_edge(Vert a, Vert b) const {
    auto& star = scratch_.nav;
    vert_star(a, star);
    for (const Tet t : star) {
        const int la = local_vert(t, a), lb = local_vert(t, b);
        if (lb >= 0) return edge(t, edge_of[la][lb]);
    }
    return Edge{};
}

void TetMesh::edge_ring(Edge e, std::vector<RingTet>& out) const {
    out.clear();
    const Vert a = edge_v(e, 0), b = edge_v(e, 1);
    auto make = [&](Tet t) {
        const auto la = static_cast<std::uint8_t>(local_vert(t, a));
        const auto lb = static_cast<std::uint8_t>(local_vert(t, b));
        const auto& cd = local::others_even[la][lb];
        return RingTet{t, la, lb, cd[0], cd[1]};
    };
    // Walk forwards (across the face opposite c) from the anchor: all the way round for an interior
    // edge, which then starts at the anchor's tet. One visit per tet.
    const Tet t0 = tet_of(edge_hf[e.v]);
    RingTet r = make(t0);
    for (;;) {
        out.push_back(r);
        const HalfFace next = tet_adj[4 * r.t.v + r.lc];
        if (!next.valid()) break;
        const Tet t = tet_of(next);
        if (t == t0) return;
        r = make(t);
    }
    // Open ring: the part before t0 (backwards across the face opposite d, to the boundary) goes first.
    const std::size_t n_fwd = out.size();
    for (HalfFace back = tet_adj[4 * t0.v + out.front().ld]; back.valid();) {
        r = make(tet_of(back));
        out.push_back(r);
        back = tet_adj[4 * r.t.v + r.ld];
    }
    std::rotate(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n_fwd), out.end());
    std::reverse(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(out.size() - n_fwd));
}

bool TetMesh::is_boundary(Edge e) const {
    auto& ring = scratch_.nav_ring;
    edge_ring(e, ring);
    // The walk starts at a boundary face whenever there is one.
    return !tet_adj[4 * ring.front().t.v + ring.front().ld].valid();
}

void TetMesh::vert_star(Vert v, std::vector<Tet>& out) const {
    out.clear();
    FloodSet seen(scratch_.star_seen);
    const Tet t0 = tet_of(vert_hf[v.v]);
    seen.insert(t0.v);
    out.push_back(t0);
    for (std::size_t i = 0; i < out.size(); ++i) {
        const Vert* q = &tet_vert[4 * out[i].v];
        const HalfFace* a = &tet_adj[4 * out[i].v];
        for (int lf = 0; lf < 4; ++lf) {
            if (q[lf] == v) continue;  // the face opposite v leaves the star
            const HalfFace n = a[lf];
            if (n.valid() && seen.insert(tet_of(n).v)) out.push_back(tet_of(n));
        }
    }
}

bool TetMesh::is_boundary(Vert v) const {
    auto& star = scratch_.nav;
    vert_star(v, star);
    for (const Tet t : star) {
        const int lv = local_vert(t, v);
        for (int lf = 0; lf < 4; ++lf)
            if (lf != lv && !tet_adj[4 * t.v + lf].valid()) return true;
    }
    return false;
}

void TetMesh::vert_link(Vert v, std::vector<HalfFace>& out) const {
    out.clear();
    auto& star = scratch_.nav;
    vert_star(v, star);
    for (const Tet t : star) out.push_back(hf(t, local_vert(t, v)));
}

void TetMesh::edge_link(Edge e, std::vector<Vert>& out) const {
    out.clear();
    auto& ring = scratch_.nav_ring;
    edge_ring(e, ring);
    for (const RingTet& r : ring) out.push_back(vert(r.t, r.lc));
    if (!tet_adj[4 * ring.front().t.v + ring.front().ld].valid()) out.push_back(vert(ring.back().t, ring.back().ld));
}

void TetMesh::vert_neighbors(Vert v, std::vector<Vert>& out) const {
    out.clear();
    auto& star = scratch_.nav;
    vert_star(v, star);
    for (const Tet t : star)
        for (int i = 0; i < 4; ++i) {
            const Vert w = vert(t, i);
            if (w != v && std::find(out.begin(), out.end(), w) == out.end()) out.push_back(w);
        }
}

Tet TetMesh::grow_tet() {
    const Tet t{static_cast<std::uint32_t>(tet_gen.size())};
    tet_vert.resize(tet_vert.size() + 4);
    tet_adj.resize(tet_adj.size() + 4);
    tet_edge.resize(tet_edge.size() + 6);
    tet_uvw.resize(tet_uvw.size() + 4);
    tet_gen.push_back(0);
    return t;
}

Edge TetMesh::grow_edge() {
    const Edge e{static_cast<std::uint32_t>(edge_gen.size())};
    edge_vert.resize(edge_vert.size() + 2);
    edge_hf.emplace_back();
    edge_gen.push_back(0);
    return e;
}

Vert TetMesh::grow_vert() {
    const Vert v{static_cast<std::uint32_t>(vert_gen.size())};
    vert_pos.emplace_back();
    vert_hf.emplace_back();
    vert_gen.push_back(0);
    return v;
}

void TetMesh::free_tet(Tet t) {
    assert(alive(t));
    --n_tets_;
    ++tet_gen[t.v];
    for (int i = 0; i < 4; ++i) tet_vert[4 * t.v + i] = Vert{};
    tet_adj[4 * t.v] = tet_free.valid() ? hf(tet_free, 0) : HalfFace{};
    for (int i = 1; i < 4; ++i) tet_adj[4 * t.v + i] = HalfFace{};
    tet_free = t;
}

void TetMesh::free_edge(Edge e) {
    assert(alive(e));
    --n_edges_;
    ++edge_gen[e.v];
    edge_vert[2 * e.v] = edge_vert[2 * e.v + 1] = Vert{};
    edge_hf[e.v] = HalfFace{edge_free.v};
    edge_free = e;
}

void TetMesh::free_vert(Vert v) {
    assert(alive(v));
    --n_verts_;
    ++vert_gen[v.v];
    vert_hf[v.v] = HalfFace{vert_free.v};
    vert_free = v;
}

Compaction TetMesh::compact() {
    Compaction c;
    c.tet.assign(tet_capacity(), Tet{});
    c.edge.assign(edge_capacity(), Edge{});
    c.vert.assign(vert_capacity(), Vert{});
    std::uint32_t nt = 0, ne = 0, nv = 0;
    for (std::uint32_t i = 0; i < tet_capacity(); ++i)
        if (alive(Tet{i})) c.tet[i] = Tet{nt++};
    for (std::uint32_t i = 0; i < edge_capacity(); ++i)
        if (alive(Edge{i})) c.edge[i] = Edge{ne++};
    for (std::uint32_t i = 0; i < vert_capacity(); ++i)
        if (alive(Vert{i})) c.vert[i] = Vert{nv++};

    std::vector<Vert> tv(4 * std::size_t{nt});
    std::vector<HalfFace> ta(4 * std::size_t{nt});
    std::vector<Edge> te(6 * std::size_t{nt});
    std::vector<Vec3> tu(4 * std::size_t{nt});
    for (std::uint32_t i = 0; i < tet_capacity(); ++i) {
        const Tet n = c.tet[i];
        if (!n.valid()) continue;
        for (int j = 0; j < 4; ++j) {
            tv[4 * n.v + j] = c.vert[tet_vert[4 * i + j].v];
            const HalfFace a = tet_adj[4 * i + j];
            ta[4 * n.v + j] = a.valid() ? c.half_face(a) : HalfFace{};
            tu[4 * n.v + j] = tet_uvw[4 * i + j];
        }
        for (int k = 0; k < 6; ++k) te[6 * n.v + k] = c.edge[tet_edge[6 * i + k].v];
    }
    std::vector<Vert> ev(2 * std::size_t{ne});
    std::vector<HalfFace> eh(ne);
    for (std::uint32_t i = 0; i < edge_capacity(); ++i) {
        const Edge n = c.edge[i];
        if (!n.valid()) continue;
        ev[2 * n.v] = c.vert[edge_vert[2 * i].v];
        ev[2 * n.v + 1] = c.vert[edge_vert[2 * i + 1].v];
        eh[n.v] = c.half_face(edge_hf[i]);
    }
    std::vector<Vec3> vp(nv);
    std::vector<HalfFace> vh(nv);
    for (std::uint32_t i = 0; i < vert_capacity(); ++i) {
        const Vert n = c.vert[i];
        if (!n.valid()) continue;
        vp[n.v] = vert_pos[i];
        vh[n.v] = c.half_face(vert_hf[i]);
    }
    tet_vert = std::move(tv);
    tet_adj = std::move(ta);
    tet_edge = std::move(te);
    tet_uvw = std::move(tu);
    tet_gen.assign(nt, 0);
    edge_vert = std::move(ev);
    edge_hf = std::move(eh);
    edge_gen.assign(ne, 0);
    vert_pos = std::move(vp);
    vert_hf = std::move(vh);
    vert_gen.assign(nv, 0);
    tet_free = Tet{};
    edge_free = Edge{};
    vert_free = Vert{};
    if (listener) listener->on_compact(*this, c);
    return c;
}

}  // namespace hexc
