/// fuzz_mesh_ops: the libFuzzer entry for the local mesh operations and, without HEXC_LIBFUZZER, its
/// seeded replay driver:
///
///   fuzz_mesh_ops --seed S --ops N [--tets T] [--shape box|ball|grid | --start K]
///                 [--tags independent|consistent] [--charts identity|rigid] [--trace-from K]
///       N operations, each applied and checked, on a TetGen mesh of about T tets (grid: the Kuhn cube
///       grid of about T tets), driven by bytes from std::mt19937_64(S). Start tags are independent per
///       half-face for even seeds and face-consistent for odd ones unless --tags says otherwise. Charts
///       are the identity (uvw = position) unless --charts rigid (assign_rigid_charts; see README.md).
///       --start K starts instead from the libFuzzer entry's start mesh K (0..15, start_meshes.hpp: TetGen
///       shapes, Kuhn grids, a single tet, two tets, closed edge rings, boundary fans).
///   fuzz_mesh_ops --corpus DIR
///       every file of DIR (sorted by name) through the libFuzzer entry.
///
/// Ends with the line "<passed> passed, <failed> failed", where <passed> counts the operations applied
/// and checked; on failure also prints the seed (or file), the operation and the first violation, and
/// exits 1. A failure in a seeded run replays with the same arguments; --trace-from K prints every
/// operation from attempt K on.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "mesh_ops_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const hexc::fuzz::RunStats st = hexc::fuzz::fuzz_one_input(data, size);
    if (st.failed) {
        std::fprintf(stderr, "fuzz_mesh_ops: %s\n", st.message.c_str());
        std::abort();
    }
    return 0;
}

#ifndef HEXC_LIBFUZZER

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "corpus.hpp"
#include "mesh/ops.hpp"
#include "start_meshes.hpp"
#include "synth/tetgen_shapes.hpp"

namespace {

using namespace hexc;
using namespace hexc::fuzz;

struct Args {
    bool seeded = false;
    std::uint64_t seed = 1, ops = 10000, trace_from = ~std::uint64_t{0};
    std::uint32_t tets = 100;
    std::string shape = "box", corpus;
    int tags = -1, start = -1, charts = -1;
};

[[noreturn]] void usage(const std::string& why) {
    std::cerr << "fuzz_mesh_ops: " << why << "\n"
              << "usage: fuzz_mesh_ops --seed S --ops N [--tets T] [--shape box|ball|grid | --start K]\n"
              << "                     [--tags independent|consistent] [--charts identity|rigid] [--trace-from K]\n"
              << "       fuzz_mesh_ops --corpus DIR\n";
    std::exit(2);
}

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string_view k = argv[i];
        if (i + 1 >= argc) usage(std::string("missing value for ") + argv[i]);
        const std::string v = argv[++i];
        try {
            if (k == "--seed") {
                a.seed = std::stoull(v);
                a.seeded = true;
            } else if (k == "--ops") {
                a.ops = std::stoull(v);
                a.seeded = true;
            } else if (k == "--tets") {
                a.tets = static_cast<std::uint32_t>(std::stoul(v));
            } else if (k == "--shape") {
                a.shape = v;
            } else if (k == "--start") {
                a.start = std::stoi(v) & 15;
            } else if (k == "--tags" && (v == "independent" || v == "consistent")) {
                a.tags = v == "consistent";
            } else if (k == "--charts" && (v == "identity" || v == "rigid")) {
                a.charts = v == "rigid";
            } else if (k == "--trace-from") {
                a.trace_from = std::stoull(v);
            } else if (k == "--corpus") {
                a.corpus = v;
            } else {
                usage("unknown option or value: " + std::string(k) + " " + v);
            }
        } catch (const std::logic_error&) {
            usage("bad value " + v + " for " + std::string(k));
        }
    }
    if (a.shape != "box" && a.shape != "ball" && a.shape != "grid") usage("unknown shape " + a.shape);
    if (a.corpus.empty()) a.seeded = true;
    return a;
}

void print_stats(const RunStats& st, double seconds) {
    std::cout << "  " << st.attempts << " operations decoded in " << seconds << " s: " << st.applied << " applied, "
              << st.refused << " refused (each checked bit-identical), " << st.skipped << " without a live element, "
              << st.restarts << " restarts\n";
    std::cout << "  applied/refused:";
    for (int i = 0; i < n_fuzz_ops; ++i)
        std::cout << " " << to_string(static_cast<FuzzOp>(i)) << " " << st.applied_by_op[i] << "/"
                  << st.refused_by_op[i];
    std::cout << "\n  refusals:";
    for (int i = 1; i <= static_cast<int>(Refusal::vetoed); ++i)
        std::cout << " " << to_string(static_cast<Refusal>(i)) << " " << st.refusals[i] << ";";
    std::cout << "\n  tets between " << st.min_tets << " and " << st.max_tets << "; start tags "
              << (st.face_consistent_tags ? "face-consistent" : "independent per half-face") << "; worst volume error "
              << st.max_volume_error << " x R L^2";
    if (st.max_chart_error > 0) std::cout << "; worst rigid-chart drift " << st.max_chart_error;
    std::cout << "\n";
}

int run_seeded(const Args& a) {
    TetMesh m;
    std::string what = a.shape;
    if (a.start >= 0) {
        m = start_mesh(static_cast<std::uint8_t>(a.start), &what);
    } else if (a.shape == "grid") {
        const int n = std::max(1, static_cast<int>(std::lround(std::cbrt(a.tets / 6.0))));
        m = kuhn_grid(n);
    } else {
        // TetGen's count follows its volume bound only roughly (quality refinement dominates small
        // meshes): try a few bounds and keep the mesh closest to the requested size.
        const synth::Shape sh = a.shape == "box" ? synth::Shape::box : synth::Shape::ball;
        double best = 1e300;
        for (const double f : {1.0, 0.7, 0.5, 0.35, 0.25, 0.15, 0.1, 0.05}) {
            TetMesh c = synth::tetgen_shape({sh, std::max<std::uint32_t>(1, static_cast<std::uint32_t>(f * a.tets))});
            const double d = std::abs(std::log(double(c.n_tets()) / std::max<std::uint32_t>(1, a.tets)));
            if (d < best) best = d, m = std::move(c);
        }
    }
    if (a.charts == 1) {
        assign_rigid_charts(m, a.seed);
        what += ", rigid charts";
    }
    std::cout << "fuzz_mesh_ops: seed " << a.seed << ", " << a.ops << " ops on " << what << " (" << m.n_tets()
              << " tets, " << m.n_verts() << " verts)" << std::endl;
    ByteSource in(a.seed);
    RunOptions opt;
    opt.max_applied = a.ops;
    opt.max_attempts = 20 * a.ops + 1000;
    opt.trace_from = a.trace_from;
    opt.tag_mode = a.tags >= 0 ? a.tags : static_cast<int>(a.seed & 1u);
    opt.progress_every = std::max<std::uint64_t>(1, a.ops / 5);
    const auto t0 = std::chrono::steady_clock::now();
    opt.progress = [&](const RunStats& st, const TetMesh& mesh) {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cout << "  op " << st.applied << ": " << mesh.n_tets() << " tets, " << mesh.n_verts() << " verts, "
                  << st.refused << " refused, " << s << " s" << std::endl;
    };
    const RunStats st = run_ops(m, in, opt);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    print_stats(st, s);
    if (st.failed) {
        std::cout << "FAILED: seed " << a.seed << " on " << what << " (--tets " << a.tets << "): " << st.message
                  << "\n";
        std::cout << st.applied << " passed, 1 failed" << std::endl;
        return 1;
    }
    std::cout << st.applied << " passed, 0 failed" << std::endl;
    return 0;
}

int run_corpus(const Args& a) {
    std::vector<CorpusFile> files;
    std::string error;
    if (!read_corpus(a.corpus, files, error)) usage(error);
    std::cout << "fuzz_mesh_ops: corpus " << a.corpus << ", " << files.size() << " files" << std::endl;
    std::uint64_t passed = 0, failed = 0;
    for (const auto& f : files) {
        const RunStats st = fuzz_one_input(reinterpret_cast<const std::uint8_t*>(f.bytes.data()), f.bytes.size());
        passed += st.applied;
        if (st.failed) {
            ++failed;
            std::cout << "FAILED: " << f.path.string() << ": " << st.message << "\n";
        }
    }
    std::cout << passed << " passed, " << failed << " failed" << std::endl;
    return failed ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    const Args a = parse(argc, argv);
    int rc = 0;
    if (!a.corpus.empty()) rc |= run_corpus(a);
    if (a.seeded) rc |= run_seeded(a);
    return rc;
}

#endif  // HEXC_LIBFUZZER
