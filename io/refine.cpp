#include "io/refine.hpp"

#include <chrono>
#include <ctime>
#include <cmath>
#include <stdexcept>

#include "core/local.hpp"
#include "core/predicates.hpp"
#include "core/str.hpp"
#include "mesh/subdivide.hpp"

namespace hexc::io {

std::uint64_t refined_tet_count(std::uint64_t tets, std::uint32_t levels) {
    for (std::uint32_t l = 0; l < levels && tets; ++l) {
        if (tets > UINT64_MAX / 8) return UINT64_MAX;
        tets *= 8;
    }
    return tets;
}

std::uint64_t max_tets() {
    return (NONE - 3) / 4;
}

namespace {

/// Throws std::invalid_argument for a model refine_once cannot refine faithfully.
void validate(const HexexModel& md) {
    const TetMesh& m = md.mesh;
    const auto bad = [](const std::string& s) { throw std::invalid_argument("refine: " + s); };
    if (m.tet_capacity() != m.n_tets() || m.vert_capacity() != m.n_verts() || m.edge_capacity() != m.n_edges())
        bad("the mesh has dead elements; compact() it first");
    if (m.tet_uvw.size() != 4 * std::size_t{m.n_tets()}) bad("tet_uvw is not 4 per tet");
    if (md.has_exact() && md.exact_uvw.size() != m.tet_uvw.size()) bad("exact_uvw is neither empty nor 4 per tet");
    if (md.walls.size() != md.wall_hf.size() || md.walls.size() != md.wall_dist.size())
        bad(str(md.walls.size(), " walls, ", md.wall_hf.size(), " wall half-faces, ", md.wall_dist.size(),
                " wall distances"));
    for (std::size_t w = 0; w < md.walls.size(); ++w) {
        const HalfFace h = md.wall_hf[w];
        if (!h.valid() || !m.alive(tet_of(h))) bad(str("wall ", w, ": no half-face"));
        for (const Vert v : md.walls[w])
            if (m.local_vert(tet_of(h), v) < 0 || m.local_vert(tet_of(h), v) == lf_of(h))
                bad(str("wall ", w, ": vertex ", v.v, " is not on its half-face"));
    }
    for (const Vert v : md.feature_verts)
        if (!m.alive(v)) bad(str("feature vertex ", v.v, " is not alive"));
    for (const Edge e : md.feature_edges)
        if (!m.alive(e)) bad(str("feature edge ", e.v, " is not alive"));
    for (const HalfFace h : md.feature_faces)
        if (!h.valid() || !m.alive(tet_of(h))) bad(str("feature face (half-face ", h.v, ") is not on a live tet"));
}

/// A parametric point of a parent: exact value (may point into the parent model), its nearest double,
/// and per coordinate whether the two are equal.
struct ChartPoint {
    const Vec3Q* q = nullptr;
    Vec3 d;
    std::array<bool, 3> is_double{};
};

/// out = (a + b) / 2 exactly, with its nearest double. Two doubles whose sum is exact (TwoSum error 0) and
/// whose half is exact (no subnormal loss) need no GMP arithmetic: the common case on dyadic charts.
void exact_midpoint(const ChartPoint& a, const ChartPoint& b, Vec3Q& out, ChartPoint& m) {
    m.q = &out;
    for (std::size_t k = 0; k < 3; ++k) {
        const double x = a.d[static_cast<int>(k)], y = b.d[static_cast<int>(k)];
        if (a.is_double[k] && b.is_double[k]) {
            const double s = x + y, yy = s - x, err = (x - (s - yy)) + (y - yy);
            const double h = s * 0.5;
            if (err == 0 && std::isfinite(s) && h * 2 == s) {
                out[k] = h;
                m.d[static_cast<int>(k)] = h;
                m.is_double[k] = true;
                continue;
            }
        }
        mpq_add(out[k].get_mpq_t(), (*a.q)[k].get_mpq_t(), (*b.q)[k].get_mpq_t());
        mpq_div_2exp(out[k].get_mpq_t(), out[k].get_mpq_t(), 1);
        const double h = nearest_double(out[k]);
        m.d[static_cast<int>(k)] = h;
        m.is_double[k] = equals_double(out[k], h);
    }
}

/// Point p (0..9) of parent t in the child mesh's vertex ids (Subdivision's numbering).
std::uint32_t point_vert(const TetMesh& parent, Tet t, int p) {
    return p < 4 ? parent.vert(t, p).v : parent.n_verts() + parent.edge(t, p - 4).v;
}

/// The exact charts of the children: exact values, their doubles in child.mesh.tet_uvw, each child's
/// orientation checked exactly. O(T); GMP only for averages that are no double.
void refine_exact_charts(const HexexModel& parent, const Subdivision& s, HexexModel& child, RefineLevel& st) {
    const TetMesh& pm = parent.mesh;
    const auto& table = subdiv::child_points();
    child.exact_uvw.reserve(32 * std::size_t{pm.n_tets()});
    child.corner_rational.reserve(32 * std::size_t{pm.n_tets()});
    std::array<Vec3Q, 6> mid;  // reused: its limbs stay allocated across parents
    std::array<ChartPoint, 10> pt;
    for (std::uint32_t t = 0; t < pm.n_tets(); ++t) {
        for (std::uint32_t i = 0; i < 4; ++i) {
            ChartPoint& c = pt[i];
            c.q = &parent.exact_uvw[4 * t + i];
            c.d = pm.tet_uvw[4 * t + i];
            for (std::size_t k = 0; k < 3; ++k) c.is_double[k] = equals_double((*c.q)[k], c.d[static_cast<int>(k)]);
        }
        for (std::size_t k = 0; k < 6; ++k) {
            const auto& e = local::edge_vert[k];
            exact_midpoint(pt[e[0]], pt[e[1]], mid[k], pt[4 + k]);
        }
        for (std::uint32_t c = 0; c < 8; ++c) {
            const auto& q = table[s.diagonal[t]][c];
            const std::uint32_t ct = 8 * t + c;
            std::array<Vec3, 4> d;
            std::array<const Vec3Q*, 4> e;
            bool all_double = true;
            for (std::uint32_t i = 0; i < 4; ++i) {
                const ChartPoint& p = pt[q[i]];
                d[i] = p.d;
                e[i] = p.q;
                child.mesh.tet_uvw[4 * ct + i] = p.d;
                child.exact_uvw.push_back(*p.q);
                const auto n_rat = static_cast<std::uint8_t>(!p.is_double[0] + !p.is_double[1] + !p.is_double[2]);
                child.corner_rational.push_back(n_rat);
                st.rational_tokens += n_rat;
                all_double = all_double && n_rat == 0;
            }
            const int o = orient3d_chart(d, e, all_double);
            if (o <= 0)
                throw std::runtime_error(str("refine: tet ", t, " child ", c, ": ", o == 0 ? "zero" : "negative",
                                             " volume in its exact UVW chart (the parent's chart is not positive?)"));
            st.uvw_rounding_flat += orient3d(d[0], d[1], d[2], d[3]) <= 0;
        }
    }
}

/// Without exact values: the subdivision's rounded midpoints, each child checked on its doubles.
void check_double_charts(const TetMesh& child, std::uint32_t n_parents) {
    for (std::uint32_t ct = 0; ct < child.n_tets(); ++ct) {
        const Vec3* u = &child.tet_uvw[4 * std::size_t{ct}];
        if (orient3d(u[0], u[1], u[2], u[3]) <= 0)
            throw std::runtime_error(str("refine: tet ", ct / 8, " (of ", n_parents, ") child ", ct % 8,
                                         ": flat or inverted in UVW after rounding the midpoints to doubles; refine "
                                         "with exact values (ReadOptions::keep_exact, no --no-exact)"));
    }
}

/// The child half-face of sub-triangle s (subdiv::child_faces) of parent half-face h.
HalfFace child_hf(const Subdivision& s, HalfFace h, int sub) {
    const Tet t = tet_of(h);
    const subdiv::ChildFace f =
        subdiv::child_faces()[s.diagonal[t.v]][static_cast<std::size_t>(lf_of(h))][static_cast<std::size_t>(sub)];
    return hf(Tet{8 * t.v + f.child}, f.lf);
}

/// Walls: each triangle (a, b, c) as given becomes (a, m_ab, m_ca), (m_ab, b, m_bc), (m_ca, m_bc, c),
/// (m_ab, m_bc, m_ca), on the same side as the parent's wall_hf (which the reader chose by the given
/// cycle, so reading the output back chooses the same child half-faces).
void refine_walls(const HexexModel& parent, const Subdivision& s, HexexModel& child) {
    const TetMesh& pm = parent.mesh;
    child.has_walls = parent.has_walls;
    child.walls.reserve(4 * parent.walls.size());
    child.wall_hf.reserve(4 * parent.walls.size());
    child.wall_dist.reserve(4 * parent.walls.size());
    for (std::size_t w = 0; w < parent.walls.size(); ++w) {
        const HalfFace h = parent.wall_hf[w];
        const Tet t = tet_of(h);
        const auto& f = parent.walls[w];
        std::array<int, 3> l;
        for (std::size_t j = 0; j < 3; ++j) l[j] = pm.local_vert(t, f[j]);
        const auto m = [&](std::size_t i, std::size_t j) {
            return Vert{
                point_vert(pm, t, 4 + local::edge_of[static_cast<std::size_t>(l[i])][static_cast<std::size_t>(l[j])])};
        };
        const Vert mab = m(0, 1), mbc = m(1, 2), mca = m(2, 0);
        child.walls.push_back({f[0], mab, mca});
        child.walls.push_back({mab, f[1], mbc});
        child.walls.push_back({mca, mbc, f[2]});
        child.walls.push_back({mab, mbc, mca});
        for (std::size_t j = 0; j < 3; ++j)
            child.wall_hf.push_back(hf(Tet{8 * t.v + static_cast<std::uint32_t>(l[j])}, lf_of(h)));
        child.wall_hf.push_back(child_hf(s, h, 3));
        for (int j = 0; j < 4; ++j) child.wall_dist.push_back(parent.wall_dist[w]);
    }
}

void refine_features(const HexexModel& parent, const Subdivision& s, HexexModel& child) {
    const TetMesh& pm = parent.mesh;
    child.has_features = parent.has_features;
    child.feature_verts = parent.feature_verts;
    child.feature_edges.reserve(2 * parent.feature_edges.size());
    for (const Edge e : parent.feature_edges) {
        const Tet t = tet_of(pm.edge_hf[e.v]);
        const int la = pm.local_vert(t, pm.edge_v(e, 0)), lb = pm.local_vert(t, pm.edge_v(e, 1));
        const int k = local::edge_of[static_cast<std::size_t>(la)][static_cast<std::size_t>(lb)];
        // Corner child la keeps a at corner la and has the midpoint at corner lb: its edge k is (a, m).
        child.feature_edges.push_back(child.mesh.edge(Tet{8 * t.v + static_cast<std::uint32_t>(la)}, k));
        child.feature_edges.push_back(child.mesh.edge(Tet{8 * t.v + static_cast<std::uint32_t>(lb)}, k));
    }
    child.feature_faces.reserve(4 * parent.feature_faces.size());
    for (const HalfFace h : parent.feature_faces)
        for (int sub = 0; sub < 4; ++sub) child.feature_faces.push_back(child_hf(s, h, sub));
}

}  // namespace

HexexModel refine_once(const HexexModel& model, RefineLevel* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    validate(model);
    RefineLevel st;
    Subdivision s;
    try {
        s = subdivide_1to8(model.mesh);
    } catch (const MeshError& e) {
        throw std::runtime_error(str("refine: ", e.what()));
    }
    HexexModel child;
    child.mesh = std::move(s.mesh);
    st.diagonal_fallbacks = s.n_diagonal_fallbacks;
    if (model.has_exact()) {
        refine_exact_charts(model, s, child, st);
    } else {
        check_double_charts(child.mesh, model.mesh.n_tets());
        child.corner_rational.assign(child.mesh.tet_uvw.size(), 0);
    }
    child.n_rational_tokens = st.rational_tokens;
    child.n_tets_uvw_rounding_flat = st.uvw_rounding_flat;
    refine_walls(model, s, child);
    refine_features(model, s, child);
    st.tets = child.mesh.n_tets();
    st.verts = child.mesh.n_verts();
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    if (stats) *stats = st;
    return child;
}

HexexModel refine(HexexModel model, std::uint32_t levels, std::vector<RefineLevel>* stats) {
    const std::uint64_t n = refined_tet_count(model.mesh.n_tets(), levels);
    if (n > max_tets())
        throw std::invalid_argument(str("refine: ", model.mesh.n_tets(), " tets refined ", levels, " times give ",
                                        n == UINT64_MAX ? std::string("more than 2^64") : std::to_string(n),
                                        " tets, more than the 32-bit half-face ids allow (", max_tets(), ")"));
    for (std::uint32_t l = 0; l < levels; ++l) {
        RefineLevel st;
        model = refine_once(model, &st);
        if (stats) stats->push_back(st);
    }
    return model;
}

}  // namespace hexc::io
