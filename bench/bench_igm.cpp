/// Time per stage of the hex meshing pipeline (io/hexmesh_pipeline.hpp) on the five shared MC3D samples
/// whose reference quantization has no zero elements ($HEXCOLLAPSE_DATA, else <repo>/../shared/data).
///
///   BM_hexmesh/sample:S/scale:K   read .hexex, build the complex, apply the .hexq with every length
///                                 times K, map (engine/igm, one thread so the thread CPU clock counts
///                                 it all), extract (engine/hex)
///
/// Time is this thread's CPU time (bench_clock.hpp). Counters per iteration: read_s, build_s, igm_s,
/// extract_s; hexes, min_sj, avg_sj (scaled Jacobian), inverted, bijective_pct (blocks whose map is
/// bijective after untangling), bijective_tutte_pct (after 3D Tutte), splits.
#include <benchmark/benchmark.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bench_clock.hpp"
#include "build/build_complex.hpp"
#include "hex/hex_mesh.hpp"
#include "igm/igm.hpp"
#include "io/build_model.hpp"
#include "io/hexex.hpp"
#include "io/hexq.hpp"

namespace {

namespace fs = std::filesystem;
using namespace hexc;
using bench::now_seconds;

fs::path data_root() {
    if (const char* e = std::getenv("HEXCOLLAPSE_DATA"); e && *e) return e;
    return fs::path(HEXC_REPO_ROOT) / ".." / "shared" / "data";
}

struct Sample {
    const char* hexex;
    const char* hexq;
};
constexpr std::array<Sample, 5> kSamples{{
    {"hex-me/s01c_cube_MC.hexex", "s01c_cube.hexq"},
    {"metamesh-guided-hexalab/2017_-_Explicit_Cylindrical_Maps_for_General_Tubular_Shapes_cylinder_grid_MC.hexex",
     "2017_-_Explicit_Cylindrical_Maps_for_General_Tubular_Shapes_cylinder_grid.hexq"},
    {"metamesh-guided-hexalab/"
     "2019_-_Dual_Sheet_Meshing_-_An_Interactive_Approach_to_Robust_Hexahedralization_double-torus_MC.hexex",
     "2019_-_Dual_Sheet_Meshing_-_An_Interactive_Approach_to_Robust_Hexahedralization_double-torus.hexq"},
    {"singularity-constrained-fields/fanpart_MC.hexex", "fanpart.hexq"},
    {"singularity-constrained-fields/sphere_MC.hexex", "sphere.hexq"},
}};

void BM_hexmesh(benchmark::State& state) {
    const Sample& s = kSamples[static_cast<std::size_t>(state.range(0))];
    const auto scale = static_cast<std::int32_t>(state.range(1));
    const fs::path hexex = data_root() / "mc3d-samples" / s.hexex, hexq = data_root() / "reference-quantizations" / s.hexq;
    if (!fs::exists(hexex) || !fs::exists(hexq)) {
        state.SkipWithError("shared sample not found (set HEXCOLLAPSE_DATA)");
        return;
    }
    double t_read = 0, t_build = 0, t_igm = 0, t_extract = 0;
    igm::IntegerGridMap map;
    hex::Quality q;
    igm::IgmOptions opt;
    opt.threads = 1;
    for (auto _ : state) {
        const double start = now_seconds();
        double t0 = start;
        io::HexexModel hm = io::read_hexex(hexex);
        double t1 = now_seconds();
        t_read += t1 - t0;
        const auto md = io::build_model(hm);
        io::read_hexq(hexq, md->mesh, md->emb, md->cx);
        for (auto& l : md->cx.arc_length) l *= scale;
        t0 = now_seconds();
        t_build += t0 - t1;
        map = igm::compute_igm(md->mesh, md->emb, md->cx, opt);
        t1 = now_seconds();
        t_igm += t1 - t0;
        const hex::HexMesh h = hex::extract_hexes(map, md->cx);
        t0 = now_seconds();
        t_extract += t0 - t1;
        state.SetIterationTime(t0 - start);
        q = hex::hex_quality(h);
    }
    const auto n = static_cast<double>(state.iterations());
    state.counters["read_s"] = t_read / n;
    state.counters["build_s"] = t_build / n;
    state.counters["igm_s"] = t_igm / n;
    state.counters["extract_s"] = t_extract / n;
    state.counters["hexes"] = q.hexes;
    state.counters["min_sj"] = q.min_scaled_jacobian;
    state.counters["avg_sj"] = q.avg_scaled_jacobian;
    state.counters["inverted"] = q.inverted;
    state.counters["bijective_pct"] = map.bijective_blocks_percent();
    state.counters["bijective_tutte_pct"] =
        map.blocks.empty() ? 100.0 : 100.0 * map.bijective_blocks_after_tutte() / static_cast<double>(map.blocks.size());
    state.counters["splits"] = map.splits;
}
BENCHMARK(BM_hexmesh)
    ->ArgNames({"sample", "scale"})
    ->ArgsProduct({{0, 1, 2, 3, 4}, {1, 4, 8}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
