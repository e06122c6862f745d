/// engine/collapse on the 13 shared MC3D samples under the reference implementation's coarsest
/// quantizations (.hexq): every sample collapses completely (fandisk needs a block bisection, Alg. 4),
/// the connectivity alone (dry run) on all of them and the embedded collapse, with check_embedding +
/// check_tmesh after every operator, on the samples of up to 8000 tets whose zeros collapse with little
/// refinement (fandisk among them).
#include <doctest/doctest.h>

#include <set>
#include <string>
#include <vector>

#include "check/check_embedding.hpp"
#include "check/check_tmesh.hpp"
#include "cli/quantize_cmd.hpp"
#include "collapse/collapse.hpp"
#include "core/str.hpp"
#include "io/hexq.hpp"
#include "quantize/check_quantization.hpp"
#include "test_files.hpp"

using namespace hexc;
using namespace hexc::test_files;

TEST_CASE("collapse/MC3D samples with the reference quantizations: dry runs, and embedded runs checked after every operator") {
    const fs::path root = data_root() / "mc3d-samples", refs = data_root() / "reference-quantizations";
    const std::vector<fs::path> files = files_under(root, ".hexex");
    if (files.empty() || !fs::is_directory(refs)) {
        MESSAGE(str("no MC3D samples or reference quantizations under ", data_root().string(), " (set HEXCOLLAPSE_DATA); skipping"));
        return;
    }
    const std::set<std::string> embedded{"s07c_notch", "broken_bullet", "2019_-_Symmetric_Moving_Frames_hex_brokenbullet",
                                         "s10c_cyl_cutsphere",
                                         "2017_-_Hexahedral_Mesh_Generation_via_Constrained_Quadrilateralization_fandisk"};
    int collapsed = 0, embedded_runs = 0;
    for (const fs::path& f : files) {
        std::string name = f.stem().string();
        name = name.substr(0, name.size() - 3);  // drop "_MC"
        CAPTURE(name);
        const fs::path q = refs / (name + ".hexq");
        REQUIRE(fs::exists(q));
        for (const bool with_mesh : {false, true}) {
            if (with_mesh && !embedded.count(name)) continue;
            const auto md = cli::read_model(f.string());
            io::read_hexq(q, md->mesh, md->emb, md->cx);
            REQUIRE(check_quantization(md->cx).empty());
            const ZeroCounts z0 = zero_counts(md->cx);
            const std::uint64_t hexes = hex_count(md->cx);
            collapse::CollapseOptions opt;
            opt.check = collapse::CheckMode::every;
            collapse::CollapseStats st;
            const auto r = collapse::collapse_zeros(md->cx, with_mesh ? &md->mesh : nullptr, with_mesh ? &md->emb : nullptr, opt, st);
            MESSAGE(name, std::string(with_mesh ? " embedded" : " dry"), ": zero ", z0.blocks, "/", z0.patches, "/", z0.arcs, ", ops ",
                    st.arc_collapses, "/", st.patch_collapses, "/", st.block_collapses, ", bisections ", st.patch_bisections,
                    ", tets ", md->mesh.n_tets(), r.ok ? "" : str(": ", r.error));
            if (name.find("fandisk") != std::string::npos) CHECK(st.block_bisections > 0);
            REQUIRE_MESSAGE(r.ok, r.error);
            CHECK(check_tmesh(md->cx, {.after_collapse = true}).empty());
            CHECK(hex_count(md->cx) == hexes);
            if (with_mesh) {
                CHECK(check_embedding(md->mesh, md->emb).empty());
                ++embedded_runs;
            } else {
                ++collapsed;
            }
        }
    }
    CHECK(collapsed == 13);
    CHECK(embedded_runs == 5);
}
