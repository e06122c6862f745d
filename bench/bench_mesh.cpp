/// Benchmarks of the local operations of mesh/ops.hpp on TetGen meshes (synth::tetgen_shape, unit box).
///
/// Single-operation cases (split_tet, split_face, split_edge, collapse_edge, remove_vertex) run batches
/// of kBatch operations per iteration on one prepared mesh and time only the measured half
/// (UseManualTime, clock of bench_clock.hpp: thread CPU time unless --hexc_wall_clock). Each iteration
/// does the batch, then undoes it untimed (split -> collapse back, or collapse -> split again), so the
/// mesh returns to its starting topology, the next batch sees the same sizes, and new elements come
/// from the LIFO free lists: the steady state of a refine/de-refine loop. One untimed warm-up batch
/// first grows the arrays to that steady state.
///
/// Arguments: tets = TetGen target size (the store of ~2.8k tets fits L2, ~12k is ~2.3 MB, ~10^5 is
/// ~18 MB and lives in DRAM on this VM); seq = targets in id order (1) or in a fixed shuffled order (0),
/// i.e. streaming vs random access to the store; ring = ring size of the split/collapsed edges (0: any).
/// Batches take consecutive windows of the target list, so a run walks the whole store.
///
/// Read the "Time" column (per batch of kBatch) or the counters; the "CPU" column of a manual-time case
/// includes the untimed undo. Counters: ns_per_op (measured time / operations), ns_per_tet (per
/// incident tet: the ring tets of split_edge, the two tets of split_face), k (ring size), star_from /
/// star_to / val_from / val_to (collapse: tets around, and edges at, the moved and the kept vertex).
/// Items are operations; the cycle counts input tets.
///
/// BM_decide_<op> (split_tet, split_face, split_edge, collapse_edge): the same cases with only the
/// predicate can_<op> timed (the decide phase's reads, no write), which splits an operation's time into
/// decide and commit.
///
/// Every case checks the mesh once at its end, outside the timing: counts back to the start and
/// check_topology clean, or the case reports an error.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <sys/resource.h>

#include "bench_clock.hpp"
#include "check/check_topology.hpp"
#include "core/str.hpp"
#include "mesh/ops.hpp"
#include "synth/tetgen_shapes.hpp"

namespace {

using namespace hexc;

constexpr std::uint32_t kOpMeshTets = 100000;  ///< TetGen target for the single-operation cases
constexpr std::size_t kBatch = 1024;           ///< operations per iteration

using bench::now_seconds;

double since(double t0) { return now_seconds() - t0; }

/// SkipWithError keeps a const char*; the message must outlive the run.
void fail(benchmark::State& state, std::string msg) {
    static std::vector<std::unique_ptr<std::string>> keep;
    keep.push_back(std::make_unique<std::string>(std::move(msg)));
    state.SkipWithError(keep.back()->c_str());
}

/// The TetGen unit box with about `target` tets, in Hilbert order as synth::tetgen_shape returns it by
/// default (`sorted`), or in TetGen's output order; built and checked once per process (10^6 takes a
/// while). nullptr (and the case skipped) if the mesh is invalid.
const TetMesh* cached_box(benchmark::State& state, std::uint32_t target, bool sorted = true) {
    static std::map<std::pair<std::uint32_t, bool>, std::unique_ptr<TetMesh>> cache;
    auto& slot = cache[{target, sorted}];
    if (!slot) {
        synth::ShapeOptions opt;
        opt.shape = synth::Shape::box;
        opt.target_tets = target;
        opt.spatial_sort = sorted;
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

/// The live tets as sorted vertex quadruples, sorted: equal for two meshes with the same tets whatever
/// their ids.
std::vector<std::array<std::uint32_t, 4>> tet_set(const TetMesh& m) {
    std::vector<std::array<std::uint32_t, 4>> out;
    out.reserve(m.n_tets());
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        if (!m.alive(Tet{t})) continue;
        std::array<std::uint32_t, 4> q;
        for (int i = 0; i < 4; ++i) q[static_cast<std::size_t>(i)] = m.vert(Tet{t}, i).v;
        std::sort(q.begin(), q.end());
        out.push_back(q);
    }
    std::sort(out.begin(), out.end());
    return out;
}

/// Counts restored, the same tets as `ref` (as vertex sets) and check_topology clean; otherwise the case
/// is marked failed.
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
    if (tet_set(m) != tet_set(ref)) {
        fail(state, "counts restored but not the same tets");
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

/// Every live tet, shuffled or in id order (`seq`).
std::vector<Tet> tet_targets(const TetMesh& m, bool seq) {
    std::vector<Tet> out;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
        if (m.alive(Tet{t})) out.push_back(Tet{t});
    if (!seq) shuffle_fixed(out);
    return out;
}

/// Interior edges whose ring has exactly k tets (any size for k == 0), pairwise without a common ring
/// tet, so that splitting a whole batch gives every edge the ring it had alone. Greedy over a shuffled
/// edge order, which spreads the picks over the mesh; returned shuffled, or in id order (`seq`).
std::vector<Edge> independent_edges(const TetMesh& m, std::uint32_t k, bool seq) {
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
    if (seq) std::sort(out.begin(), out.end());
    return out;
}

/// Interior half-faces (one per face) whose two tets are used by no other pick; shuffled or in id order.
std::vector<HalfFace> independent_faces(const TetMesh& m, bool seq) {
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
    if (seq) std::sort(out.begin(), out.end());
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

/// What one batch measured: seconds of its timed half, and incident tets (split_edge, split_face).
struct BatchTime {
    double seconds = 0;
    std::uint64_t tets = 0;
};

struct Totals {
    double seconds = 0;
    std::uint64_t ops = 0, tets = 0;
};

/// Runs batch(first target index) once untimed, then once per iteration. The warm-up batch grows the
/// arrays to their steady-state capacity (which copies the store and faults in fresh pages, ~80 ms for
/// 10^5 tets on this VM); later batches allocate from the free lists only.
template <class F>
Totals run_batches(benchmark::State& state, Windows& win, F&& batch) {
    (void)batch(win.next());
    Totals t;
    for (auto _ : state) {
        const BatchTime b = batch(win.next());
        state.SetIterationTime(b.seconds);
        t.seconds += b.seconds;
        t.ops += win.batch;
        t.tets += b.tets;
    }
    return t;
}

void report(benchmark::State& state, const Totals& t) {
    state.SetItemsProcessed(static_cast<std::int64_t>(t.ops));
    state.counters["ns_per_op"] = 1e9 * t.seconds / static_cast<double>(t.ops);
}

// ---------------------------------------------------------------------------------------------------

// Each split/collapse case also runs as BM_decide_<op> (Decide = true): the same meshes, targets and
// batches, but only the operation's predicate (can_<op>: every read of the decide phase, no write, no
// allocation) is timed; the operation and its undo follow untimed, so every timed batch starts from the
// same store and cache history as the operation's own case. The difference to the operation's case is
// the commit (gathering the rows, allocating, writing children, anchors and neighbours).

/// 1:4 split at the barycentre of every tet in turn; range(1): id order instead of shuffled.
template <bool Decide>
void split_tet_case(benchmark::State& state) {
    const TetMesh* base = cached_box(state, static_cast<std::uint32_t>(state.range(0)));
    if (!base) return;
    TetMesh m = *base;
    const std::vector<Tet> targets = tet_targets(m, state.range(1) != 0);
    Windows win{targets.size(), std::min(kBatch, targets.size())};
    std::vector<SplitTetResult> res(win.batch);
    const Eigen::Vector4d bary = Eigen::Vector4d::Constant(0.25);
    std::uint64_t refused = 0;
    const Totals t = run_batches(state, win, [&](std::size_t p) {
        const double t0 = now_seconds();
        if constexpr (Decide) {
            for (std::size_t i = 0; i < win.batch; ++i) refused += can_split_tet(m, targets[p + i], bary) != Refusal::none;
        } else {
            for (std::size_t i = 0; i < win.batch; ++i) res[i] = split_tet(m, targets[p + i], bary);
        }
        const BatchTime b{since(t0)};
        if constexpr (Decide)
            for (std::size_t i = 0; i < win.batch; ++i) res[i] = split_tet(m, targets[p + i], bary);
        // undo: the centre onto corner 0 gives the parent back under its own id (child 0 survives);
        // child 1 holds that edge as its local edge (0, 1)
        for (std::size_t i = 0; i < win.batch; ++i)
            if (!res[i].ok() || !collapse_edge(m, m.edge(res[i].tets[1], 0), res[i].v).ok()) ++refused;
        return b;
    });
    if (!verify_restored(state, m, *base, refused)) return;
    report(state, t);
    state.counters["mesh_tets"] = base->n_tets();
}

/// 1:3 split of interior faces at their centroid (two tets become six); range(1): id order.
template <bool Decide>
void split_face_case(benchmark::State& state) {
    const TetMesh* base = cached_box(state, static_cast<std::uint32_t>(state.range(0)));
    if (!base) return;
    TetMesh m = *base;
    const std::vector<HalfFace> targets = independent_faces(m, state.range(1) != 0);
    Windows win{targets.size(), std::min(kBatch, targets.size())};
    std::vector<SplitFaceResult> res(win.batch);
    std::vector<Vert> corner(win.batch);
    const Eigen::Vector3d bary = Eigen::Vector3d::Constant(1.0 / 3.0);
    std::uint64_t refused = 0;
    const Totals t = run_batches(state, win, [&](std::size_t p) {
        for (std::size_t i = 0; i < win.batch; ++i) corner[i] = m.hf_verts(targets[p + i])[0];
        const double t0 = now_seconds();
        if constexpr (Decide) {
            for (std::size_t i = 0; i < win.batch; ++i) refused += can_split_face(m, targets[p + i], bary) != Refusal::none;
        } else {
            for (std::size_t i = 0; i < win.batch; ++i) res[i] = split_face(m, targets[p + i], bary);
        }
        const BatchTime b{since(t0), 2 * win.batch};
        if constexpr (Decide)
            for (std::size_t i = 0; i < win.batch; ++i) res[i] = split_face(m, targets[p + i], bary);
        // undo: v onto face corner 0 gives both parents back under their ids, so the half-face stays valid
        for (std::size_t i = 0; i < win.batch; ++i)
            if (!res[i].ok() || !collapse_edge(m, m.find_edge(res[i].v, corner[i]), res[i].v).ok()) ++refused;
        return b;
    });
    if (!verify_restored(state, m, *base, refused)) return;
    report(state, t);
    state.counters["ns_per_tet"] = 1e9 * t.seconds / static_cast<double>(t.tets);
    state.counters["mesh_tets"] = base->n_tets();
}

/// Interior edges with ring size range(1) (0: any), split at the midpoint; range(2): id order.
template <bool Decide>
void split_edge_case(benchmark::State& state) {
    const TetMesh* base = cached_box(state, static_cast<std::uint32_t>(state.range(0)));
    if (!base) return;
    TetMesh m = *base;
    const std::vector<Edge> targets =
        independent_edges(m, static_cast<std::uint32_t>(state.range(1)), state.range(2) != 0);
    if (targets.size() < 16) return fail(state, str("only ", targets.size(), " independent edges of that ring size"));
    Windows win{targets.size(), std::min(kBatch, targets.size())};
    std::vector<SplitEdgeResult> res(win.batch);
    std::vector<Edge> upper(win.batch);
    std::uint64_t refused = 0;
    const Totals t = run_batches(state, win, [&](std::size_t p) {
        std::uint64_t ring_tets = 0;
        const double t0 = now_seconds();
        if constexpr (Decide) {
            for (std::size_t i = 0; i < win.batch; ++i) {
                refused += can_split_edge(m, targets[p + i], 0.5) != Refusal::none;
                ring_tets += m.scratch().ring.size();  // the predicate's ring
            }
        }
        const double t1 = now_seconds();
        for (std::size_t i = 0; i < win.batch; ++i) {
            res[i] = split_edge(m, targets[p + i], 0.5);
            upper[i] = res[i].upper;
            if constexpr (!Decide) ring_tets += res[i].new_tets.size();  // only valid until the next operation
        }
        const BatchTime b{Decide ? t1 - t0 : since(t1), ring_tets};
        // undo: v onto b along `upper` frees the children containing b; the ring tets and e (now (a, b)
        // again) keep their ids
        for (std::size_t i = 0; i < win.batch; ++i)
            if (!res[i].ok() || !collapse_edge(m, upper[i], res[i].v).ok()) ++refused;
        return b;
    });
    if (!verify_restored(state, m, *base, refused)) return;
    report(state, t);
    state.counters["ns_per_tet"] = 1e9 * t.seconds / static_cast<double>(t.tets);
    state.counters["k"] = static_cast<double>(t.tets) / static_cast<double>(t.ops);
    state.counters["n_edges_used"] = static_cast<double>(targets.size());
}

/// Collapse of vertices inserted on interior edges (a, b) of ring size range(1) (0: any) onto b, the
/// exact inverse of split_edge; range(2): id order. The vertices are inserted untimed before each batch.
template <bool Decide>
void collapse_edge_case(benchmark::State& state) {
    const TetMesh* base = cached_box(state, static_cast<std::uint32_t>(state.range(0)));
    if (!base) return;
    TetMesh m = *base;
    const std::vector<Edge> targets =
        independent_edges(m, static_cast<std::uint32_t>(state.range(1)), state.range(2) != 0);
    if (targets.size() < 16) return fail(state, str("only ", targets.size(), " independent edges of that ring size"));
    // valences in the split mesh: from = v (k + 2 edges, 2k tets), to = b (as before the split)
    double star_to = 0, val_to = 0, k_sum = 0;
    for (const Edge e : targets) {
        const Vert b = m.edge_v(e, 1);
        star_to += star_size(m, b);
        val_to += edge_valence(m, b);
        m.edge_ring(e, m.scratch().ring);
        k_sum += static_cast<double>(m.scratch().ring.size());
    }
    const auto n_t = static_cast<double>(targets.size());
    Windows win{targets.size(), std::min(kBatch, targets.size())};
    std::vector<Vert> inserted(win.batch);
    std::vector<Edge> upper(win.batch);
    std::uint64_t refused = 0;
    const Totals t = run_batches(state, win, [&](std::size_t p) {
        for (std::size_t i = 0; i < win.batch; ++i) {
            const auto r = split_edge(m, targets[p + i], 0.5);
            refused += !r.ok();
            inserted[i] = r.v;
            upper[i] = r.upper;
        }
        const double t0 = now_seconds();
        if constexpr (Decide)
            for (std::size_t i = 0; i < win.batch; ++i) refused += can_collapse_edge(m, upper[i], inserted[i]) != Refusal::none;
        const double t1 = now_seconds();
        for (std::size_t i = 0; i < win.batch; ++i) refused += !collapse_edge(m, upper[i], inserted[i]).ok();
        return BatchTime{Decide ? t1 - t0 : since(t1)};
    });
    if (!verify_restored(state, m, *base, refused)) return;
    report(state, t);
    state.counters["k"] = k_sum / n_t;
    state.counters["val_from"] = k_sum / n_t + 2;
    state.counters["star_from"] = 2 * k_sum / n_t;
    state.counters["star_to"] = star_to / n_t;
    state.counters["val_to"] = val_to / n_t;
}

void BM_split_tet(benchmark::State& state) { split_tet_case<false>(state); }
void BM_decide_split_tet(benchmark::State& state) { split_tet_case<true>(state); }
void BM_split_face(benchmark::State& state) { split_face_case<false>(state); }
void BM_decide_split_face(benchmark::State& state) { split_face_case<true>(state); }
void BM_split_edge(benchmark::State& state) { split_edge_case<false>(state); }
void BM_decide_split_edge(benchmark::State& state) { split_edge_case<true>(state); }
void BM_collapse_edge(benchmark::State& state) { collapse_edge_case<false>(state); }
void BM_decide_collapse_edge(benchmark::State& state) { collapse_edge_case<true>(state); }

/// remove_vertex of split_tet centres (valence 4, star 4), the de-refinement step of the cycle but with
/// the neighbours unsplit; range(1): id order. NB: the surviving child is not the parent's id, so the
/// targets drift from id order as batches repeat.
void BM_remove_vertex_split_tet(benchmark::State& state) {
    const TetMesh* base = cached_box(state, static_cast<std::uint32_t>(state.range(0)));
    if (!base) return;
    TetMesh m = *base;
    std::vector<Tet> targets = tet_targets(m, state.range(1) != 0);
    Windows win{targets.size(), std::min(kBatch, targets.size())};
    std::vector<SplitTetResult> res(win.batch);
    const Eigen::Vector4d bary = Eigen::Vector4d::Constant(0.25);
    std::uint64_t refused = 0;
    const Totals t = run_batches(state, win, [&](std::size_t p) {
        for (std::size_t i = 0; i < win.batch; ++i) refused += !(res[i] = split_tet(m, targets[p + i], bary)).ok();
        const double t0 = now_seconds();
        for (std::size_t i = 0; i < win.batch; ++i) refused += !remove_vertex(m, res[i].v).ok();
        const BatchTime b{since(t0)};
        for (std::size_t i = 0; i < win.batch; ++i)
            for (const Tet c : res[i].tets)
                if (m.alive(c)) targets[p + i] = c;
        return b;
    });
    if (!verify_restored(state, m, *base, refused)) return;
    report(state, t);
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
/// target; range(1) = 1: reserve() the peak sizes first (untimed), so the arrays never grow;
/// range(2) = 1: the mesh in Hilbert order as tetgen_shape returns it (mesh/spatial_sort.hpp); 0: TetGen's order.
void BM_refine_derefine_cycle(benchmark::State& state) {
    const TetMesh* base = cached_box(state, static_cast<std::uint32_t>(state.range(0)), state.range(2) != 0);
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
        const double t0 = now_seconds();
        for (std::uint32_t t = 0; t < n0; ++t) {
            const auto r = split_tet(m, Tet{t}, bary);
            refused += !r.ok();
            inserted[t] = r.v;
        }
        const double t1 = now_seconds();
        peak_tets = m.n_tets();
        peak_bytes = static_cast<double>(m.memory_bytes());
        peak_used = static_cast<double>(used_bytes(m));
        for (const Vert v : inserted) refused += !remove_vertex(m, v).ok();
        refine_s += t1 - t0;
        derefine_s += since(t1);
        // capacities never shrink: anything the de-refinement grew (navigation stamps) counts at the peak
        peak_bytes = std::max(peak_bytes, static_cast<double>(m.memory_bytes()));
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
    state.counters["peak_B_per_tet"] = peak_bytes / peak_tets;  // max TetMesh::memory_bytes() / tets at the peak
    state.counters["peak_used_B_per_tet"] = peak_used / peak_tets;
    state.counters["rss_peak_MiB"] = hwm_reset ? rss_peak : rusage_peak_mib();
    state.counters["rss_peak_minus_start_MiB"] = hwm_reset ? rss_peak - rss_before : 0.0;
}

}  // namespace

// Sizes: ~2.8k tets (store ~0.5 MB, fits L2), ~12k (~2.3 MB) and ~10^5 (~18 MB, DRAM on this VM).
constexpr std::int64_t k3 = 2000, k4 = 10000, k5 = kOpMeshTets;

/// Arguments of the single-operation cases: (tets, seq) for tet and face targets, (tets, ring 0, seq) for
/// edge targets; the operations' own edge cases add the ring sizes 3..8 at 99k.
void tet_targets_args(benchmark::internal::Benchmark* b) {
    b->ArgNames({"tets", "seq"})->ArgsProduct({{k3, k4, k5}, {0, 1}})->UseManualTime()->Unit(benchmark::kMicrosecond);
}
void edge_targets_args(benchmark::internal::Benchmark* b) {
    b->ArgNames({"tets", "ring", "seq"})
        ->ArgsProduct({{k3, k4, k5}, {0}, {0, 1}})
        ->UseManualTime()
        ->Unit(benchmark::kMicrosecond);
}
void edge_targets_ring_args(benchmark::internal::Benchmark* b) {
    edge_targets_args(b);
    b->ArgsProduct({{k5}, {3, 4, 5, 6, 7, 8}, {0}});
}

BENCHMARK(BM_split_tet)->Apply(tet_targets_args);
BENCHMARK(BM_split_face)->Apply(tet_targets_args);
BENCHMARK(BM_split_edge)->Apply(edge_targets_ring_args);
BENCHMARK(BM_collapse_edge)->Apply(edge_targets_ring_args);
BENCHMARK(BM_decide_split_tet)->Apply(tet_targets_args);
BENCHMARK(BM_decide_split_face)->Apply(tet_targets_args);
BENCHMARK(BM_decide_split_edge)->Apply(edge_targets_args);
BENCHMARK(BM_decide_collapse_edge)->Apply(edge_targets_args);
BENCHMARK(BM_remove_vertex_split_tet)
    ->ArgNames({"tets", "seq"})
    ->ArgsProduct({{k3, k4, k5}, {0, 1}})
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_refine_derefine_cycle)
    ->ArgNames({"tets", "reserve", "sorted"})
    ->ArgsProduct({{10000, 100000}, {0, 1}, {0}})
    ->ArgsProduct({{10000, 100000}, {1}, {1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_refine_derefine_cycle)
    ->ArgNames({"tets", "reserve", "sorted"})
    ->Args({1000000, 0, 0})
    ->Args({1000000, 1, 0})
    ->Args({1000000, 1, 1})
    ->Iterations(2)
    ->Unit(benchmark::kMillisecond);
