// NODEARCPATCHSHIFT's choice of fans (Alg. 2, rule I of App. A.2): of the patch fans at the traversed edge
// that reach an arc still to reconnect, the one needing the fewest rule I/III splits goes first.
#include <doctest/doctest.h>

#include <random>

#include "core/str.hpp"
#include "embedded_grid.hpp"
#include "shift/shift.hpp"
#include "synth/tmesh_gen.hpp"

using namespace hexc;
using fixtures::violations;

namespace {

struct WalkResult {
    std::uint64_t applied = 0, splits = 0, rule1 = 0;
    std::uint32_t tets = 0;
    std::string first_violation;
};

/// `ops` NODEARCPATCHSHIFTs on a fresh generated model, each at a random node along the end edge of a
/// random one of its arcs (the draws depend on the seed only, so both orders see the same sequence of
/// requests), both checkers after every applied one, de-refinement every 8 calls.
WalkResult walk(bool cheapest_fan, int ops) {
    auto md = synth::generate_tmesh({.blocks = 8, .target_tets = 1500, .seed = 3}).model;
    md->mesh.listener = &md->emb;
    std::mt19937_64 rng(17);
    ShiftStats st;
    DirtyVerts dirty;
    WalkResult out;
    for (int k = 0; k < ops && out.first_violation.empty(); ++k) {
        const Node n{static_cast<std::uint32_t>(rng() % md->cx.n_nodes())};
        const auto& arcs = md->cx.node_halfarcs[n.v];
        const HalfArc h = arcs[rng() % arcs.size()];
        const Edge e = h.reversed() ? md->emb.arc_last(h.arc()) : md->emb.arc_first(h.arc());
        const NodeArcPatchShiftResult r = node_arc_patch_shift(md->mesh, md->emb, n, e, st, dirty, {}, cheapest_fan);
        if (r.why == ShiftRefusal::refinement_failed) out.first_violation = str("op ", k, ": ", r.stage);
        if (r.ok()) {
            ++out.applied;
            if (const std::string v = violations(*md); !v.empty()) out.first_violation = str("op ", k, ": ", v);
        }
        if (k % 8 == 7) derefine(md->mesh, dirty, st);
    }
    out.splits = st.edge_splits + st.face_splits + st.tet_splits;
    out.rule1 = st.by_rule[0];
    out.tets = md->mesh.n_tets();
    return out;
}

}  // namespace

TEST_CASE("node_arc_patch_shift/the cheapest fans first: valid, and fewer splits than the first fans found") {
    const WalkResult cheap = walk(true, 160), first = walk(false, 160);
    CHECK_MESSAGE(cheap.first_violation.empty(), cheap.first_violation);
    CHECK_MESSAGE(first.first_violation.empty(), first.first_violation);
    MESSAGE("applied ", cheap.applied, " / ", first.applied, ", splits ", cheap.splits, " / ", first.splits,
            " (rule I ", cheap.rule1, " / ", first.rule1, "), tets after ", cheap.tets, " / ", first.tets);
    REQUIRE(cheap.applied > 10);
    // the fans differ in cost only where an arc is reachable through several patches at e, or the order
    // matters; over the walk the cheapest-first order must refine strictly less
    CHECK(cheap.splits < first.splits);
    CHECK(cheap.rule1 <= first.rule1);
}
