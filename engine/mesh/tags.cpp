#include "mesh/tags.hpp"

namespace hexc {

TagChannels::TagChannels(const TetMesh& m) { fit(m); }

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

    for (const auto& [y, x] : d.hf_glued) {
        const std::uint32_t ty = y.valid() ? hf[y.v] : NONE, tx = x.valid() ? hf[x.v] : NONE;
        const std::uint32_t t = ty != NONE ? ty : tx;
        if (y.valid()) hf[y.v] = t;
        if (x.valid()) hf[x.v] = t;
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
