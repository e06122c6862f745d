/// Benchmarks of the .hexex reader (io/hexex.hpp) and of 1:8 refinement (io/refine.hpp) at the paper's
/// scale: the largest shared MC3D sample (by tet count; $HEXCOLLAPSE_DATA, else <repo>/../shared/data) as
/// it is and refined `level` times (8^level x its tets: 7745 -> 62k, 496k, 3.97M for broken_bullet).
///
///   BM_read_hexex/level:L/exact:E   read_hexex of the sample refined L times (the file is made once, untimed,
///                                   with refine + write_hexex, in the temp directory, removed at exit);
///                                   E = ReadOptions::keep_exact
///   BM_refine_hexex/level:L         refine(sample, L) in memory, exact charts
///
/// Level 3 runs only with HEXC_BENCH_IO_LEVEL3=1 (memory). Time is this thread's CPU time (bench_clock.hpp).
/// Counters: tets, file_MB, MB_per_s, ns_per_tet; model_B_per_tet, the bytes the resulting model holds
/// (mesh arrays + exact values with their limbs); and the peak resident set of the timed part:
/// rss_peak_MiB (VmHWM, reset first via /proc/self/clear_refs) and rss_peak_B_per_tet = (VmHWM - VmRSS
/// before) / tets, what the result and the work need. Read + build per sample: bench_build.cpp.
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench_clock.hpp"
#include "bench_data.hpp"
#include "core/str.hpp"
#include "io/hexex.hpp"
#include "io/refine.hpp"

namespace {

namespace fs = std::filesystem;
using namespace hexc;
using bench::data_root;
using bench::now_seconds;

/// SkipWithError keeps a const char*; the message must outlive the run.
void skip(benchmark::State& state, std::string msg) {
    static std::vector<std::unique_ptr<std::string>> keep;
    keep.push_back(std::make_unique<std::string>(std::move(msg)));
    state.SkipWithError(keep.back()->c_str());
}

/// The tet count of a .hexex from its header (the line after the vertices); 0 if unreadable.
std::uint64_t header_tets(const fs::path& p) {
    std::ifstream in(p);
    std::uint64_t nv = 0, nt = 0;
    std::string line;
    if (!(in >> nv)) return 0;
    std::getline(in, line);
    for (std::uint64_t i = 0; i < nv && std::getline(in, line);)
        i += line.find_first_not_of(" \t\r") != std::string::npos;
    return in >> nt ? nt : 0;
}

/// The MC3D sample with the most tets, or an empty path.
fs::path largest_sample() {
    static const fs::path best = [] {
        fs::path b;
        std::uint64_t most = 0;
        std::error_code ec;
        const fs::path root = data_root() / "mc3d-samples";
        if (!fs::is_directory(root, ec)) return b;
        for (const auto& e : fs::recursive_directory_iterator(root))
            if (e.is_regular_file() && e.path().extension() == ".hexex")
                if (const std::uint64_t n = header_tets(e.path()); n > most || (n == most && e.path() < b))
                    most = n, b = e.path();
        return b;
    }();
    return best;
}

/// The refined files, made once per level and removed at exit.
struct RefinedFiles {
    std::map<int, fs::path> files;
    ~RefinedFiles() {
        std::error_code ec;
        for (const auto& [level, p] : files)
            if (level > 0) fs::remove(p, ec);
    }
    /// The sample refined `level` times as a file; empty when the sample is absent.
    const fs::path& get(int level) {
        if (auto it = files.find(level); it != files.end()) return it->second;
        const fs::path src = largest_sample();
        if (src.empty() || level == 0) return files[level] = src;
        const fs::path p = fs::temp_directory_path() / str("hexc_bench_io.", ::getpid(), ".level", level, ".hexex");
        io::write_hexex(p, io::refine(io::read_hexex(src), static_cast<std::uint32_t>(level)));
        return files[level] = p;
    }
};
RefinedFiles& refined_files() {
    static RefinedFiles f;
    return f;
}

/// Resident-set figures from /proc/self/status ("VmHWM", "VmRSS") in MiB; 0 when unavailable.
double proc_status_mib(const char* key) {
    std::ifstream f("/proc/self/status");
    const std::size_t n = std::strlen(key);
    for (std::string line; std::getline(f, line);)
        if (line.compare(0, n, key) == 0 && line.size() > n && line[n] == ':')
            return std::stod(line.substr(n + 1)) / 1024.0;
    return 0;
}

/// Returns freed heap memory to the kernel (malloc_trim), then resets the kernel's peak-RSS mark to the
/// current RSS (Linux >= 4.0); false if not possible. Without the trim, memory freed by earlier cases stays
/// resident and a later case's peak hides in it.
bool reset_peak_rss() {
    malloc_trim(0);
    std::ofstream f("/proc/self/clear_refs");
    f << "5";
    f.flush();
    return static_cast<bool>(f);
}

/// Bytes a heap block of n bytes occupies in glibc malloc (8 B header, 16 B granules, 32 B minimum).
std::size_t heap_block(std::size_t n) {
    return std::max<std::size_t>(32, (n + 8 + 15) / 16 * 16);
}

/// Bytes the model holds: the mesh's arrays, and the exact parameters with their limbs.
double model_bytes(const io::HexexModel& m) {
    std::size_t b = m.mesh.memory_bytes() + m.exact_uvw.capacity() * sizeof(Vec3Q) + m.corner_rational.capacity();
    for (const Vec3Q& q : m.exact_uvw)
        for (const mpq_class& x : q)
            for (const mpz_srcptr z : {x.get_num_mpz_t(), x.get_den_mpz_t()})
                if (z->_mp_alloc > 0) b += heap_block(static_cast<std::size_t>(z->_mp_alloc) * sizeof(mp_limb_t));
    return static_cast<double>(b);
}

/// The peak-memory counters of one timed part that started at `rss_before` MiB.
void memory_counters(benchmark::State& state, bool reset, double rss_before, double tets) {
    const double peak = proc_status_mib("VmHWM");
    state.counters["rss_peak_MiB"] = peak;
    if (reset) state.counters["rss_peak_B_per_tet"] = (peak - rss_before) * 1048576.0 / tets;
}

void BM_read_hexex(benchmark::State& state) {
    const int level = static_cast<int>(state.range(0));
    const bool exact = state.range(1) != 0;
    fs::path file;
    try {
        file = refined_files().get(level);
    } catch (const std::exception& e) {
        return skip(state, str("making the refined file failed: ", e.what()));
    }
    if (file.empty())
        return skip(state,
                    str("no MC3D samples under ", (data_root() / "mc3d-samples").string(), " (set HEXCOLLAPSE_DATA)"));
    const double bytes = static_cast<double>(fs::file_size(file));
    double seconds = 0, tets = 0, held = 0;
    const bool reset = reset_peak_rss();
    const double rss_before = proc_status_mib("VmRSS");
    for (auto _ : state) {
        const double t0 = now_seconds();
        io::HexexModel m = io::read_hexex(file, {.keep_exact = exact});
        const double dt = now_seconds() - t0;
        state.SetIterationTime(dt);
        seconds += dt;
        tets = m.mesh.n_tets();
        held = model_bytes(m);
    }
    state.counters["model_B_per_tet"] = held / tets;
    memory_counters(state, reset, rss_before, tets);
    const auto it = static_cast<double>(state.iterations());
    state.SetBytesProcessed(static_cast<std::int64_t>(bytes) * state.iterations());
    state.counters["tets"] = tets;
    state.counters["file_MB"] = bytes / 1e6;
    state.counters["MB_per_s"] = bytes * it / seconds / 1e6;
    state.counters["ns_per_tet"] = 1e9 * seconds / (it * tets);
    state.SetLabel(file.filename().string().substr(0, 40));
}

void BM_refine_hexex(benchmark::State& state) {
    const int level = static_cast<int>(state.range(0));
    const fs::path src = largest_sample();
    if (src.empty())
        return skip(state,
                    str("no MC3D samples under ", (data_root() / "mc3d-samples").string(), " (set HEXCOLLAPSE_DATA)"));
    const io::HexexModel base = io::read_hexex(src);
    double seconds = 0, tets = 0, held = 0;
    const bool reset = reset_peak_rss();
    const double rss_before = proc_status_mib("VmRSS");
    for (auto _ : state) {
        state.PauseTiming();
        io::HexexModel m = base;
        state.ResumeTiming();
        const double t0 = now_seconds();
        m = io::refine(std::move(m), static_cast<std::uint32_t>(level));
        const double dt = now_seconds() - t0;
        state.SetIterationTime(dt);
        seconds += dt;
        tets = m.mesh.n_tets();
        held = model_bytes(m);
    }
    state.counters["model_B_per_tet"] = held / tets;
    memory_counters(state, reset, rss_before, tets);
    const auto it = static_cast<double>(state.iterations());
    state.SetItemsProcessed(static_cast<std::int64_t>(tets) * state.iterations());
    state.counters["tets"] = tets;
    state.counters["ns_per_tet"] = 1e9 * seconds / (it * tets);
    state.SetLabel(src.filename().string().substr(0, 40));
}

}  // namespace

// Levels 0..2 by default (7.7k, 62k, 496k tets). Level 3 (3.97M tets: a ~1.2 GB file, ~6 GB resident with
// exact values) only with HEXC_BENCH_IO_LEVEL3=1 in the environment, since the machine may be shared.
BENCHMARK(BM_read_hexex)
    ->ArgNames({"level", "exact"})
    ->ArgsProduct({{0, 1, 2}, {1, 0}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_refine_hexex)->ArgNames({"level"})->Arg(1)->Arg(2)->UseManualTime()->Unit(benchmark::kMillisecond);

namespace {
[[maybe_unused]] const bool level3_registered = [] {
    const char* e = std::getenv("HEXC_BENCH_IO_LEVEL3");
    if (!e || std::string(e) != "1") return false;
    benchmark::RegisterBenchmark("BM_read_hexex", BM_read_hexex)
        ->ArgNames({"level", "exact"})
        ->Args({3, 1})
        ->Args({3, 0})
        ->Iterations(1)
        ->UseManualTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("BM_refine_hexex", BM_refine_hexex)
        ->ArgNames({"level"})
        ->Arg(3)
        ->Iterations(1)
        ->UseManualTime()
        ->Unit(benchmark::kMillisecond);
    return true;
}();
}  // namespace
