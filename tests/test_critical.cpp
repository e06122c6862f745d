// mark_critical: App. B's critical entities on generated T-meshes, checked against the box geometry.
#include <doctest/doctest.h>

#include "complex/critical.hpp"
#include "synth/tmesh_gen.hpp"

using namespace hexc;

namespace {

bool on_domain_edge(const Vec3& a, const Vec3& b) {
    // both ends on two of the unit cube's boundary planes, the same two
    int shared = 0;
    for (int k = 0; k < 3; ++k) {
        const bool pa = a[k] == 0 || a[k] == 1, pb = b[k] == 0 || b[k] == 1;
        shared += pa && pb && a[k] == b[k];
    }
    return shared >= 2;
}

}  // namespace

TEST_CASE("critical/a box T-mesh: boundary patches, domain edges and corners") {
    const synth::GeneratedTMesh g = synth::generate_tmesh({.blocks = 12, .target_tets = 2000, .seed = 5});
    const Model& md = *g.model;
    const Complex& cx = md.cx;
    int corners = 0;
    for (std::uint32_t n = 0; n < cx.n_nodes(); ++n) {
        const Vec3 p = md.mesh.pos(md.emb.node_vert(Node{n}));
        int on = 0;
        for (int k = 0; k < 3; ++k) on += p[k] == 0 || p[k] == 1;
        CHECK_MESSAGE(bool(cx.node_flags[n] & flag_critical) == (on == 3), "node ", n);
        corners += on == 3;
    }
    CHECK(corners == 8);
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        const Vec3 p = md.mesh.pos(md.emb.node_vert(cx.arc_node[a][0]));
        const Vec3 q = md.mesh.pos(md.emb.node_vert(cx.arc_node[a][1]));
        CHECK_MESSAGE(bool(cx.arc_flags[a] & flag_critical) == on_domain_edge(p, q), "arc ", a);
    }
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        CHECK(bool(cx.patch_flags[p] & flag_critical) == cx.is_boundary(Patch{p}));
}

TEST_CASE("critical/features and singular arcs are critical, and their branch nodes") {
    const synth::GeneratedTMesh g =
        synth::generate_tmesh({.blocks = 30, .target_tets = 3000, .seed = 7, .features = true, .singular = true});
    const Complex& cx = g.model->cx;
    int feature_patches = 0, singular_arcs = 0;
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        if (cx.patch_flags[p] & flag_feature) {
            ++feature_patches;
            CHECK((cx.patch_flags[p] & flag_critical) != 0);
        }
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        if (cx.arc_flags[a] & (flag_feature | flag_singular)) CHECK((cx.arc_flags[a] & flag_critical) != 0);
        singular_arcs += (cx.arc_flags[a] & flag_singular) != 0;
    }
    for (std::uint32_t n = 0; n < cx.n_nodes(); ++n)
        if (cx.node_flags[n] & flag_feature) CHECK((cx.node_flags[n] & flag_critical) != 0);
    CHECK(feature_patches > 0);
    CHECK(singular_arcs > 0);
    // a singular arc's end that no other singular-like arc continues is a branch node (count 1)
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        if (!(cx.arc_flags[a] & flag_singular) || cx.is_boundary(Patch{cx.arc_patches[a][0]})) continue;
        for (const Node n : cx.arc_node[a]) {
            int singular_like = 0;
            for (const HalfArc h : cx.node_halfarcs[n.v])
                singular_like += (cx.arc_flags[h.arc().v] & flag_critical) && !(cx.arc_flags[h.arc().v] & flag_feature);
            if (singular_like == 1) CHECK((cx.node_flags[n.v] & flag_critical) != 0);
        }
    }
}
