#include "check/check_topology.hpp"

#include <algorithm>
#include <array>
#include <unordered_map>

#include "check/report.hpp"
#include "core/str.hpp"

namespace hexc {

namespace {

using check_detail::Reporter;

std::uint64_t pair_key(Vert a, Vert b) {
    if (a.v > b.v) std::swap(a, b);
    return (std::uint64_t{a.v} << 32) | b.v;
}

bool face_contains(const TetMesh& m, HalfFace h, Vert x) {
    for (const Vert v : m.hf_verts(h))
        if (v == x) return true;
    return false;
}

bool check_free_list(const TetMesh& m, Reporter& rep) {
    auto walk = [&](const char* kind, std::uint32_t head, std::uint32_t cap, auto alive, auto next,
                    std::uint32_t n_live) {
        std::vector<bool> seen(cap, false);
        std::uint32_t n = 0;
        for (std::uint32_t x = head; x != NONE; x = next(x)) {
            if (x >= cap) return rep("free.list", kind, " free list points outside the store: ", x);
            if (alive(x)) return rep("free.list", kind, " ", x, " is on the free list but alive");
            if (seen[x]) return rep("free.list", kind, " free list has a cycle at ", x);
            seen[x] = true;
            ++n;
        }
        if (n + n_live != cap)
            return rep("free.list", kind, " free list holds ", n, " ids, but ", cap - n_live, " are dead");
        return false;
    };
    if (walk("tet", m.tet_free.v, m.tet_capacity(), [&](std::uint32_t x) { return m.alive(Tet{x}); },
             [&](std::uint32_t x) { return m.tet_adj[4 * x].valid() ? tet_of(m.tet_adj[4 * x]).v : NONE; },
             m.n_tets()))
        return true;
    if (walk("edge", m.edge_free.v, m.edge_capacity(), [&](std::uint32_t x) { return m.alive(Edge{x}); },
             [&](std::uint32_t x) { return m.edge_hf[x].v; }, m.n_edges()))
        return true;
    return walk("vert", m.vert_free.v, m.vert_capacity(), [&](std::uint32_t x) { return m.alive(Vert{x}); },
                [&](std::uint32_t x) { return m.vert_hf[x].v; }, m.n_verts());
}

}  // namespace

std::vector<Violation> check_topology(const TetMesh& m, CheckOptions opt) {
    std::vector<Violation> out;
    Reporter rep{out, opt.all};
    const std::uint32_t T = m.tet_capacity(), E = m.edge_capacity(), V = m.vert_capacity();
    if (m.tet_vert.size() != 4 * std::size_t{T} || m.tet_adj.size() != 4 * std::size_t{T} ||
        m.tet_edge.size() != 6 * std::size_t{T} || m.tet_uvw.size() != 4 * std::size_t{T} ||
        m.edge_vert.size() != 2 * std::size_t{E} || m.edge_hf.size() != E || m.vert_pos.size() != V ||
        m.vert_hf.size() != V) {
        rep("store.size", "array sizes disagree with the generation arrays");
        return out;
    }
    std::uint32_t nt = 0, ne = 0, nv = 0;
    for (std::uint32_t i = 0; i < T; ++i) nt += m.alive(Tet{i});
    for (std::uint32_t i = 0; i < E; ++i) ne += m.alive(Edge{i});
    for (std::uint32_t i = 0; i < V; ++i) nv += m.alive(Vert{i});
    if (nt != m.n_tets() || ne != m.n_edges() || nv != m.n_verts())
        if (rep("alive.count", "live tets/edges/verts ", nt, "/", ne, "/", nv, " but counters say ", m.n_tets(), "/",
                m.n_edges(), "/", m.n_verts()))
            return out;

    std::vector<bool> vert_used(V, false), edge_used(E, false);
    for (std::uint32_t i = 0; i < T; ++i) {
        const Tet t{i};
        if (!m.alive(t)) continue;
        for (int a = 0; a < 4; ++a) {
            const Vert v = m.vert(t, a);
            if (!m.alive(v)) {
                if (rep("tet.vert", "tet ", i, " corner ", a, ": vertex ", v.v, " is not alive")) return out;
                continue;
            }
            vert_used[v.v] = true;
            for (int b = 0; b < a; ++b)
                if (m.vert(t, b) == v && rep("tet.vert", "tet ", i, ": vertex ", v.v, " repeated")) return out;
        }
        for (int k = 0; k < 6; ++k) {
            const Edge e = m.edge(t, k);
            if (!m.alive(e)) {
                if (rep("tet.edge", "tet ", i, " local edge ", k, ": edge ", e.v, " is not alive")) return out;
                continue;
            }
            edge_used[e.v] = true;
            const Vert x = m.vert(t, local::edge_vert[k][0]), y = m.vert(t, local::edge_vert[k][1]);
            if (pair_key(x, y) != pair_key(m.edge_v(e, 0), m.edge_v(e, 1)))
                if (rep("tet.edge", "tet ", i, " local edge ", k, ": edge ", e.v, " joins ", m.edge_v(e, 0).v, "-",
                        m.edge_v(e, 1).v, ", the tet has ", x.v, "-", y.v))
                    return out;
        }
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(t, lf), o = m.opp(h);
            if (!o.valid()) continue;
            if (!m.alive(tet_of(o))) {
                if (rep("adj.involution", "tet ", i, " lf ", lf, ": adj ", o.v, " is in dead tet ", tet_of(o).v))
                    return out;
                continue;
            }
            if (m.opp(o) != h)
                if (rep("adj.involution", "tet ", i, " lf ", lf, ": adj ", o.v, " not reciprocal (its adj is ",
                        m.opp(o).v, ")"))
                    return out;
            const auto p = m.hf_verts(h), q = m.hf_verts(o);
            // opposite orientation: q is a rotation of (p0, p2, p1)
            const std::array<Vert, 3> r{p[0], p[2], p[1]};
            bool ok = false;
            for (int s = 0; s < 3 && !ok; ++s) ok = q[0] == r[s] && q[1] == r[(s + 1) % 3] && q[2] == r[(s + 2) % 3];
            if (!ok && rep("adj.triple", "tet ", i, " lf ", lf, " (", p[0].v, " ", p[1].v, " ", p[2].v,
                           ") is glued to half-face ", o.v, " (", q[0].v, " ", q[1].v, " ", q[2].v, ")"))
                return out;
        }
        if (orient3d(m.pos(m.vert(t, 0)), m.pos(m.vert(t, 1)), m.pos(m.vert(t, 2)), m.pos(m.vert(t, 3))) <= 0)
            if (rep("tet.volume", "tet ", i, " has non-positive volume (6V = ", m.volume6(t), ")")) return out;
    }
    // A face triple seen on two unglued half-faces (or more than twice) means a hole in the adjacency.
    {
        std::vector<std::pair<std::array<std::uint32_t, 3>, std::uint32_t>> faces;
        faces.reserve(4 * std::size_t{m.n_tets()});
        for (std::uint32_t i = 0; i < T; ++i)
            if (m.alive(Tet{i}))
                for (int lf = 0; lf < 4; ++lf) {
                    const auto f = m.hf_verts(hf(Tet{i}, lf));
                    std::array<std::uint32_t, 3> k{f[0].v, f[1].v, f[2].v};
                    std::sort(k.begin(), k.end());
                    faces.emplace_back(k, 4 * i + lf);
                }
        std::sort(faces.begin(), faces.end());
        for (std::size_t i = 0; i < faces.size();) {
            std::size_t j = i + 1;
            while (j < faces.size() && faces[j].first == faces[i].first) ++j;
            const bool glued = j - i == 2 && m.tet_adj[faces[i].second] == HalfFace{faces[i + 1].second};
            if ((j - i > 2 || (j - i == 2 && !glued)) &&
                rep("adj.manifold", "face (", faces[i].first[0], " ", faces[i].first[1], " ", faces[i].first[2], ") on ",
                    j - i, " half-faces, e.g. ", faces[i].second, " and ", faces[i + 1].second, ", not glued as a pair"))
                return out;
            i = j;
        }
    }
    {
        std::unordered_map<std::uint64_t, std::uint32_t> seen;  // a pair hash: fine in the checker
        seen.reserve(m.n_edges());
        for (std::uint32_t i = 0; i < E; ++i) {
            const Edge e{i};
            if (!m.alive(e)) continue;
            const Vert a = m.edge_v(e, 0), b = m.edge_v(e, 1);
            if (!m.alive(a) || !m.alive(b) || a == b) {
                if (rep("edge.vert", "edge ", i, ": endpoints ", a.v, " ", b.v, " are not two live vertices")) return out;
                continue;
            }
            const auto [it, fresh] = seen.emplace(pair_key(a, b), i);
            if (!fresh && rep("edge.duplicate", "edges ", it->second, " and ", i, " both join ", a.v, "-", b.v))
                return out;
            if (!edge_used[i] && rep("edge.used", "edge ", i, " is used by no live tet")) return out;
            const HalfFace h = m.edge_hf[i];
            if (!h.valid() || !m.alive(tet_of(h)) || !face_contains(m, h, a) || !face_contains(m, h, b))
                if (rep("edge.anchor", "edge ", i, ": edge_hf ", h.v, " is not a live half-face containing it")) return out;
        }
    }
    for (std::uint32_t i = 0; i < V; ++i) {
        const Vert v{i};
        if (!m.alive(v)) continue;
        if (!vert_used[i] && rep("vert.used", "vertex ", i, " is used by no live tet")) return out;
        const HalfFace h = m.vert_hf[i];
        if (!h.valid() || !m.alive(tet_of(h)) || !face_contains(m, h, v))
            if (rep("vert.anchor", "vertex ", i, ": vert_hf ", h.v, " is not a live half-face containing it")) return out;
    }
    check_free_list(m, rep);
    return out;
}

std::string first_violation(const std::vector<Violation>& v) {
    return v.empty() ? std::string{} : v.front().rule + ": " + v.front().detail;
}

}  // namespace hexc
