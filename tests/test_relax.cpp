// engine/collapse/relax: the geometry pass of Sec. 6.2.2 (arcs towards shortest paths, patches towards
// minimal area in the parametric metric, by the main shift operators).
#include <doctest/doctest.h>

#include "check/check_embedding.hpp"
#include "check/check_tmesh.hpp"
#include "collapse/collapse.hpp"
#include "collapse/relax.hpp"
#include "mesh_compare.hpp"
#include "quantize/check_quantization.hpp"
#include "synth/tmesh_gen.hpp"

using namespace hexc;

namespace {

/// A conforming grid of `blocks` boxes of the unit box (the generator's TetGen mesh, identity charts),
/// zero-free quantization unless `zeros` > 0. The embedding is the mesh's listener.
synth::GeneratedTMesh grid(std::uint32_t blocks, std::uint64_t seed, double zeros) {
    synth::TMeshOptions o;
    o.domain = synth::Domain::box;
    o.blocks = blocks;
    o.target_tets = 800;
    o.seed = seed;
    o.conforming = true;
    auto g = synth::generate_tmesh(o);
    synth::random_quantization(g.info, g.model->cx, seed, zeros);
    REQUIRE(check_quantization(g.model->cx).empty());
    g.model->mesh.listener = &g.model->emb;
    return g;
}

std::string first_violation(const Model& md) {
    const auto ev = check_embedding(md.mesh, md.emb);
    if (!ev.empty()) return "check_embedding: " + ev.front().rule + ": " + ev.front().detail;
    const auto tv = check_tmesh(md.cx, {.after_collapse = true});
    if (!tv.empty()) return "check_tmesh: " + tv.front().rule + ": " + tv.front().detail;
    return "";
}

bool interior_free_arc(const Complex& cx, Arc a) {
    return cx.alive(a) && !(cx.arc_flags[a.v] & (flag_boundary | flag_feature | flag_singular | flag_critical));
}

/// Bends an interior arc by one ARCPATCHSHIFT across a face with one arc edge (the arc takes the face's two
/// other edges, or runs through its centroid after rule III: longer by the triangle inequality). Returns
/// the arc bent, invalid if none could be.
Arc bend_an_arc(Model& md) {
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    std::vector<RingTet> ring;
    for (std::uint32_t i = 0; i < md.cx.n_arcs(); ++i) {
        const Arc a{i};
        if (!interior_free_arc(md.cx, a) || !md.emb.arc_path(md.mesh, a, edges, verts)) continue;
        const Edge e = edges[edges.size() / 2];
        md.mesh.edge_ring(e, ring);
        for (const RingTet& r : ring) {
            ShiftStats st;
            DirtyVerts dirty;
            if (arc_patch_shift(md.mesh, md.emb, a, hf(r.t, r.ld), st, dirty).ok()) {
                derefine(md.mesh, dirty, st);
                return a;
            }
        }
    }
    return {};
}

/// Bulges an interior patch by one clean PATCHSHIFT through a tet with one face on it and a free apex (the
/// face leaves, the three others join: more area). Returns the patch, invalid if none could be.
Patch bulge_a_patch(Model& md) {
    std::vector<HalfFace> faces;
    for (std::uint32_t i = 0; i < md.cx.n_patches(); ++i) {
        const Patch p{i};
        if (!md.cx.alive(p) || md.cx.is_boundary(p) || (md.cx.patch_flags[i] & flag_feature)) continue;
        md.emb.patch_halffaces(md.mesh, p, faces);
        for (const HalfFace h : faces) {
            const Tet c = tet_of(h);
            const Vert apex = md.mesh.vert(c, lf_of(h));
            if (md.emb.on_patch(apex) || md.emb.on_arc(apex)) continue;
            ShiftStats st;
            DirtyVerts dirty;
            const PatchShiftResult r = patch_shift(md.mesh, md.emb, p, c, st, dirty);
            if (r.ok() && !r.refined) return p;
        }
    }
    return {};
}

/// The pass with both checkers after every shift; it must end valid, with no rollback.
collapse::RelaxStats relax_checked(Model& md) {
    collapse::RelaxOptions o;
    o.check_every = true;
    collapse::RelaxStats st;
    const collapse::RelaxResult r = collapse::relax_geometry(md.cx, md.mesh, md.emb, o, st);
    REQUIRE_MESSAGE(r.ok, r.error);
    CHECK(st.rollbacks == 0);
    CHECK(st.checks_run == st.arc_shifts + st.patch_shifts);
    CHECK_MESSAGE(first_violation(md).empty(), first_violation(md));
    return st;
}

/// A zero-free 8-block grid (seeded) deformed by `deform`, with `measure` before and after it. The
/// deformation must succeed, keep the embedding valid and grow the measure.
struct Deformed {
    synth::GeneratedTMesh g;
    double before = 0, after = 0;
};
template <class Deform>
Deformed deformed(std::uint64_t seed, double (*measure)(const TetMesh&, const Embedding&), Deform deform) {
    Deformed d{grid(8, seed, 0.0)};
    Model& md = *d.g.model;
    d.before = measure(md.mesh, md.emb);
    REQUIRE(deform(md));
    REQUIRE(first_violation(md).empty());
    d.after = measure(md.mesh, md.emb);
    REQUIRE(d.after > d.before + 1e-9);
    return d;
}

}  // namespace

TEST_CASE("relax/a bent arc is pulled straight again, check_embedding and check_tmesh clean after every shift") {
    Deformed d = deformed(3, collapse::total_arc_length, [](Model& md) { return bend_an_arc(md).valid(); });
    Model& md = *d.g.model;
    const double straight = d.before, bent = d.after;
    const collapse::RelaxStats st = relax_checked(md);
    CHECK(st.arc_shifts >= 1);
    CHECK(st.length_before == doctest::Approx(bent));
    CHECK(st.length_after < bent - 1e-6);                 // strictly shorter
    CHECK(st.length_after <= straight * (1 + 1e-9));      // and back to the straight arc (or better)
    CHECK(st.length_after == doctest::Approx(collapse::total_arc_length(md.mesh, md.emb)));
}

TEST_CASE("relax/a bulged patch is flattened again by patch shifts") {
    Deformed d = deformed(4, collapse::total_patch_area, [](Model& md) { return bulge_a_patch(md).valid(); });
    Model& md = *d.g.model;
    const double flat = d.before, bulged = d.after;
    const collapse::RelaxStats st = relax_checked(md);
    CHECK(st.arc_shifts == 0);
    CHECK(st.patch_shifts >= 1);
    CHECK(st.area_after < bulged - 1e-9);
    CHECK(st.area_after <= flat * (1 + 1e-9));
    CHECK(st.length_after == doctest::Approx(st.length_before));  // patch shifts never move arcs
}

TEST_CASE("relax/a straight configuration is left alone") {
    auto g = grid(27, 7, 0.0);
    Model& md = *g.model;
    const TetMesh before = md.mesh;
    const auto tags = md.emb.tags().hf;
    const collapse::RelaxStats st = relax_checked(md);
    CHECK(st.arc_shifts == 0);
    CHECK(st.patch_shifts == 0);
    CHECK(st.length_after == st.length_before);
    CHECK(st.area_after == st.area_before);
    CHECK(testing::identical(before, md.mesh));
    CHECK(md.emb.tags().hf == tags);
}

namespace {

struct CollapsedRun {
    synth::GeneratedTMesh g;
    collapse::CollapseResult r;
    collapse::CollapseStats st;
};

/// A 27-block grid with zeros (seeded), collapsed with the geometry pass on. NODEARCPATCHSHIFT
/// everywhere, first fans first: its fans bend the arcs the pass straightens (with node merges, 2026-12-22,
/// seed 1's arcs come out straight: 0 arc shifts, 12 patch shifts; with the cheapest fans first 0 arc
/// shifts, 5 patch shifts).
CollapsedRun collapse_and_relax(std::uint64_t seed, collapse::CheckMode check) {
    CollapsedRun run{grid(27, seed, 0.4), {}, {}};
    Model& md = *run.g.model;
    collapse::CollapseOptions opt;
    opt.check = check;
    opt.relax = true;
    opt.node_merge = false;
    opt.patch_merge = false;
    opt.cheapest_fan = false;
    run.r = collapse::collapse_zeros(md.cx, &md.mesh, &md.emb, opt, run.st);
    return run;
}

}  // namespace

TEST_CASE("relax/after the collapses of a generated grid: shorter arcs, smaller patches, valid after every shift") {
    const CollapsedRun run = collapse_and_relax(1, collapse::CheckMode::every);
    REQUIRE_MESSAGE(run.r.ok, run.r.error);
    const collapse::RelaxStats& x = run.st.relax;
    MESSAGE("arc shifts ", x.arc_shifts, ", patch shifts ", x.patch_shifts, ", length ", x.length_before, " -> ",
            x.length_after, ", area ", x.area_before, " -> ", x.area_after, ", refused ", x.refused);
    CHECK(x.ran);
    CHECK(x.rollbacks == 0);
    // the collapses leave bent arcs and bulged patches: the pass strictly shortens and shrinks them
    CHECK(x.arc_shifts > 0);
    CHECK(x.patch_shifts > 0);
    CHECK(x.length_after < x.length_before);
    CHECK(x.area_after < x.area_before);
    CHECK(x.checks_run == x.arc_shifts + x.patch_shifts);
    CHECK_MESSAGE(first_violation(*run.g.model).empty(), first_violation(*run.g.model));
}

TEST_CASE("relax/deterministic: the same collapse and pass twice give the identical mesh and embedding") {
    const CollapsedRun a = collapse_and_relax(3, collapse::CheckMode::end);
    const CollapsedRun b = collapse_and_relax(3, collapse::CheckMode::end);
    REQUIRE_MESSAGE(a.r.ok, a.r.error);
    REQUIRE(b.r.ok);
    CHECK(a.st.relax.arc_shifts + a.st.relax.patch_shifts > 0);
    CHECK(testing::identical(a.g.model->mesh, b.g.model->mesh));
    CHECK(a.g.model->emb.tags().hf == b.g.model->emb.tags().hf);
    CHECK(a.g.model->emb.tags().edge == b.g.model->emb.tags().edge);
    CHECK(a.g.model->emb.tags().vert == b.g.model->emb.tags().vert);
    CHECK(a.st.relax.arc_shifts == b.st.relax.arc_shifts);
    CHECK(a.st.relax.patch_shifts == b.st.relax.patch_shifts);
    CHECK(a.st.relax.length_after == b.st.relax.length_after);
    CHECK(a.st.relax.area_after == b.st.relax.area_after);
}
