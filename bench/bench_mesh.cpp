/// Benchmarks of the local operations of mesh/ops.hpp on TetGen meshes (synth::tetgen_shape, unit box).
///
/// Single-operation cases (split_tet, split_face, split_edge, collapse_edge, remove_vertex) run batches
/// of kBatch operations per iteration on one prepared mesh and time only the measured half with a clock
/// (UseManualTime): each iteration does the batch, then undoes it untimed (split -> collapse back, or
/// collapse -> split again), so the mesh returns to its starting topology and the next batch sees the
/// same sizes and reuses freed ids through the LIFO free lists, the steady state of a refine/de-refine
/// loop. Targets come in batches of different elements, in a fixed shuffled order, so the batches walk
/// the whole store rather than one hot cache line. Read the "Time" column (per batch) or the counters;
/// the "CPU" column of a manual-time case includes the untimed undo.
///
/// Counters: ns_per_op (measured time / operations), ns_per_tet (split_edge: per incident ring tet),
/// k (ring size), star_from / star_to / val_from / val_to (collapse: tets around and edges at the moved
/// and kept vertex). Items are operations; the cycle counts input tets.
///
/// Every case checks the mesh once at its end, outside the timing: counts back to the start and
/// check_topology clean, or the case reports an error.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <sys/resource.h>

#include "check/check_topology.hpp"
#include "core/str.hpp"
#include "mesh/ops.hpp"
#include "synth/tetgen_shapes.hpp"

namespace {

using namespace hexc;
using Clock = std::chrono::steady_clock;

constexpr std::uint32_t kOpMeshTets = 100000;  ///< TetGen target for the single-operation cases
constexpr std::size_t kBatch = 1024;           ///< operations per iteration

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// SkipWithError keeps a const char*; the message must outlive the run.
void fail(benchmark::State& state, std::string msg) {
    static std::vector<std::unique_ptr<std::string>> keep;
    keep.push_back(std::make_unique<std::string>(std::move(msg)));
    state.SkipWithError(keep.back()->c_str());
}

/// The TetGen unit box with about `target` tets, built and checked once per process (10^6 takes a
/// while). nullptr (and the case skipped) if the generated mesh is invalid.
const TetMesh* cached_box(benchmark::State& state, std::uint32_t target) {
    static std::map<std::uint32_t, std::unique_ptr<TetMesh>> cache;
    auto& slot = cache[target];
    if (!slot) {
        synth::ShapeOptions opt;
        opt.shape = synth::Shape::box;
        opt.target_tets = target;
        slot = std::make_unique<TetMesh>(synth::tetgen_shape(opt));
        if (const auto v = check_topology(*slot); !v.empty()) {
            fail(state, "TetGen box: " + first_violation(v));
            slot.reset();
            return nullptr;
        }
    }
    return slot.get();
}

template <class T>
void shuffle_fixed(std::vector<T>& v) {
    std::mt19937 rng(20230731u);
    std::shuffle(v.begin(), v.end(), rng);
}

/// Bytes of the store's arrays counted by size, not capacity: the floor memory_bytes() can reach.
std::size_t used_bytes(const TetMesh& m) {
    auto b = [](const auto& v) { return v.size() * sizeof(v[0]); };
    return b(m.tet_vert) + b(m.tet_adj) + b(m.tet_edge) + b(m.tet_uvw) + b(m.tet_gen) + b(m.edge_vert) +
           b(m.edge_hf) + b(m.edge_gen) + b(m.vert_pos) + b(m.vert_hf) + b(m.vert_gen);
}

/// Counts restored and check_topology clean; otherwise the case is marked failed.
bool verify_restored(benchmark::State& state, const TetMesh& m, const TetMesh& ref, std::uint64_t refused) {
    if (refused) {
        fail(state, str(refused, " operations refused"));
        return false;
    }
    if (m.n_tets() != ref.n_tets() || m.n_edges() != ref.n_edges() || m.n_verts() != ref.n_verts()) {
        fail(state, str("counts not restored: T ", m.n_tets(), "/", ref.n_tets(), " E ", m.n_edges(), "/",
                        ref.n_edges(), " V ", m.n_verts(), "/", ref.n_verts()));
        return false;
    }
    if (const auto v = check_topology(m); !v.empty()) {
        fail(state, "check_topology: " + first_violation(v));
        return false;
    }
    return true;
}

bool ring_open(const TetMesh& m, const std::vector<RingTet>& ring) {
    return !m.tet_adj[4 * ring.front().t.v + ring.front().ld].valid();
}

/// Interior edges whose ring has exactly k tets (any size for k == 0), pairwise without a common ring
/// tet, so that splitting a whole batch gives every edge the ring it had alone. Greedy over a shuffled
/// edge order, which spreads the picks over the mesh.
std::vector<Edge> independent_edges(const TetMesh& m, std::uint32_t k) {
    std::vector<Edge> order;
    for (std::uint32_t i = 0; i < m.edge_capacity(); ++i)
        if (m.alive(Edge{i})) order.push_back(Edge{i});
    shuffle_fixed(order);
    std::vector<char> used(m.tet_capacity(), 0);
    std::vector<RingTet> ring;
    std::vector<Edge> out;
    for (const Edge e : order) {
        m.edge_ring(e, ring);
        if (ring_open(m, ring) || (k && ring.size() != k)) continue;
        if (std::any_of(ring.begin(), ring.end(), [&](const RingTet& r) { return used[r.t.v]; })) continue;
        for (const RingTet& r : ring) used[r.t.v] = 1;
        out.push_back(e);
    }
    return out;
}

/// Interior half-faces (one per face) whose two tets are used by no other pick.
std::vector<HalfFace> independent_faces(const TetMesh& m) {
    std::vector<HalfFace> order;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        if (!m.alive(Tet{t})) continue;
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(Tet{t}, lf);
            if (!m.is_boundary(h) && h < m.opp(h)) order.push_back(h);
        }
    }
    shuffle_fixed(order);
    std::vector<char> used(m.tet_capacity(), 0);
    std::vector<HalfFace> out;
    for (const HalfFace h : order) {
        const Tet a = tet_of(h), b = tet_of(m.opp(h));
        if (used[a.v] || used[b.v]) continue;
        used[a.v] = used[b.v] = 1;
        out.push_back(h);
    }
    return out;
}

/// Window [pos, pos + n) of a list of targets, wrapping to the front when the next batch would not fit.
struct Windows {
    std::size_t size, batch, pos = 0;
    std::size_t next() {
        if (pos + batch > size) pos = 0;
        const std::size_t p = pos;
        pos += batch;
        return p;
    }
};

std::uint32_t star_size(const TetMesh& m, Vert v) {
    std::vector<Tet>& s = m.scratch().star_a;
    m.vert_star(v, s);
    return static_cast<std::uint32_t>(s.size());
}

std::uint32_t edge_valence(const TetMesh& m, Vert v) {
    std::vector<Vert>& n = m.scratch().verts;
    m.vert_neighbors(v, n);
    return static_cast<std::uint32_t>(n.size());
}

// ---------------------------------------------------------------------------------------------------

void BM_split_tet(benchmark::State& state) {
    const TetMesh* base = cached_box(state, static_cast<std::uint32_t>(state.range(0)));
    if (!base) return;
    TetMesh m = *base;
    std::vector<Tet> targets;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) targets.push_back(Tet{t});
    shuffle_fixed(targets);
    Windows win{targets.size(), std::min(kBatch, targets.size())};
    std::vector<SplitTetResult> res(win.batch);
    const Eigen::Vector4d bary = Eigen::Vector4d::Constant(0.25);
    double timed = 0;
    std::uint64_t ops = 0, refused = 0;
    for (auto _ : state) {
        const std::size_t p = win.next();
        const auto t0 = Clock::now();
        for (std::size_t i = 0; i < win.batch; ++i) res[i] = split_tet(m, targets[p + i], bary);
        const double dt = since(t0);
        state.SetIterationTime(dt);
        timed += dt;
        ops += win.batch;
        // undo: collapsing the centre onto any corner gives the parent back, under one child's id
        for (std::size_t i = 0; i < win.batch; ++i) {
            if (!res[i].ok() || !remove_vertex(m, res[i].v).ok()) {
                ++refused;
                continue;
            }
            for (const Tet c : res[i].tets)
                if (m.alive(c)) targets[p + i] = c;
        }
    }
    if (!verify_restored(state, m, *base, refused)) return;
    state.SetItemsProcessed(static_cast<std::int64_t>(ops));
    state.counters["ns_per_op"] = 1e9 * timed / static_cast<double>(ops);
    state.counters["mesh_tets"] = base->n_tets();
}

void BM_split_face(benchmark::State& state) {
    const TetMesh* base = cached_box(state, static_cast<std::uint32_t>(state.range(0)));
    if (!base) return;
    TetMesh m = *base;
    const std::vector<HalfFace> targets = independent_faces(m);
    Windows win{targets.size(), std::min(kBatch, targets.size())};
    std::vector<SplitFaceResult> res(win.batch);
    std::vector<Vert> corner(win.batch);
    const Eigen::Vector3d bary = Eigen::Vector3d::Constant(1.0 / 3.0);
    double timed = 0;
    std::uint64_t ops = 0, refused = 0;
    for (auto _ : state) {
        const std::size_t p = win.next();
        for (std::size_t i = 0; i < win.batch; ++i) corner[i] = m.hf_verts(targets[p + i])[0];
        const auto t0 = Clock::now();
        for (std::size_t i = 0; i < win.batch; ++i) res[i] = split_face(m, targets[p + i], bary);
        const double dt = since(t0);
        state.SetIterationTime(dt);
        timed += dt;
        ops += win.batch;
        // undo: v onto face corner 0 gives both parents back under their ids, so the half-face stays valid
        for (std::size_t i = 0; i < win.batch; ++i)
            if (!res[i].ok() || !collapse_edge(m, m.find_edge(res[i].v, corner[i]), res[i].v).ok()) ++refused;
    }
    if (!verify_restored(state, m, *base, refused)) return;
    state.SetItemsProcessed(static_cast<std::int64_t>(ops));
    state.counters["ns_per_op"] = 1e9 * timed / static_cast<double>(ops);
    state.counters["ns_per_tet"] = 1e9 * timed / static_cast<double>(2 * ops);
    state.counters["mesh_tets"] = base->n_tets();
}

/// Interior edges with ring size range(1) (0: any), split at the midpoint.
void BM_split_edge(benchmark::State& state) {
    const TetMesh* base = cached_box(state, static_cast<std::uint32_t>(state.range(0)));
    if (!base) return;
    TetMesh m = *base;
    std::vector<Edge> targets = independent_edges(m, static_cast<std::uint32_t>(state.range(1)));
    if (targets.size() < 16) return fail(state, str("only ", targets.size(), " independent edges of that ring size"));
    Windows win{targets.size(), std::min(kBatch, targets.size())};
    std::vector<SplitEdgeResult> res(win.batch);
    std::vector<Edge> upper(win.batch);
    double timed = 0;
    std::uint64_t ops = 0, ring_tets = 0, refused = 0;
    for (auto _ : state) {
        const std::size_t p = win.next();
        const auto t0 = Clock::now();
        for (std::size_t i = 0; i < win.batch; ++i) {
            res[i] = split_edge(m, targets[p + i], 0.5);
            upper[i] = res[i].upper;  // new_tets is only valid until the next operation
            ring_tets += res[i].new_tets.size();
        }
        const double dt = since(t0);
        state.SetIterationTime(dt);
        timed += dt;
        ops += win.batch;
        // undo: e is now (a, v); v back onto a leaves (a, b) under the id of `upper`
        for (std::size_t i = 0; i < win.batch; ++i) {
            if (!res[i].ok() || !collapse_edge(m, targets[p + i], res[i].v).ok()) {
                ++refused;
                continue;
            }
            targets[p + i] = upper[i];
        }
    }
    if (!verify_restored(state, m, *base, refused)) return;
    state.SetItemsProcessed(static_cast<std::int64_t>(ops));
    state.counters["ns_per_op"] = 1e9 * timed / static_cast<double>(ops);
    state.counters["ns_per_tet"] = 1e9 * timed / static_cast<double>(ring_tets);
    state.counters["k"] = static_cast<double>(ring_tets) / static_cast<double>(ops);
    state.counters["n_edges_used"] = static_cast<double>(targets.size());
}

/// Collapse of vertices inserted on interior edges of ring size range(1) (0: any) back onto the edge's
/// first vertex (the exact inverse of split_edge). The vertices are inserted untimed before each batch.
void BM_collapse_edge(benchmark::State& state) {
    const TetMesh* base = cached_box(state, static_cast<std::uint32_t>(state.range(0)));
    if (!base) return;
    TetMesh m = *base;
    std::vector<Edge> targets = independent_edges(m, static_cast<std::uint32_t>(state.range(1)));
    if (targets.size() < 16) return fail(state, str("only ", targets.size(), " independent edges of that ring size"));
    // valences are those of the split mesh: from = v (k + 2 edges, 2k tets), to = a (as before the split)
    double star_from = 0, star_to = 0, val_to = 0, k_sum = 0;
    for (const Edge e : targets) {
        const Vert a = m.edge_v(e, 0);
        star_to += star_size(m, a);
        val_to += edge_valence(m, a);
        m.edge_ring(e, m.scratch().ring);
        k_sum += static_cast<double>(m.scratch().ring.size());
    }
    star_from = 2 * k_sum;
    const auto n_t = static_cast<double>(targets.size());
    Windows win{targets.size(), std::min(kBatch, targets.size())};
    std::vector<Vert> inserted(win.batch);
    std::vector<Edge> upper(win.batch);
    double timed = 0;
    std::uint64_t ops = 0, refused = 0;
    for (auto _ : state) {
        const std::size_t p = win.next();
        for (std::size_t i = 0; i < win.batch; ++i) {
            const auto r = split_edge(m, targets[p + i], 0.5);
            refused += !r.ok();
            inserted[i] = r.v;
            upper[i] = r.upper;
        }
        const auto t0 = Clock::now();
        for (std::size_t i = 0; i < win.batch; ++i) {
            const auto r = collapse_edge(m, targets[p + i], inserted[i]);
            refused += !r.ok();
        }
        const double dt = since(t0);
        state.SetIterationTime(dt);
        timed += dt;
        ops += win.batch;
        for (std::size_t i = 0; i < win.batch; ++i) targets[p + i] = upper[i];
    }
    if (!verify_restored(state, m, *base, refused)) return;
    state.SetItemsProcessed(static_cast<std::int64_t>(ops));
    state.counters["ns_per_op"] = 1e9 * timed / static_cast<double>(ops);
    state.counters["k"] = k_sum / n_t;
    state.counters["val_from"] = k_sum / n_t + 2;
    state.counters["star_from"] = star_from / n_t;
    state.counters["star_to"] = star_to / n_t;
    state.counters["val_to"] = val_to / n_t;
}

/// remove_vertex of split_tet centres (valence 4, star 4): the de-refinement half of the cycle.
void BM_remove_vertex_split_tet(benchmark::State& state) {
    const TetMesh* base = cached_box(state, static_cast<std::uint32_t>(state.range(0)));
    if (!base) return;
    TetMesh m = *base;
    std::vector<Tet> targets;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) targets.push_back(Tet{t});
    shuffle_fixed(targets);
    Windows win{targets.size(), std::min(kBatch, targets.size())};
    std::vector<SplitTetResult> res(win.batch);
    const Eigen::Vector4d bary = Eigen::Vector4d::Constant(0.25);
    double timed = 0;
    std::uint64_t ops = 0, refused = 0;
    for (auto _ : state) {
        const std::size_t p = win.next();
        for (std::size_t i = 0; i < win.batch; ++i) refused += !(res[i] = split_tet(m, targets[p + i], bary)).ok();
        const auto t0 = Clock::now();
        for (std::size_t i = 0; i < win.batch; ++i) refused += !remove_vertex(m, res[i].v).ok();
        const double dt = since(t0);
        state.SetIterationTime(dt);
        timed += dt;
        ops += win.batch;
        for (std::size_t i = 0; i < win.batch; ++i)
            for (const Tet c : res[i].tets)
                if (m.alive(c)) targets[p + i] = c;
    }
    if (!verify_restored(state, m, *base, refused)) return;
    state.SetItemsProcessed(static_cast<std::int64_t>(ops));
    state.counters["ns_per_op"] = 1e9 * timed / static_cast<double>(ops);
}

// ---------------------------------------------------------------------------------------------------

/// Resident-set figures from /proc/self/status ("VmHWM", "VmRSS") in MiB; 0 when unavailable.
double proc_status_mib(const char* key) {
    std::ifstream f("/proc/self/status");
    std::string line;
    const std::size_t n = std::strlen(key);
    while (std::getline(f, line))
        if (line.compare(0, n, key) == 0 && line.size() > n && line[n] == ':') return std::stod(line.substr(n + 1)) / 1024.0;
    return 0;
}

/// Resets the kernel's peak-RSS mark to the current RSS (Linux >= 4.0); false if not possible, in which
/// case VmHWM stays the process-lifetime peak (the getrusage figure).
bool reset_peak_rss() {
    std::ofstream f("/proc/self/clear_refs");
    f << "5";
    f.flush();
    return static_cast<bool>(f);
}

double rusage_peak_mib() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return static_cast<double>(ru.ru_maxrss) / 1024.0;  // kB on Linux
}

/// Split every tet 1:4 at its barycentre, then remove every inserted vertex again. range(0): TetGen
/// target; range(1) = 1: reserve() the peak sizes first (untimed), so the arrays never grow.
void BM_refine_derefine_cycle(benchmark::State& state) {
    const TetMesh* base = cached_box(state, static_cast<std::uint32_t>(state.range(0)));
    if (!base) return;
    const bool reserve = state.range(1) != 0;
    const std::uint32_t n0 = base->n_tets();
    std::vector<Vert> inserted(n0);
    const Eigen::Vector4d bary = Eigen::Vector4d::Constant(0.25);
    TetMesh m;
    const bool hwm_reset = reset_peak_rss();
    const double rss_before = proc_status_mib("VmRSS");
    double refine_s = 0, derefine_s = 0, peak_bytes = 0, peak_used = 0, peak_tets = 0;
    std::uint64_t refused = 0;
    for (auto _ : state) {
        state.PauseTiming();
        m = TetMesh(*base);  // a fresh store, capacity == size as after loading; frees the previous one
        if (reserve) m.reserve(base->n_verts() + n0, base->n_edges() + 4 * std::size_t{n0}, 4 * std::size_t{n0});
        state.ResumeTiming();
        const auto t0 = Clock::now();
        for (std::uint32_t t = 0; t < n0; ++t) {
            const auto r = split_tet(m, Tet{t}, bary);
            refused += !r.ok();
            inserted[t] = r.v;
        }
        const auto t1 = Clock::now();
        peak_tets = m.n_tets();
        peak_bytes = static_cast<double>(m.memory_bytes());
        peak_used = static_cast<double>(used_bytes(m));
        for (const Vert v : inserted) refused += !remove_vertex(m, v).ok();
        refine_s += std::chrono::duration<double>(t1 - t0).count();
        derefine_s += since(t1);
    }
    const double rss_peak = proc_status_mib("VmHWM");
    if (!verify_restored(state, m, *base, refused)) return;
    const auto it = static_cast<double>(state.iterations());
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * n0);
    state.counters["tets"] = n0;
    state.counters["refine_ms"] = 1e3 * refine_s / it;
    state.counters["derefine_ms"] = 1e3 * derefine_s / it;
    state.counters["ns_per_split"] = 1e9 * refine_s / (it * n0);
    state.counters["ns_per_remove"] = 1e9 * derefine_s / (it * n0);
    state.counters["peak_B_per_tet"] = peak_bytes / peak_tets;  // TetMesh::memory_bytes() (capacity)
    state.counters["peak_used_B_per_tet"] = peak_used / peak_tets;
    state.counters["rss_peak_MiB"] = hwm_reset ? rss_peak : rusage_peak_mib();
    state.counters["rss_peak_minus_start_MiB"] = hwm_reset ? rss_peak - rss_before : 0.0;
}

}  // namespace

BENCHMARK(BM_split_tet)->ArgName("tets")->Arg(kOpMeshTets)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_split_face)->ArgName("tets")->Arg(kOpMeshTets)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_split_edge)
    ->ArgNames({"tets", "ring"})
    ->ArgsProduct({{kOpMeshTets}, {0, 3, 4, 5, 6, 7, 8}})
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_collapse_edge)
    ->ArgNames({"tets", "ring"})
    ->ArgsProduct({{kOpMeshTets}, {0, 3, 4, 5, 6, 7, 8}})
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_remove_vertex_split_tet)->ArgName("tets")->Arg(kOpMeshTets)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_derefine_cycle)
    ->ArgNames({"tets", "reserve"})
    ->ArgsProduct({{10000, 100000}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_refine_derefine_cycle)
    ->ArgNames({"tets", "reserve"})
    ->ArgsProduct({{1000000}, {0, 1}})
    ->Iterations(2)
    ->Unit(benchmark::kMillisecond);
