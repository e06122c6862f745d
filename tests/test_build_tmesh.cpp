/// engine/build against engine/synth: a generated T-mesh, rebuilt from its mesh, walls and features alone,
/// must be the generator's complex cell for cell (cells matched through their embeddings).
#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include <sstream>

#include "build/build_complex.hpp"
#include "cli/cli.hpp"
#include "io/build_model.hpp"
#include "io/hexex.hpp"
#include "test_files.hpp"
#include "check/check_embedding.hpp"
#include "check/check_tmesh.hpp"
#include "core/str.hpp"
#include "synth/tmesh_gen.hpp"

using namespace hexc;

namespace {

/// Cell correspondence gen -> built, found through the mesh; `flip` marks arcs running the other way and
/// patches whose halfpatch 0 is the other side.
struct CellMap {
    std::vector<Node> node;
    std::vector<Arc> arc;
    std::vector<bool> arc_flip;
    std::vector<Patch> patch;
    std::vector<bool> patch_flip;
    std::vector<Block> block;

    [[nodiscard]] HalfArc halfarc(HalfArc h) const { return HalfArc(arc[h.arc().v], h.reversed() != arc_flip[h.arc().v]); }
    [[nodiscard]] HalfPatch halfpatch(HalfPatch h) const {
        return HalfPatch(patch[h.patch().v], h.side() ^ (patch_flip[h.patch().v] ? 1 : 0));
    }
    [[nodiscard]] Block blk(Block b) const { return b.valid() ? block[b.v] : Block{}; }
};

/// Each cell of `a` maps to the one cell of `b` holding its mesh image, with images of equal size and the
/// map injective. Returns the first failure, or "".
std::string match_cells(const Model& a, const Model& b, CellMap& m) {
    const Complex &ca = a.cx, &cb = b.cx;
    if (ca.n_nodes() != cb.n_nodes() || ca.n_arcs() != cb.n_arcs() || ca.n_patches() != cb.n_patches() ||
        ca.n_blocks() != cb.n_blocks())
        return str("counts: generated N", ca.n_nodes(), " A", ca.n_arcs(), " P", ca.n_patches(), " B", ca.n_blocks(),
                   ", built N", cb.n_nodes(), " A", cb.n_arcs(), " P", cb.n_patches(), " B", cb.n_blocks());
    auto injective = [](auto xs) {
        std::sort(xs.begin(), xs.end());
        return std::adjacent_find(xs.begin(), xs.end()) == xs.end();
    };
    for (std::uint32_t n = 0; n < ca.n_nodes(); ++n) {
        const Node x = b.emb.node_of(a.emb.node_vert(Node{n}));
        if (!x.valid()) return str("node ", n, ": its vertex is no node of the built complex");
        m.node.push_back(x);
    }
    std::vector<Edge> ea, eb;
    std::vector<Vert> va, vb;
    for (std::uint32_t i = 0; i < ca.n_arcs(); ++i) {
        if (!a.emb.arc_path(a.mesh, Arc{i}, ea, va)) return str("arc ", i, ": generated arc path broken");
        const Arc x = b.emb.arc_of(ea.front());
        if (!x.valid()) return str("arc ", i, ": edge ", ea.front().v, " is on no built arc");
        for (const Edge e : ea)
            if (b.emb.arc_of(e) != x) return str("arc ", i, ": its edges lie on several built arcs");
        if (!b.emb.arc_path(b.mesh, x, eb, vb) || eb.size() != ea.size()) return str("arc ", i, ": built arc ", x.v, " differs in length");
        m.arc.push_back(x);
        m.arc_flip.push_back(vb.front() != va.front());
    }
    std::vector<HalfFace> ha, hb;
    for (std::uint32_t p = 0; p < ca.n_patches(); ++p) {
        a.emb.patch_halffaces(a.mesh, Patch{p}, ha);
        const HalfPatch x = b.emb.halfpatch_of(ha.front());
        if (!x.valid()) return str("patch ", p, ": face in no built patch");
        for (const HalfFace h : ha)
            if (b.emb.halfpatch_of(h) != x) return str("patch ", p, ": its faces lie on several built halfpatches");
        b.emb.patch_halffaces(b.mesh, x.patch(), hb);
        if (hb.size() != ha.size()) return str("patch ", p, ": built patch ", x.patch().v, " differs in size");
        m.patch.push_back(x.patch());
        m.patch_flip.push_back(x.side() == 1);
    }
    std::vector<Tet> ta, tb;
    for (std::uint32_t i = 0; i < ca.n_blocks(); ++i) {
        a.emb.block_tets(a.mesh, Block{i}, ta);
        const Block x = b.emb.block_of(ta.front());
        for (const Tet t : ta)
            if (b.emb.block_of(t) != x) return str("block ", i, ": its tets lie in several built blocks");
        b.emb.block_tets(b.mesh, x, tb);
        if (tb.size() != ta.size()) return str("block ", i, ": built block ", x.v, " differs in size");
        m.block.push_back(x);
    }
    if (!injective(m.node) || !injective(m.arc) || !injective(m.patch) || !injective(m.block)) return "the cell map is not injective";
    return "";
}

/// c rotated so that it starts with x (empty if x is not in c).
std::vector<HalfArc> rotate_to(std::vector<HalfArc> c, HalfArc x) {
    const auto it = std::find(c.begin(), c.end(), x);
    if (it == c.end()) return {};
    std::rotate(c.begin(), it, c.end());
    return c;
}

/// (direction, halfarcs) of each side of halfpatch h, directions in the frame of h's block (transition-free:
/// world axes), sorted by direction.
std::vector<std::pair<Dir, std::vector<HalfArc>>> sides(const Complex& c, HalfPatch h) {
    std::vector<std::pair<Dir, std::vector<HalfArc>>> out;
    for (int k = 0; k < 4; ++k) {
        std::vector<HalfArc> s = c.patch_side(h.patch(), k);
        Dir d = c.patch_side_dir[h.patch().v][k];
        if (h.side() == 1) {
            std::reverse(s.begin(), s.end());
            for (auto& x : s) x = x.opp();
            d = flip(d);
        }
        out.emplace_back(d, std::move(s));
    }
    std::sort(out.begin(), out.end());
    return out;
}

template <class T, class F>
std::vector<T> mapped_sorted(const std::vector<T>& xs, F f) {
    std::vector<T> out;
    for (const T& x : xs) out.push_back(f(x));
    std::sort(out.begin(), out.end());
    return out;
}

/// Compares incidences, cycles (up to rotation), patch sides, frames and flags (singular/critical masked:
/// the builder has no input for them). Returns the first difference, or "".
std::string compare(const Model& a, const Model& b) {
    CellMap m;
    if (std::string e = match_cells(a, b, m); !e.empty()) return e;
    const Complex &ca = a.cx, &cb = b.cx;
    const std::uint8_t mask = flag_boundary | flag_feature;
    for (std::uint32_t n = 0; n < ca.n_nodes(); ++n)
        if ((ca.node_flags[n] & mask) != (cb.node_flags[m.node[n].v] & mask)) return str("node ", n, ": flags differ");
    for (std::uint32_t i = 0; i < ca.n_arcs(); ++i) {
        const Arc x = m.arc[i];
        auto ends = ca.arc_node[i];
        if (m.arc_flip[i]) std::swap(ends[0], ends[1]);
        if (std::array<Node, 2>{m.node[ends[0].v], m.node[ends[1].v]} != cb.arc_node[x.v]) return str("arc ", i, ": ends differ");
        if ((ca.arc_flags[i] & mask) != (cb.arc_flags[x.v] & mask)) return str("arc ", i, ": flags differ");
        if (ca.arc_param_length[i] != cb.arc_param_length[x.v])
            return str("arc ", i, ": parametric length ", ca.arc_param_length[i], " vs ", cb.arc_param_length[x.v]);
    }
    for (std::uint32_t p = 0; p < ca.n_patches(); ++p) {
        const HalfPatch h0(Patch{p}, 0), x = m.halfpatch(h0);
        for (int s = 0; s < 2; ++s)
            if (m.blk(ca.patch_block[p][s]) != cb.halfpatch_block(s == 0 ? x : x.opp())) return str("patch ", p, ": blocks differ");
        if ((ca.patch_flags[p] & mask) != (cb.patch_flags[x.patch().v] & mask)) return str("patch ", p, ": flags differ");
        std::vector<HalfArc> cyc_a;
        for (const HalfArc y : ca.halfpatch_arcs(h0)) cyc_a.push_back(m.halfarc(y));
        const std::vector<HalfArc> cyc_b = rotate_to(cb.halfpatch_arcs(x), cyc_a.front());
        if (cyc_a != cyc_b) return str("patch ", p, ": cycles differ");
        auto sa = sides(ca, h0);
        for (auto& [d, s] : sa)
            for (auto& y : s) y = m.halfarc(y);
        if (sa != sides(cb, x)) return str("patch ", p, ": sides differ");
    }
    for (std::uint32_t i = 0; i < ca.n_blocks(); ++i) {
        const Block x = m.block[i];
        if ((ca.block_flags[i] & mask) != (cb.block_flags[x.v] & mask)) return str("block ", i, ": flags differ");
        if (mapped_sorted(ca.block_patches[i], [&](HalfPatch h) { return m.halfpatch(h); }) !=
            mapped_sorted(cb.block_patches[x.v], [](HalfPatch h) { return h; }))
            return str("block ", i, ": patches differ");
        const BlockFrame &fa = ca.block_frame[i], &fb = cb.block_frame[x.v];
        for (int c = 0; c < 8; ++c)
            if (m.node[fa.corner[c].v] != fb.corner[c]) return str("block ", i, ": corner ", c, " differs");
        for (int e = 0; e < 12; ++e) {
            std::vector<HalfArc> run;
            for (const HalfArc y : fa.edge_arcs[e]) run.push_back(m.halfarc(y));
            if (run != fb.edge_arcs[e]) return str("block ", i, ": edge ", e, " arcs differ");
            std::vector<Node> tn;
            for (const Node n : fa.edge_nodes[e]) tn.push_back(m.node[n.v]);
            if (tn != fb.edge_nodes[e]) return str("block ", i, ": edge ", e, " T-nodes differ");
        }
        for (int s = 0; s < 6; ++s) {
            if (mapped_sorted(fa.side_patches[s], [&](Patch p) { return m.patch[p.v]; }) !=
                mapped_sorted(fb.side_patches[s], [](Patch p) { return p; }))
                return str("block ", i, ": side ", s, " patches differ");
            if (mapped_sorted(fa.side_arcs[s], [&](Arc y) { return m.arc[y.v]; }) !=
                mapped_sorted(fb.side_arcs[s], [](Arc y) { return y; }))
                return str("block ", i, ": side ", s, " T-arcs differ");
            if (mapped_sorted(fa.side_nodes[s], [&](Node n) { return m.node[n.v]; }) !=
                mapped_sorted(fb.side_nodes[s], [](Node n) { return n; }))
                return str("block ", i, ": side ", s, " nodes differ");
        }
    }
    return "";
}

}  // namespace

TEST_CASE("build/generated T-meshes rebuild cell for cell") {
    struct Case {
        synth::Domain domain;
        std::uint32_t blocks;
        std::uint64_t seed;
        bool features;
    };
    const Case cases[] = {
        {synth::Domain::box, 1, 1, false},  {synth::Domain::box, 6, 2, false}, {synth::Domain::box, 10, 3, true},
        {synth::Domain::L, 5, 4, false},    {synth::Domain::U, 8, 5, true},    {synth::Domain::frame, 12, 6, false},
        {synth::Domain::frame, 10, 7, true},
    };
    for (const Case& k : cases) {
        CAPTURE(synth::to_string(k.domain));
        CAPTURE(k.seed);
        synth::TMeshOptions opt;
        opt.domain = k.domain;
        opt.blocks = k.blocks;
        opt.seed = k.seed;
        opt.features = k.features;
        opt.target_tets = 3000;
        const synth::GeneratedTMesh gen = synth::generate_tmesh(opt);
        const Model& g = *gen.model;
        std::vector<HalfFace> walls;
        for (std::uint32_t h = 0; h < 4 * g.mesh.tet_capacity(); ++h)
            if (g.mesh.alive(tet_of(HalfFace{h})) && g.emb.halfpatch_of(HalfFace{h}).valid() &&
                g.emb.halfpatch_of(HalfFace{h}).side() == 0)
                walls.push_back(HalfFace{h});
        BuildInput in;
        in.walls = walls;
        in.feature_verts = g.feature_verts;
        in.feature_edges = g.feature_edges;
        in.feature_faces = g.feature_faces;
        const auto built = build_complex(g.mesh, in);
        CHECK(first_violation(check_tmesh(built->cx)) == "");
        CHECK(first_violation(check_embedding(built->mesh, built->emb)) == "");
        CHECK(compare(g, *built) == "");
        // the comparison is not vacuous: a changed flag or frame entry is found
        built->cx.arc_flags[0] ^= flag_feature;
        CHECK(compare(g, *built) != "");
        built->cx.arc_flags[0] ^= flag_feature;
        std::swap(built->cx.block_frame[0].corner[0], built->cx.block_frame[0].corner[1]);
        CHECK(compare(g, *built).find("corner") != std::string::npos);
    }
}

TEST_CASE("build/a generated model written as .hexex and read back rebuilds the same complex") {
    test_files::TempDir d;
    const std::string file = (d.path / "m.hexex").string();
    const std::vector<std::string_view> args{"generate", "--blocks", "8",  "--tets", "3000", "--seed",
                                             "5",        "--domain", "U", "--features", "-o",  file};
    std::ostringstream out, err;
    REQUIRE(cli::run_cli(args, out, err) == cli::exit_ok);
    // the same generator run in memory, with the options of the command line above
    synth::TMeshOptions opt;
    opt.blocks = 8;
    opt.target_tets = 3000;
    opt.seed = 5;
    opt.domain = synth::Domain::U;
    opt.features = true;
    const synth::GeneratedTMesh gen = synth::generate_tmesh(opt);
    io::HexexModel hm = io::read_hexex(file);
    BuildInput in = io::build_input(hm);
    in.exact_uvw = hm.exact_uvw;
    const auto built = build_complex(hm.mesh, in);
    CHECK(first_violation(check_tmesh(built->cx)) == "");
    CHECK(first_violation(check_embedding(built->mesh, built->emb)) == "");
    CHECK(compare(*gen.model, *built) == "");
}
