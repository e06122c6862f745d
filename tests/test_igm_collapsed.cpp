/// engine/igm on a collapsed complex: s09c_bridge under its coarsest quantization (shared data; skipped
/// without it), collapsed and relaxed as `hexcollapse mesh` does. What a collapse leaves for the map —
/// chart triangles of 1e-10 beside ones of 1e-1, blocks whose mapped tets span 30 orders of magnitude —
/// must not make the map worse than its own first stage.
#include <doctest/doctest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "core/str.hpp"
#include "igm/igm.hpp"
#include "io/hexmesh_pipeline.hpp"
#include "test_files.hpp"

using namespace hexc;
namespace fs = std::filesystem;

namespace {

/// s09c_bridge, coarsest, collapsed with the geometry pass and NODEARCPATCHSHIFT everywhere in its old
/// fan order (its refinement is what leaves the flat faces and folding patch maps tested here; with node
/// merges, or with the cheapest fans first, the model has none of those faces, 2026-12-22); nullptr
/// without the shared data.
std::unique_ptr<Model> collapsed_bridge() {
    const fs::path file = test_files::data_root() / "mc3d-samples" / "hex-me" / "s09c_bridge_MC.hexex";
    if (!fs::exists(file)) {
        MESSAGE(str("no shared data at ", file.string(), " (set HEXCOLLAPSE_DATA); skipping"));
        return nullptr;
    }
    std::unique_ptr<Model> m = io::read_model(file.string());
    io::PrepareOptions po;  // coarsest
    po.collapse.relax = true;
    po.collapse.node_merge = false;
    po.collapse.patch_merge = false;
    po.collapse.cheapest_fan = false;
    io::PrepSeconds prep;
    const auto rep = io::prepare_model(*m, file.string(), po, prep);
    REQUIRE(rep.has_value());
    REQUIRE_MESSAGE(rep->result.ok, rep->result.error);
    REQUIRE(igm::zero_arcs(m->cx) == 0);
    return m;
}

/// A small untangling budget (the debug build), two threads, no refinement rounds, two vertex-sweep rounds.
igm::IgmOptions budget(std::uint32_t rounds, std::uint32_t lbfgs) {
    igm::IgmOptions o;
    o.threads = 2;
    o.max_rounds = rounds;
    o.max_lbfgs = lbfgs;
    o.max_refinements = 0;
    o.vertex_rounds = 2;
    return o;
}

}  // namespace

TEST_CASE("igm/after a collapse: faces flat on a side plane are split, every patch map is injective, the untangler never ends worse than Tutte") {
    const std::unique_ptr<Model> m = collapsed_bridge();
    if (!m) return;
    // interior faces whose corners the boundary map puts on one side plane (their edges on patches): the
    // tets on the two sides would need apexes on opposite sides of it (106 on this model)
    const igm::Degeneracies d = igm::forced_degeneracies(m->mesh, m->emb, m->cx);
    CHECK(!d.faces.empty());
    for (const HalfFace h : d.faces) CHECK_FALSE(m->emb.halfpatch_of(h).valid());
    const igm::IntegerGridMap map = igm::compute_igm(m->mesh, m->emb, m->cx, budget(6, 60));
    // mean-value weights folded 2, 61 and 22 triangles of patches 19, 34 and 36 in double precision
    std::uint32_t folded = 0;
    for (std::size_t p = 0; p < map.patches.size(); ++p) {
        CAPTURE(p);
        CHECK(map.patches[p].inverted == 0);
        folded += map.patches[p].inverted;
    }
    CHECK(folded == 0);
    // the blocks around the collapse: Tutte leaves hundreds of tets inverted, far below double precision
    // in size; the untangler used to end with more of them (s09c block 7: 297 after Tutte, 1332 after)
    std::uint32_t stuck = 0;
    for (std::size_t b = 0; b < map.blocks.size(); ++b) {
        const igm::BlockMap& bm = map.blocks[b];
        CAPTURE(b);
        CHECK(bm.inverted_final <= bm.inverted_tutte);
        stuck += bm.bijective() ? 0 : 1;
    }
    MESSAGE(str("s09c_bridge coarsest: ", map.blocks.size() - stuck, " of ", map.blocks.size(), " blocks bijective"));
}
