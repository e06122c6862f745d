/// fuzz_shift: the libFuzzer entry for the shift operators and, without HEXC_LIBFUZZER, its seeded driver:
///
///   fuzz_shift --seed S --cases N [--max-blocks B] [--max-tets T] [--ops K]
///
/// One case decodes generator parameters, generates a T-mesh (engine/synth/tmesh_gen), then applies K
/// random main operators — a quarter patch_shift of a random patch (7 in 8 drawn among the interior
/// ones) across a random tet on a random side of one of its faces (boundary and feature patches must be
/// refused), half arc_patch_shift of a random arc across a random face around a random one of its edges
/// (one time in three across a face spanned by two consecutive arc edges, when the arc bends over one),
/// a quarter node_arc_patch_shift of a random node along the end edge of a random one of its arcs;
/// a refusal must leave the mesh as it was, a refused refinement split fails the case — with
/// check_topology and check_embedding after every one, and de-refinement of the refinement vertices
/// every 16 operators and at the end. The mesh must stay bounded: at the end at most twice the start
/// tets. Ends with "<passed> passed, <failed> failed" (cases); a failure prints the case's seed and
/// parameters, the operator and the first violation, and exits 1.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "byte_source.hpp"
#include "driver_args.hpp"
#include "check/check_embedding.hpp"
#include "check/check_topology.hpp"
#include "core/str.hpp"
#include "shift/shift.hpp"
#include "shift/wheel.hpp"
#include "synth/tmesh_gen.hpp"

namespace {

using namespace hexc;
using hexc::fuzz::ByteSource;

struct Options {
    std::uint32_t max_blocks = 30, max_tets = 3000, ops = 300;
};

struct Stats {
    std::uint64_t cases = 0, applied = 0, refused = 0, arc_ops = 0, node_ops = 0;
    std::uint64_t two_edge_ops = 0;  ///< arc_patch_shifts across a face with two arc edges
    ShiftStats shift;
    double worst_growth = 0;  ///< max over cases of (peak tets / start tets)
    std::string model, message;
};

std::string first_problem(const Model& md) {
    auto v = check_topology(md.mesh);
    if (v.empty()) v = check_embedding(md.mesh, md.emb);
    return v.empty() ? std::string() : first_violation(v);
}

/// How many edges of face f are on arc a.
int arc_edges_on(const TetMesh& m, const Embedding& emb, HalfFace f, Arc a) {
    int n = 0;
    for (const auto k : local::face_edge[lf_of(f)]) n += emb.arc_of(m.edge(tet_of(f), k)) == a;
    return n;
}

bool fail(Stats& st, std::string msg) {
    st.message = std::move(msg);
    return false;
}

bool run_case(ByteSource& in, const Options& opt, Stats& st) {
    synth::TMeshOptions g;
    g.domain = static_cast<synth::Domain>(in.below(4));
    const std::uint32_t min_blocks = g.domain == synth::Domain::frame ? 8 : 5;
    g.blocks = min_blocks + in.below(std::max<std::uint32_t>(1, opt.max_blocks - min_blocks + 1));
    g.target_tets = 1000 + in.below(std::max<std::uint32_t>(1, opt.max_tets - 999));
    g.features = in.u8() & 1u;
    g.seed = in.u32();
    st.model = str("domain ", synth::to_string(g.domain), ", blocks ", g.blocks, ", tets ", g.target_tets, ", seed ",
                   g.seed, g.features ? ", features" : "");
    auto gen = synth::generate_tmesh(g);
    Model& md = *gen.model;
    TetMesh& m = md.mesh;
    const Complex& cx = md.cx;
    const std::uint32_t t0 = m.n_tets();
    std::uint32_t peak = t0;
    // the vertices alive at the start: every other vertex alive at the end is a refinement vertex
    DirtyVerts dirty;
    std::vector<HalfFace> faces;
    std::vector<Patch> interior;
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        if (!cx.is_boundary(Patch{p})) interior.push_back(Patch{p});
    ++st.cases;
    std::vector<Edge> arc_edges;
    std::vector<Vert> arc_verts;
    std::vector<HalfFace> bends;
    shift_detail::Wheel wheel;
    for (std::uint32_t i = 0; i < opt.ops; ++i) {
        const std::uint32_t tets_before = m.n_tets();
        const std::uint32_t kind = in.below(4);
        if (kind == 3) {
            // NODEARCPATCHSHIFT: a random node along the end edge of a random one of its arcs
            const Node n{in.below(cx.n_nodes())};
            const auto& out = cx.node_halfarcs[n.v];
            if (out.empty()) return fail(st, str("op #", i, ": node ", n.v, " has no arcs"));
            const HalfArc h = out[in.below(static_cast<std::uint32_t>(out.size()))];
            const Edge e = h.reversed() ? md.emb.arc_last(h.arc()) : md.emb.arc_first(h.arc());
            const NodeArcPatchShiftResult r = node_arc_patch_shift(m, md.emb, n, e, st.shift, dirty);
            const std::string what = str("op #", i, " node_arc_patch_shift(node ", n.v, ", edge ", e.v, ")");
            if (r.why == ShiftRefusal::refinement_failed) return fail(st, str(what, ": could not complete: ", r.stage));
            if (!r.ok()) {
                ++st.refused;
                if (m.n_tets() != tets_before) return fail(st, str(what, ": refused but changed the mesh"));
                continue;
            }
            ++st.applied, ++st.node_ops;
            if (const std::string v = first_problem(md); !v.empty()) return fail(st, str(what, ": ", v));
        } else if (kind >= 1) {
            // ARCPATCHSHIFT: a random arc across a random face around a random one of its edges
            const Arc a{in.below(cx.n_arcs())};
            if (!md.emb.arc_path(m, a, arc_edges, arc_verts) || arc_edges.empty())
                return fail(st, str("op #", i, ": arc ", a.v, " has no path"));
            // one time in three a face spanned by two consecutive arc edges (the arc passes over its
            // middle vertex) when the arc has one, else a random face around a random arc edge
            HalfFace f;
            if (in.below(3) == 0) {
                bends.clear();
                for (std::size_t k = 1; k + 1 < arc_verts.size(); ++k) {
                    const Edge g = m.find_edge(arc_verts[k - 1], arc_verts[k]);
                    if (!m.find_edge(arc_verts[k - 1], arc_verts[k + 1]).valid()) continue;
                    wheel.load(m, g);
                    if (const int j = wheel.find(m, arc_verts[k + 1]); j >= 0) bends.push_back(wheel.any(j));
                }
                if (!bends.empty()) f = bends[in.below(static_cast<std::uint32_t>(bends.size()))];
            }
            if (!f.valid()) {
                wheel.load(m, arc_edges[in.below(static_cast<std::uint32_t>(arc_edges.size()))]);
                f = wheel.any(static_cast<int>(in.below(static_cast<std::uint32_t>(wheel.n_faces()))));
            }
            const bool two = arc_edges_on(m, md.emb, f, a) == 2;
            const ArcPatchShiftResult r = arc_patch_shift(m, md.emb, a, f, st.shift, dirty);
            const std::string what = str("op #", i, " arc_patch_shift(arc ", a.v, ", half-face ", f.v,
                                         two ? ", two arc edges)" : ")");
            if (r.why == ShiftRefusal::refinement_failed)
                return fail(st, str(what, ": could not complete: ", r.stage ? r.stage : "a refinement split was refused"));
            if (!r.ok()) {
                ++st.refused;
                if (m.n_tets() != tets_before) return fail(st, str(what, ": refused but changed the mesh"));
                continue;
            }
            ++st.applied, ++st.arc_ops;
            st.two_edge_ops += two;
            if (const std::string v = first_problem(md); !v.empty()) return fail(st, str(what, ": ", v));
        } else {
            // mostly interior patches (the shiftable ones); sometimes any, to exercise the refusals
            const Patch p = !interior.empty() && in.below(8) != 0
                                ? interior[in.below(static_cast<std::uint32_t>(interior.size()))]
                                : Patch{in.below(cx.n_patches())};
            md.emb.patch_halffaces(m, p, faces);
            if (faces.empty()) return fail(st, str("patch ", p.v, " has no faces"));
            const HalfFace h = faces[in.below(static_cast<std::uint32_t>(faces.size()))];
            const HalfFace o = m.opp(h);
            const Tet c = (in.u8() & 1u) && o.valid() ? tet_of(o) : tet_of(h);
            const PatchShiftResult r = patch_shift(m, md.emb, p, c, st.shift, dirty);
            const std::string what = str("op #", i, " patch_shift(patch ", p.v, ", tet ", c.v, ")");
            const bool must_refuse = cx.is_boundary(p) || (cx.patch_flags[p.v] & flag_feature);
            if (must_refuse != !r.ok())
                return fail(st, str(what, ": ", must_refuse ? "applied to a boundary or feature patch" : "refused: ",
                                    to_string(r.why)));
            if (!r.ok()) {
                ++st.refused;
                if (m.n_tets() != tets_before) return fail(st, str(what, ": refused but changed the mesh"));
                continue;
            }
            ++st.applied;
            if (const std::string v = first_problem(md); !v.empty()) return fail(st, str(what, ": ", v));
        }
        peak = std::max(peak, m.n_tets());
        if (i % 16 == 15) {
            derefine(m, dirty, st.shift);
            if (const std::string v = first_problem(md); !v.empty()) return fail(st, str("derefine after op #", i, ": ", v));
        }
    }
    derefine(m, dirty, st.shift);
    if (const std::string v = first_problem(md); !v.empty()) return fail(st, str("final derefine: ", v));
    // then the run's cleanup, as the collapse stage ends: the dirty list retires a vertex still needed
    // after two calls, so the walk's incremental passes never see it again
    const std::uint32_t before_final = m.n_tets();
    derefine_all(m, dirty, st.shift, 4);
    if (const std::string v = first_problem(md); !v.empty()) return fail(st, str("final derefine_all: ", v));
    st.worst_growth = std::max(st.worst_growth, double(peak) / t0);
    if (m.n_tets() > 2 * t0)
        return fail(st, str("the mesh grew from ", t0, " to ", m.n_tets(), " tets (", before_final,
                            " before the final pass over every refinement vertex)"));
    return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    ByteSource in(std::span<const std::uint8_t>(data, size));
    Stats st;
    Options opt;
    opt.max_blocks = 12;
    opt.max_tets = 1500;
    opt.ops = 60;
    if (!run_case(in, opt, st)) {
        std::fprintf(stderr, "fuzz_shift: %s: %s\n", st.model.c_str(), st.message.c_str());
        std::abort();
    }
    return 0;
}

#ifndef HEXC_LIBFUZZER

#include <algorithm>
#include <chrono>
#include <iostream>
#include <stdexcept>
#include <string_view>

int main(int argc, char** argv) {
    std::uint64_t seed = 1, cases = 4;
    Options opt;
    const int bad = hexc::fuzz::parse_driver_args(
        argc, argv, "fuzz_shift", "fuzz_shift --seed S --cases N [--max-blocks B] [--max-tets T] [--ops K]",
        [](std::string_view) { return false; },
        [&](std::string_view k, unsigned long long v) {
            if (k == "--seed") seed = v;
            else if (k == "--cases") cases = v;
            else if (k == "--max-blocks") opt.max_blocks = static_cast<std::uint32_t>(std::max(8ull, v));
            else if (k == "--max-tets") opt.max_tets = static_cast<std::uint32_t>(std::max(1000ull, v));
            else if (k == "--ops") opt.ops = static_cast<std::uint32_t>(v);
            else return false;
            return true;
        });
    if (bad) return bad;
    std::cout << "fuzz_shift: seed " << seed << ", " << cases << " cases (blocks <= " << opt.max_blocks
              << ", tets <= " << opt.max_tets << ", " << opt.ops << " operators each)" << std::endl;
    ByteSource in(seed);
    Stats st;
    const auto t0 = std::chrono::steady_clock::now();
    std::uint64_t passed = 0;
    for (std::uint64_t c = 0; c < cases; ++c) {
        bool ok = false;
        try {
            ok = run_case(in, opt, st);
        } catch (const std::exception& e) {
            st.message = std::string("exception: ") + e.what();
        }
        if (!ok) {
            std::cout << "FAILED: seed " << seed << " case " << c << " (" << st.model << "): " << st.message << "\n"
                      << passed << " passed, 1 failed" << std::endl;
            return 1;
        }
        ++passed;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "  " << st.applied - st.arc_ops - st.node_ops << " patch_shifts, " << st.arc_ops << " arc_patch_shifts (" << st.two_edge_ops << " across two arc edges) and "
              << st.node_ops << " node_arc_patch_shifts applied ("
              << st.shift.patch_shifts << " tet toggles; splits: " << st.shift.tet_splits << " tet, " << st.shift.face_splits
              << " face), " << st.refused << " refused (preconditions); de-refinement: " << st.shift.collapses
              << " collapses; worst peak growth " << st.worst_growth << "x; both checkers after every operator; " << s
              << " s\n"
              << passed << " passed, 0 failed" << std::endl;
    return 0;
}

#endif
