#include "complex_fuzz.hpp"

#include <algorithm>
#include <vector>

#include "check/check_embedding.hpp"
#include "check/check_tmesh.hpp"
#include "check/check_topology.hpp"
#include "core/str.hpp"
#include "mesh/ops.hpp"
#include "synth/tmesh_gen.hpp"

namespace hexc::fuzz {

namespace {

constexpr std::array<const char*, n_mutation_classes> names{
    "tet_block_other", "tet_block_none", "hf_pair",         "hf_sides_swapped", "boundary_untag",
    "face_extra_patch", "arc_edge_untag", "edge_extra_arc", "node_move",        "counter",
    "cycle_reverse",   "block_patch_drop", "arc_length_bump", "patch_dir",     "arc_ends_swap"};

/// Elements of the generated model sorted by role, so a mutation picks a fitting one in O(1).
struct Pools {
    std::vector<HalfFace> interior_patch_hf, boundary_hf, interior_plain_hf;
    std::vector<Edge> arc_edges, plain_edges;
    std::vector<Vert> plain_verts;
};

Pools make_pools(const Model& md) {
    Pools p;
    const TetMesh& m = md.mesh;
    for (std::uint32_t h = 0; h < 4 * m.tet_capacity(); ++h) {
        const HalfFace x{h};
        if (!m.alive(tet_of(x))) continue;
        const bool tagged = md.emb.halfpatch_of(x).valid();
        if (!m.opp(x).valid()) p.boundary_hf.push_back(x);
        else if (tagged) p.interior_patch_hf.push_back(x);
        else if (x < m.opp(x)) p.interior_plain_hf.push_back(x);
    }
    for (std::uint32_t e = 0; e < m.edge_capacity(); ++e)
        if (m.alive(Edge{e})) (md.emb.arc_of(Edge{e}).valid() ? p.arc_edges : p.plain_edges).push_back(Edge{e});
    for (std::uint32_t v = 0; v < m.vert_capacity(); ++v)
        if (m.alive(Vert{v}) && !md.emb.node_of(Vert{v}).valid()) p.plain_verts.push_back(Vert{v});
    return p;
}

template <class T>
const T& pick(ByteSource& in, const std::vector<T>& v) {
    return v[in.below(static_cast<std::uint32_t>(v.size()))];
}

/// Applies mutation class k to a random element. Returns false when the model has no element for it
/// (e.g. one block only), so the caller draws again. Which checker must object: see `tmesh_class`.
bool mutate(int k, ByteSource& in, Model& md, const Pools& pl, std::string& what) {
    TetMesh& m = md.mesh;
    Embedding& emb = md.emb;
    TagChannels& tg = emb.tags();
    Complex& cx = md.cx;
    switch (k) {
        case 0: {  // a tet moved to another block: a plain face now separates blocks, or patch sides lie
            if (cx.n_blocks() < 2) return false;
            const Tet t{in.below(m.tet_capacity())};
            if (!m.alive(t)) return false;
            const std::uint32_t b = (tg.tet[t.v] + 1 + in.below(cx.n_blocks() - 1)) % cx.n_blocks();
            what = str("tet ", t.v, " block ", tg.tet[t.v], " -> ", b);
            tg.tet[t.v] = b;
            return true;
        }
        case 1: {
            const Tet t{in.below(m.tet_capacity())};
            if (!m.alive(t)) return false;
            what = str("tet ", t.v, " block ", tg.tet[t.v], " -> none");
            tg.tet[t.v] = NONE;
            return true;
        }
        case 2: {  // one side of an interior patch face changes side
            if (pl.interior_patch_hf.empty()) return false;
            const HalfFace h = pick(in, pl.interior_patch_hf);
            what = str("half-face ", h.v, " halfpatch ", tg.hf[h.v], " ^ 1 (one side)");
            tg.hf[h.v] ^= 1u;
            return true;
        }
        case 3: {  // both sides swapped: each tet sees the other block's halfpatch
            if (pl.interior_patch_hf.empty()) return false;
            const HalfFace h = pick(in, pl.interior_patch_hf);
            what = str("face of half-face ", h.v, ": halfpatches swapped");
            tg.hf[h.v] ^= 1u;
            tg.hf[m.opp(h).v] ^= 1u;
            return true;
        }
        case 4: {
            const HalfFace h = pick(in, pl.boundary_hf);
            what = str("boundary half-face ", h.v, " untagged");
            tg.hf[h.v] = NONE;
            emb.rebuild(m);
            return true;
        }
        case 5: {  // a face inside a block joins a patch (whose blocks it cannot face on both sides)
            if (pl.interior_plain_hf.empty()) return false;
            const HalfFace h = pick(in, pl.interior_plain_hf);
            const Patch p{in.below(cx.n_patches())};
            what = str("plain face of half-face ", h.v, " -> patch ", p.v);
            emb.set_halfpatch(m, h, HalfPatch(p, 0));
            emb.rebuild(m);
            return true;
        }
        case 6: {
            const Edge e = pick(in, pl.arc_edges);
            what = str("arc edge ", e.v, " (arc ", tg.edge[e.v], ") untagged");
            tg.edge[e.v] = NONE;
            emb.rebuild(m);
            return true;
        }
        case 7: {
            if (pl.plain_edges.empty()) return false;
            const Edge e = pick(in, pl.plain_edges);
            const Arc a{in.below(cx.n_arcs())};
            what = str("plain edge ", e.v, " -> arc ", a.v);
            tg.edge[e.v] = a.v;
            emb.rebuild(m);
            return true;
        }
        case 8: {
            if (pl.plain_verts.empty()) return false;
            const Node n{in.below(cx.n_nodes())};
            const Vert v = pick(in, pl.plain_verts);
            what = str("node ", n.v, " moved from vertex ", emb.node_vert(n).v, " to ", v.v);
            tg.vert[emb.node_vert(n).v] = NONE;
            tg.vert[v.v] = n.v;
            emb.rebuild(m);
            return true;
        }
        case 9: {
            const int which = in.below(3);
            if (which == 2) {
                const Edge e = pick(in, pl.arc_edges);
                what = str("edge ", e.v, " patch-face counter + 1");
                ++emb.edge_patch_faces[e.v];
            } else {
                const Vert v = emb.node_vert(Node{in.below(cx.n_nodes())});
                what = str("vertex ", v.v, which ? " arc-edge" : " patch-face", " counter + 1");
                ++(which ? emb.vert_arc_edges : emb.vert_patch_faces)[v.v];
            }
            return true;
        }
        case 10: {
            const std::uint32_t p = in.below(cx.n_patches());
            auto& cyc = cx.patch_arcs[p];
            const std::uint32_t i = in.below(static_cast<std::uint32_t>(cyc.size()));
            what = str("patch ", p, ": halfarc ", i, " of its cycle reversed");
            cyc[i] = cyc[i].opp();
            return true;
        }
        case 11: {
            const std::uint32_t b = in.below(cx.n_blocks());
            auto& hp = cx.block_patches[b];
            const std::uint32_t i = in.below(static_cast<std::uint32_t>(hp.size()));
            what = str("block ", b, ": halfpatch ", hp[i].v, " dropped from block_patches");
            hp.erase(hp.begin() + i);
            return true;
        }
        case 12: {
            const std::uint32_t a = in.below(cx.n_arcs());
            what = str("arc ", a, " length ", cx.arc_length[a], " + 1");
            cx.arc_length[a] += 1;
            return true;
        }
        case 13: {
            const std::uint32_t p = in.below(cx.n_patches());
            const int side = static_cast<int>(in.below(4));
            what = str("patch ", p, ": side ", side, " direction flipped");
            cx.patch_side_dir[p][side] = flip(cx.patch_side_dir[p][side]);
            return true;
        }
        case 14: {
            const std::uint32_t a = in.below(cx.n_arcs());
            what = str("arc ", a, ": end nodes swapped");
            std::swap(cx.arc_node[a][0], cx.arc_node[a][1]);
            return true;
        }
        default: return false;
    }
}

/// Classes that change only the abstract complex are check_tmesh's (and, where the embedding sees the
/// cell structure, check_embedding's too): either may report them.
bool complex_class(int k) { return k >= 10; }

struct Snapshot {
    TagChannels tags;
    Complex cx;
};

bool fail(ComplexRunStats& st, const std::string& msg) {
    st.failed = true;
    st.message = msg;
    return false;
}

/// Random operations with the embedding attached; both checkers after each.
bool run_ops(ByteSource& in, Model& md, std::uint32_t ops, ComplexRunStats& st) {
    TetMesh& m = md.mesh;
    m.listener = &md.emb;
    auto unit = [&] { return 0.15 + 0.7 * in.u16() / 65536.0; };
    for (std::uint32_t i = 0, attempts = 0; i < ops && attempts < 50 * ops; ++attempts) {
        const std::uint32_t op = in.below(8);
        std::string what;
        bool ok = false;
        if (op == 0) {
            const Tet t{in.below(m.tet_capacity())};
            if (!m.alive(t)) continue;
            const double a = unit(), b = unit(), c = unit(), d = unit(), s = a + b + c + d;
            ok = split_tet(m, t, Eigen::Vector4d(a / s, b / s, c / s, d / s)).ok();
            what = str("split_tet(", t.v, ")");
        } else if (op == 1) {
            const HalfFace h{in.below(4 * m.tet_capacity())};
            if (!m.alive(tet_of(h))) continue;
            const double a = unit(), b = unit(), c = unit(), s = a + b + c;
            ok = split_face(m, h, Eigen::Vector3d(a / s, b / s, c / s)).ok();
            what = str("split_face(", h.v, ")");
        } else if (op == 2) {
            const Edge e{in.below(m.edge_capacity())};
            if (!m.alive(e)) continue;
            ok = split_edge(m, e, unit()).ok();
            what = str("split_edge(", e.v, ")");
        } else if (op <= 4) {
            const Edge e{in.below(m.edge_capacity())};
            if (!m.alive(e)) continue;
            const Vert from = m.edge_v(e, in.below(2));
            const Refusal r = collapse_edge(m, e, from).why;
            ok = r == Refusal::none;
            st.vetoed += r == Refusal::vetoed;
            what = str("collapse_edge(", e.v, ", from ", from.v, ")");
        } else {
            const Vert v{in.below(m.vert_capacity())};
            if (!m.alive(v)) continue;
            ok = remove_vertex(m, v).ok();
            what = str("remove_vertex(", v.v, ")");
        }
        if (!ok) continue;
        ++i;
        ++st.ops_applied;
        st.collapses += op >= 3;
        auto v = check_topology(m);
        if (v.empty()) v = check_embedding(m, md.emb);
        if (!v.empty()) {
            m.listener = nullptr;
            return fail(st, str("op #", i, " ", what, ": ", first_violation(v)));
        }
    }
    m.listener = nullptr;
    return true;
}

}  // namespace

const char* mutation_name(int k) { return k >= 0 && k < n_mutation_classes ? names[k] : "?"; }

bool run_complex_case(ByteSource& in, const ComplexCaseOptions& opt, ComplexRunStats& st) {
    synth::TMeshOptions g;
    g.domain = static_cast<synth::Domain>(in.below(4));
    const std::uint32_t min_blocks = g.domain == synth::Domain::frame ? 8 : g.domain == synth::Domain::U ? 5 : 5;
    g.blocks = min_blocks + in.below(std::max<std::uint32_t>(1, opt.max_blocks - min_blocks + 1));
    g.target_tets = 1000 + in.below(std::max<std::uint32_t>(1, opt.max_tets - 999));
    const std::uint8_t flags = in.u8();
    g.features = flags & 1u;
    g.singular = flags & 2u;
    g.seed = in.u32();
    st.model = str("domain ", synth::to_string(g.domain), ", blocks ", g.blocks, ", tets ", g.target_tets, ", seed ",
                   g.seed, g.features ? ", features" : "", g.singular ? ", singular" : "");
    synth::GeneratedTMesh gen = synth::generate_tmesh(g);
    Model& md = *gen.model;
    ++st.models;

    // 1. acceptance
    auto v = check_topology(md.mesh);
    if (v.empty()) v = check_embedding(md.mesh, md.emb);
    if (v.empty()) v = check_tmesh(md.cx);
    synth::random_quantization(gen.info, md.cx, g.seed, 0.3);
    if (v.empty()) v = check_tmesh(md.cx, {.require_quantization = true});
    if (!v.empty()) return fail(st, str("generated model rejected: ", first_violation(v)));

    // 2. rejection of single mutations
    const Pools pools = make_pools(md);
    const Snapshot snap{md.emb.tags(), md.cx};
    for (std::uint32_t i = 0; i < opt.mutations; ++i) {
        int k = 0;
        std::string what;
        for (int tries = 0; tries < 20; ++tries) {
            k = static_cast<int>(in.below(n_mutation_classes));
            if (mutate(k, in, md, pools, what)) break;
            what.clear();
        }
        if (what.empty()) continue;
        auto found = check_embedding(md.mesh, md.emb);
        if (found.empty() || complex_class(k)) {
            auto t = check_tmesh(md.cx, {.require_quantization = true});
            found.insert(found.end(), t.begin(), t.end());
        }
        ++st.mutations;
        ++st.by_class[k];
        if (found.empty()) return fail(st, str("mutation ", mutation_name(k), " (", what, ") was not caught"));
        ++st.by_rule[found.front().rule];
        md.emb.tags() = snap.tags;
        md.cx = snap.cx;
        md.emb.rebuild(md.mesh);
    }
    v = check_embedding(md.mesh, md.emb);
    if (!v.empty()) return fail(st, str("restored model rejected: ", first_violation(v)));

    // 3. maintenance under mesh operations
    return run_ops(in, md, opt.ops, st);
}

}  // namespace hexc::fuzz
