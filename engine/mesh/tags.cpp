#include "mesh/tags.hpp"

namespace hexc {

TagChannels::TagChannels(const TetMesh& m, bool paired_hf) : paired_hf_(paired_hf) { fit(m); }

void TagChannels::fit(const TetMesh& m) {
    tet.resize(m.tet_capacity(), NONE);
    hf.resize(4 * std::size_t{m.tet_capacity()}, NONE);
    edge.resize(m.edge_capacity(), NONE);
    vert.resize(m.vert_capacity(), NONE);
}

void TagChannels::on_change(const TetMesh& m, const MeshDelta& d) {
    fit(m);
    // Read every source before writing any destination: a slot can be both.
    tmp_.clear();
    for (const auto& [dst, src] : d.tet_from) tmp_.push_back(tet[src.v]);
    for (std::size_t i = 0; i < d.tet_from.size(); ++i) tet[d.tet_from[i].first.v] = tmp_[i];
    tmp_.clear();
    for (const auto& [dst, src] : d.hf_from) tmp_.push_back(hf[src.v]);
    for (const HalfFace h : d.hf_fresh) hf[h.v] = NONE;
    for (std::size_t i = 0; i < d.hf_from.size(); ++i) hf[d.hf_from[i].first.v] = tmp_[i];
    tmp_.clear();
    for (const auto& [dst, src] : d.edge_from) tmp_.push_back(edge[src.v]);
    for (const Edge e : d.edge_fresh) edge[e.v] = NONE;
    for (std::size_t i = 0; i < d.edge_from.size(); ++i) edge[d.edge_from[i].first.v] = tmp_[i];
    if (d.new_vert.valid()) vert[d.new_vert.v] = NONE;

    for (std::size_t i = 0; i < d.hf_glued.size(); ++i) {
        const auto& [y, x] = d.hf_glued[i];
        if (!paired_hf_) {
            const std::uint32_t ty = y.valid() ? hf[y.v] : NONE, tx = x.valid() ? hf[x.v] : NONE;
            const std::uint32_t t = ty != NONE ? ty : tx;
            if (y.valid()) hf[y.v] = t;
            if (x.valid()) hf[x.v] = t;
            continue;
        }
        // Paired: read the freed ring tet's own sides, which exist even where y or x is the boundary.
        // x's tet now sits where the ring tet was relative to face (to c d), y's relative to (from c d).
        const std::uint32_t s_t = hf[d.ring[i].opp_from.v], m_t = hf[d.ring[i].opp_to.v];
        std::uint32_t tx = NONE, ty = NONE;
        if (s_t != NONE) {
            tx = s_t;
            ty = s_t ^ 1u;
        } else if (m_t != NONE) {
            ty = m_t;
            tx = m_t ^ 1u;
        }
        if (y.valid()) hf[y.v] = ty;
        if (x.valid()) hf[x.v] = tx;
    }
    for (const auto& [gone, kept] : d.edge_merged)
        if (edge[kept.v] == NONE) edge[kept.v] = edge[gone.v];
    for (const Tet t : d.tets_freed) {
        tet[t.v] = NONE;
        for (int lf = 0; lf < 4; ++lf) hf[4 * t.v + lf] = NONE;
    }
    for (const Edge e : d.edges_freed) edge[e.v] = NONE;
    if (d.removed_vert.valid()) vert[d.removed_vert.v] = NONE;
}

void TagChannels::on_compact(const TetMesh& m, const Compaction& c) {
    std::vector<std::uint32_t> nt(m.tet_capacity(), NONE), nh(4 * std::size_t{m.tet_capacity()}, NONE),
        ne(m.edge_capacity(), NONE), nv(m.vert_capacity(), NONE);
    for (std::size_t i = 0; i < c.tet.size(); ++i)
        if (c.tet[i].valid()) {
            nt[c.tet[i].v] = tet[i];
            for (int lf = 0; lf < 4; ++lf) nh[4 * c.tet[i].v + lf] = hf[4 * i + lf];
        }
    for (std::size_t i = 0; i < c.edge.size(); ++i)
        if (c.edge[i].valid()) ne[c.edge[i].v] = edge[i];
    for (std::size_t i = 0; i < c.vert.size(); ++i)
        if (c.vert[i].valid()) nv[c.vert[i].v] = vert[i];
    tet = std::move(nt);
    hf = std::move(nh);
    edge = std::move(ne);
    vert = std::move(nv);
}

}  // namespace hexc
