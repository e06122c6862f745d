/// ops_callgrind: a fixed, deterministic workload of one mesh operation for instruction counting, the
/// stable measure on a shared machine (the timed benchmarks are in bench_mesh.cpp). Same cases as
/// bench_mesh: a TetGen box of ~TETS target tets (default 10^4), reserve()d so no array grows, ROUNDS
/// batches of 1024 operations on independent targets (shuffled, or in id order with `seq`), each batch
/// undone; only OP is counted:
///   valgrind --tool=callgrind --toggle-collect='hexc::split_tet(*' ops_callgrind split_tet
///   callgrind_annotate callgrind.out.PID | grep TOTALS     # then divide by the printed call count
/// With --cache-sim=yes the D1 and LL miss counts per call approximate the lines an operation brings in
/// (valgrind ignores prefetch instructions, so these are demand lines).
/// Usage: ops_callgrind OP [ROUNDS [TETS [seq]]]; OP: split_tet | split_face | split_edge | collapse_edge
/// (the undo of split_edge). Exit 1 if anything was refused or check_topology fails at the end.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "check/check_topology.hpp"
#include "mesh/ops.hpp"
#include "synth/tetgen_shapes.hpp"

namespace {

using namespace hexc;

constexpr std::size_t kBatch = 1024;

template <class T>
void shuffle_fixed(std::vector<T>& v) {
    std::mt19937 rng(20230731u);
    std::shuffle(v.begin(), v.end(), rng);
}

std::vector<Tet> tets(const TetMesh& m, bool seq) {
    std::vector<Tet> out;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) out.push_back(Tet{t});
    if (!seq) shuffle_fixed(out);
    return out;
}

/// Interior faces whose two tets no other pick uses.
std::vector<HalfFace> faces(const TetMesh& m, bool seq) {
    std::vector<HalfFace> order, out;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(Tet{t}, lf);
            if (!m.is_boundary(h) && h < m.opp(h)) order.push_back(h);
        }
    shuffle_fixed(order);
    std::vector<char> used(m.tet_capacity(), 0);
    for (const HalfFace h : order) {
        const Tet a = tet_of(h), b = tet_of(m.opp(h));
        if (used[a.v] || used[b.v]) continue;
        used[a.v] = used[b.v] = 1;
        out.push_back(h);
    }
    if (seq) std::sort(out.begin(), out.end());
    return out;
}

/// Interior edges without a common ring tet.
std::vector<Edge> edges(const TetMesh& m, bool seq) {
    std::vector<Edge> order, out;
    for (std::uint32_t i = 0; i < m.edge_capacity(); ++i) order.push_back(Edge{i});
    shuffle_fixed(order);
    std::vector<char> used(m.tet_capacity(), 0);
    std::vector<RingTet> ring;
    for (const Edge e : order) {
        m.edge_ring(e, ring);
        if (!m.tet_adj[4 * ring.front().t.v + ring.front().ld].valid()) continue;
        if (std::any_of(ring.begin(), ring.end(), [&](const RingTet& r) { return used[r.t.v]; })) continue;
        for (const RingTet& r : ring) used[r.t.v] = 1;
        out.push_back(e);
    }
    if (seq) std::sort(out.begin(), out.end());
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string op = argc > 1 ? argv[1] : "";
    const int rounds = argc > 2 ? std::atoi(argv[2]) : 4;
    const long target = argc > 3 ? std::atol(argv[3]) : 10000;
    const bool seq = argc > 4 && std::strcmp(argv[4], "seq") == 0;
    if ((op != "split_tet" && op != "split_face" && op != "split_edge" && op != "collapse_edge") || rounds < 1 ||
        target < 100 || (argc > 4 && !seq)) {
        std::fprintf(stderr, "usage: ops_callgrind split_tet|split_face|split_edge|collapse_edge [ROUNDS [TETS [seq]]]\n");
        return 2;
    }
    synth::ShapeOptions opt;
    opt.target_tets = static_cast<std::uint32_t>(target);
    TetMesh m = synth::tetgen_shape(opt);
    m.reserve(m.n_verts() + 20000, m.n_edges() + 60000, m.n_tets() + 30000);
    long calls = 0, refused = 0, ring_tets = 0;
    if (op == "split_tet") {
        const std::vector<Tet> tg = tets(m, seq);
        std::vector<SplitTetResult> res(kBatch);
        for (int r = 0; r < rounds; ++r) {
            for (std::size_t i = 0; i < kBatch; ++i, ++calls)
                res[i] = split_tet(m, tg[(r * kBatch + i) % tg.size()], Eigen::Vector4d::Constant(0.25));
            for (std::size_t i = 0; i < kBatch; ++i)
                refused += !res[i].ok() || !collapse_edge(m, m.edge(res[i].tets[1], 0), res[i].v).ok();
        }
    } else if (op == "split_face") {
        const std::vector<HalfFace> tg = faces(m, seq);
        std::vector<SplitFaceResult> res(kBatch);
        std::vector<Vert> corner(kBatch);
        for (int r = 0; r < rounds; ++r) {
            const std::size_t p = (r * kBatch) % (tg.size() - kBatch);
            for (std::size_t i = 0; i < kBatch; ++i) corner[i] = m.hf_verts(tg[p + i])[0];
            for (std::size_t i = 0; i < kBatch; ++i, ++calls)
                res[i] = split_face(m, tg[p + i], Eigen::Vector3d::Constant(1.0 / 3.0));
            for (std::size_t i = 0; i < kBatch; ++i)
                refused += !res[i].ok() || !collapse_edge(m, m.find_edge(res[i].v, corner[i]), res[i].v).ok();
        }
    } else {
        const std::vector<Edge> tg = edges(m, seq);
        std::vector<Edge> upper(kBatch);
        std::vector<Vert> v(kBatch);
        const std::size_t windows = tg.size() / kBatch;
        for (int r = 0; r < rounds; ++r) {
            const std::size_t p = (static_cast<std::size_t>(r) % windows) * kBatch;
            for (std::size_t i = 0; i < kBatch; ++i) {
                const SplitEdgeResult s = split_edge(m, tg[p + i], 0.5);
                refused += !s.ok();
                upper[i] = s.upper;
                v[i] = s.v;
                ring_tets += static_cast<long>(s.new_tets.size());
                calls += op == "split_edge";
            }
            for (std::size_t i = 0; i < kBatch; ++i) {
                refused += !collapse_edge(m, upper[i], v[i]).ok();
                calls += op == "collapse_edge";
            }
        }
    }
    const bool clean = check_topology(m).empty();
    std::printf("%s: %ld calls, %ld refused, ring tets per split_edge %.3f, check_topology %s\n", op.c_str(), calls,
                refused, ring_tets ? static_cast<double>(ring_tets) / (rounds * static_cast<double>(kBatch)) : 0.0,
                clean ? "clean" : "FAILED");
    return refused == 0 && clean ? 0 : 1;
}
