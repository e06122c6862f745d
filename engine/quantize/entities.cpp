#include "quantize/entities.hpp"

#include <algorithm>

#include "core/str.hpp"

namespace hexc {

namespace {

bool critical(std::uint8_t flags) { return flags & flag_critical; }

/// Appends entity e to the membership list of a cell (duplicates removed at the end).
void add(std::vector<std::vector<std::uint32_t>>& in, std::uint32_t cell, std::uint32_t e) { in[cell].push_back(e); }

void add_regions(const Complex& cx, CriticalEntities& ce) {
    std::vector<std::uint32_t> region(cx.n_patches(), NONE);
    for (std::uint32_t seed = 0; seed < cx.n_patches(); ++seed) {
        if (!critical(cx.patch_flags[seed]) || region[seed] != NONE) continue;
        const std::uint32_t e = ce.size();
        ce.kind.push_back(CriticalEntities::Kind::region);
        ce.rep.push_back(seed);
        ce.link_arcs.emplace_back();
        std::vector<std::uint32_t> stack{seed};
        region[seed] = e;
        while (!stack.empty()) {
            const std::uint32_t p = stack.back();
            stack.pop_back();
            add(ce.patch_in, p, e);
            for (const HalfArc h : cx.patch_arcs[p]) {
                const Arc a = h.arc();
                add(ce.arc_in, a.v, e);
                add(ce.node_in, cx.arc_node[a.v][0].v, e);
                add(ce.node_in, cx.arc_node[a.v][1].v, e);
                if (critical(cx.arc_flags[a.v])) continue;  // regions meet at critical arcs, not through them
                for (const Patch q : cx.arc_patches[a.v])
                    if (critical(cx.patch_flags[q.v]) && region[q.v] == NONE) region[q.v] = e, stack.push_back(q.v);
            }
        }
    }
}

void add_links(const Complex& cx, CriticalEntities& ce) {
    std::vector<bool> seen(cx.n_arcs(), false);
    for (std::uint32_t seed = 0; seed < cx.n_arcs(); ++seed) {
        if (!critical(cx.arc_flags[seed]) || seen[seed]) continue;
        const std::uint32_t e = ce.size();
        ce.kind.push_back(CriticalEntities::Kind::link);
        ce.rep.push_back(seed);
        ce.link_arcs.emplace_back();
        std::vector<std::uint32_t> stack{seed};
        seen[seed] = true;
        while (!stack.empty()) {
            const std::uint32_t a = stack.back();
            stack.pop_back();
            ce.link_arcs[e].push_back(Arc{a});
            add(ce.arc_in, a, e);
            for (const Node n : cx.arc_node[a]) {
                add(ce.node_in, n.v, e);
                if (critical(cx.node_flags[n.v])) continue;  // a link ends at a critical node
                for (const HalfArc h : cx.node_halfarcs[n.v])
                    if (critical(cx.arc_flags[h.arc().v]) && !seen[h.arc().v]) seen[h.arc().v] = true, stack.push_back(h.arc().v);
            }
        }
        std::sort(ce.link_arcs[e].begin(), ce.link_arcs[e].end());
    }
}

void add_nodes(const Complex& cx, CriticalEntities& ce) {
    for (std::uint32_t n = 0; n < cx.n_nodes(); ++n) {
        if (!critical(cx.node_flags[n])) continue;
        const std::uint32_t e = ce.size();
        ce.kind.push_back(CriticalEntities::Kind::node);
        ce.rep.push_back(n);
        ce.link_arcs.emplace_back();
        add(ce.node_in, n, e);
    }
}

void sort_unique(std::vector<std::vector<std::uint32_t>>& lists) {
    for (auto& l : lists) {
        std::sort(l.begin(), l.end());
        l.erase(std::unique(l.begin(), l.end()), l.end());
    }
}

}  // namespace

std::string CriticalEntities::name(std::uint32_t e) const {
    switch (kind[e]) {
        case Kind::region: return str("region of patch ", rep[e]);
        case Kind::link: return str("link of arc ", rep[e]);
        case Kind::node: break;
    }
    return str("node ", rep[e]);
}

std::vector<Arc> region_arcs(const Complex& cx, const CriticalEntities& ce, std::uint32_t e) {
    std::vector<Arc> out;
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        if (std::binary_search(ce.patch_in[p].begin(), ce.patch_in[p].end(), e))
            for (const HalfArc h : cx.patch_arcs[p]) out.push_back(h.arc());
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

CriticalEntities critical_entities(const Complex& cx) {
    CriticalEntities ce;
    ce.node_in.resize(cx.n_nodes());
    ce.arc_in.resize(cx.n_arcs());
    ce.patch_in.resize(cx.n_patches());
    add_regions(cx, ce);
    add_links(cx, ce);
    add_nodes(cx, ce);
    sort_unique(ce.node_in);
    sort_unique(ce.arc_in);
    sort_unique(ce.patch_in);
    return ce;
}

}  // namespace hexc
