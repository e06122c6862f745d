/// fuzz_collapse: the libFuzzer entry for the collapsing strategy and, without HEXC_LIBFUZZER, its seeded
/// driver:
///
///   fuzz_collapse --seed S --cases N [--max-blocks B] [--max-tets T] [--only K] [--trace] [--dry-run]
///                 [--relax] [--mixed-merges]
///
/// --mixed-merges: each case's node merges (3 in 4) and patch merges (1 in 2) on or off, drawn from bits of
/// its generator seed (so the cases themselves stay those of the seed); default: both on, the collapse's
/// defaults (the libFuzzer entry always mixes);
/// --relax runs the geometry pass after the collapses (collapse/relax.hpp; checks after every shift too,
/// and a rollback of the pass counts as a failure);
/// --only K decodes cases 0..N-1 as usual but runs only case K (to replay one failure quickly);
/// --trace prints the operator counts, the live tets and the splits after every operator, and at a stop
/// every 2-cycle of zero arcs left with its patches and blocks (stderr).
///
/// One case decodes generator parameters — domain, block count, target tets, conforming (3 in 4) or
/// kd-split T-mesh, features (1 in 8), the zero probability of the random valid quantization (0.2..0.6),
/// the order (smallest, random or coordinated) and its seed — generates the model (engine/synth/tmesh_gen), and runs
/// collapse::collapse_zeros with check_embedding + check_tmesh after every operator. Outcomes:
///   passed    every zero element collapsed; the compacted complex is a zero-free T-mesh, the embedding
///             valid, and the hex count (the quantization's volume) unchanged;
///   stopped   the strategy stopped at an element no operator applies to and named it: a lock (both
///             sides of a zero element fixed, as in the reference), a pinch, a 2-cycle of zero arcs
///             bounding no patch that the bisection along it refuses (collapse/block_bisect.hpp:
///             bisect_block_at_cycle), a bisection that is not executable, or a block bisection whose new
///             patch could not be embedded (counted apart); reported, not a failure;
///   failed    anything else: a violated invariant, an operator that could not complete (a block
///             bisection whose embedding failed included), an exception.
/// A failure prints the case's seed and parameters and the error, writes the input and the last state as
/// .vtu files (fuzz_collapse_<seed>_<case>_{input,state}.vtu), and exits 1. Ends with
/// "<passed> passed, <stopped> stopped, <failed> failed".
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "byte_source.hpp"
#include "driver_args.hpp"
#include "collapse/block_bisect.hpp"
#include "collapse/collapse.hpp"
#include "core/str.hpp"
#include "io/vtu_complex.hpp"
#include "quantize/block_geometry.hpp"
#include "quantize/check_quantization.hpp"
#include "synth/tmesh_gen.hpp"

namespace {

using namespace hexc;
using hexc::fuzz::ByteSource;

struct Options {
    std::uint32_t max_blocks = 40, max_tets = 3000;
    std::uint64_t only = ~std::uint64_t{0};  ///< run only this case (all: ~0)
    bool dry_run = false, trace = false, relax = false, mixed_merges = false;
};

struct Case {
    synth::TMeshOptions gen;
    double zeros = 0.4;
    std::uint64_t qseed = 1;
    collapse::CollapseOptions col;
    [[nodiscard]] std::string describe() const {
        return str("domain ", synth::to_string(gen.domain), ", blocks ", gen.blocks, ", tets ", gen.target_tets, ", seed ",
                   gen.seed, gen.conforming ? ", conforming" : ", T-mesh", gen.features ? ", features" : "", ", zeros ",
                   zeros, ", quantization seed ", qseed, ", order ", collapse::to_string(col.order), " (seed ", col.seed, ")",
                   col.node_merge ? "" : ", no node merges", col.patch_merge ? "" : ", no patch merges");
    }
};

Case decode(ByteSource& in, const Options& opt) {
    Case c;
    c.gen.domain = static_cast<synth::Domain>(in.below(4));
    const std::uint32_t min_blocks = c.gen.domain == synth::Domain::frame ? 8 : 5;
    c.gen.blocks = min_blocks + in.below(std::max<std::uint32_t>(1, opt.max_blocks - min_blocks + 1));
    c.gen.target_tets = 800 + in.below(std::max<std::uint32_t>(1, opt.max_tets - 799));
    c.gen.conforming = in.below(4) != 0;
    c.gen.features = in.below(8) == 0;
    c.gen.seed = in.u32();
    c.zeros = 0.2 + 0.4 * in.below(101) / 100.0;
    c.qseed = in.u32();
    c.col.order = static_cast<collapse::Order>(in.below(3));
    c.col.seed = in.u32();
    c.col.check = collapse::CheckMode::every;
    if (opt.mixed_merges) {  // bits of the generator seed: the byte stream, hence later cases, stay as they are
        c.col.node_merge = ((c.gen.seed >> 7) & 3u) != 0;
        c.col.patch_merge = ((c.gen.seed >> 11) & 1u) != 0;
    }
    return c;
}

enum class Outcome { passed, stopped, failed };

struct Stats {
    std::uint64_t passed = 0, stopped = 0, arc = 0, patch = 0, block = 0, pbis = 0, bbis = 0, cbis = 0, embed_stops = 0, checks = 0, tets0 = 0, tets1 = 0;
    std::uint64_t relax_arc = 0, relax_patch = 0;
    ShiftStats shift;
    std::string message;
};

/// Whether a stop names a missing operator or a lock rather than a defect.
/// A block bisection whose new patch could not be embedded (engine/collapse/block_bisect.hpp: the
/// collar and the PATCHSHIFT sweep both failed; complex and embedding stay valid) is a known limitation:
/// a stop, counted on its own line.
bool bisection_embedding_stop(const std::string& e) {
    return e.find("block bisection of") != std::string::npos &&
           (e.find("could not be pulled off") != std::string::npos || e.find("refining a stuck tet") != std::string::npos);
}

bool expected_stop(const std::string& e) {
    if (bisection_embedding_stop(e)) return true;
    return e.find("not implemented yet") != std::string::npos ||
           e.find("cannot collapse") != std::string::npos || e.find("cannot be bisected") != std::string::npos;
}


/// --trace, at a stop: every pair of live arcs joining the same two nodes with a zero arc among them
/// (a 2-cycle), their patches and the blocks they share (chart positions, frame places, and why the
/// bisection along the cycle refuses).
void print_two_cycles(const Complex& cx) {
    for (std::uint32_t i = 0; i < cx.n_arcs(); ++i) {
        if (!cx.alive(Arc{i}) || cx.arc_length[i] != 0) continue;
        const Node A = cx.arc_node[i][0], B = cx.arc_node[i][1];
        for (const HalfArc g : cx.node_halfarcs[A.v]) {
            const Arc j = g.arc();
            if (j.v == i || cx.halfarc_to(g) != B) continue;
            std::fprintf(stderr, "2-cycle: arcs %u (len %d, flags %u) and %u (len %d, flags %u), nodes %u (flags %u) %u (flags %u)\n", i,
                         cx.arc_length[i], unsigned(cx.arc_flags[i]), j.v, cx.arc_length[j.v], unsigned(cx.arc_flags[j.v]), A.v,
                         unsigned(cx.node_flags[A.v]), B.v, unsigned(cx.node_flags[B.v]));
            for (const Arc a : {Arc{i}, j})
                for (const Patch p : cx.arc_patches[a.v]) {
                    std::fprintf(stderr, "  arc %u on patch %u: %zu arcs, sides", a.v, p.v, cx.patch_arcs[p.v].size());
                    for (int k = 0; k < 4; ++k) std::fprintf(stderr, " %zu/%lld", cx.patch_side_size(p, k), (long long)cx.patch_side_length(p, k));
                    std::fprintf(stderr, ", blocks %d %d, flags %u\n", cx.patch_block[p.v][0].valid() ? int(cx.patch_block[p.v][0].v) : -1,
                                 cx.patch_block[p.v][1].valid() ? int(cx.patch_block[p.v][1].v) : -1, unsigned(cx.patch_flags[p.v]));
                }
            for (std::uint32_t bi = 0; bi < cx.n_blocks(); ++bi) {
                const Block b{bi};
                if (!cx.alive(b)) continue;
                bool has[2] = {false, false};
                for (const HalfPatch hp : cx.block_patches[bi])
                    for (const HalfArc h : cx.patch_arcs[hp.patch().v]) {
                        has[0] = has[0] || h.arc().v == i;
                        has[1] = has[1] || h.arc() == j;
                    }
                if (!has[0] && !has[1]) continue;
                const BlockFrame& f = cx.block_frame[bi];
                std::fprintf(stderr, "  block %u (%zu halfpatches, flags %u) has arc %u: %d, arc %u: %d; edge runs", bi,
                             cx.block_patches[bi].size(), unsigned(cx.block_flags[bi]), i, int(has[0]), j.v, int(has[1]));
                for (int ax = 0; ax < 3; ++ax) {
                    long long s = 0;
                    for (const HalfArc h : f.edge_arcs[4 * ax]) s += cx.arc_length[h.arc().v];
                    std::fprintf(stderr, " %lld", s);
                }
                for (const Arc a : {Arc{i}, j}) {
                    for (int e = 0; e < 12; ++e)
                        for (const HalfArc h : f.edge_arcs[e])
                            if (h.arc() == a) std::fprintf(stderr, "; arc %u on edge %d", a.v, e);
                    for (int s = 0; s < 6; ++s)
                        for (const Arc x : f.side_arcs[s])
                            if (x == a) std::fprintf(stderr, "; arc %u inside side %d", a.v, s);
                }
                for (int s = 0; s < 6; ++s) std::fprintf(stderr, "; side %d: %zu patches", s, f.side_patches[s].size());
                const BlockNodes bn = block_nodes(cx, b);
                for (const Node n : {A, B})
                    if (bn.find(n) != NONE)
                        std::fprintf(stderr, "; node %u at (%lld %lld %lld)", n.v, (long long)bn.at(n)[0], (long long)bn.at(n)[1],
                                     (long long)bn.at(n)[2]);
                std::fprintf(stderr, "%s%s\n", bn.inconsistency.empty() ? "" : "; ", bn.inconsistency.c_str());
                if (has[0] && has[1])
                    std::fprintf(stderr, "    bisection along the 2-cycle: %s\n",
                                 collapse::can_bisect_block_at_cycle(cx, b, Arc{i}, j).empty()
                                     ? "executable"
                                     : collapse::can_bisect_block_at_cycle(cx, b, Arc{i}, j).c_str());
            }
        }
    }
}

Outcome run_case(const Case& c, const Options& opt, Stats& st, const std::string* dump_prefix) {
    synth::GeneratedTMesh g = synth::generate_tmesh(c.gen);
    Model& md = *g.model;
    synth::random_quantization(g.info, md.cx, c.qseed, c.zeros);
    if (const auto qv = check_quantization(md.cx); !qv.empty()) {
        st.message = str("the generator's quantization is invalid: ", qv.front().rule, ": ", qv.front().detail);
        return Outcome::failed;
    }
    if (dump_prefix) io::write_complex_vtu(*dump_prefix + "_input.vtu", md.mesh, md.cx, md.emb);
    const std::uint64_t hexes = hex_count(md.cx);
    const std::uint32_t t0 = md.mesh.n_tets();
    collapse::CollapseStats cs;
    collapse::CollapseOptions col = c.col;
    col.relax = opt.relax && !opt.dry_run;
    if (opt.trace)
        col.on_operator = [&md](const collapse::CollapseStats& s) {
            std::fprintf(stderr, "  after %llu arc, %llu patch, %llu block collapses, %llu+%llu bisections: %u tets, splits %llu edge %llu face %llu tet (rules %llu %llu %llu %llu), %llu collapses, %llu node merges (refused %llu %llu %llu %llu %llu; %llu at an inner point), %llu arc merges, %llu patch merges\n",
                         (unsigned long long)s.arc_collapses, (unsigned long long)s.patch_collapses,
                         (unsigned long long)s.block_collapses, (unsigned long long)s.patch_bisections,
                         (unsigned long long)s.block_bisections, md.mesh.n_tets(), (unsigned long long)s.shift.edge_splits,
                         (unsigned long long)s.shift.face_splits, (unsigned long long)s.shift.tet_splits,
                         (unsigned long long)s.shift.by_rule[0], (unsigned long long)s.shift.by_rule[1],
                         (unsigned long long)s.shift.by_rule[2], (unsigned long long)s.shift.by_rule[3],
                         (unsigned long long)s.shift.collapses, (unsigned long long)s.shift.node_merges,
                         (unsigned long long)s.shift.merge_refused[0], (unsigned long long)s.shift.merge_refused[1],
                         (unsigned long long)s.shift.merge_refused[2], (unsigned long long)s.shift.merge_refused[3],
                         (unsigned long long)s.shift.merge_refused[4], (unsigned long long)s.shift.merges_inside, (unsigned long long)s.shift.arc_merges, (unsigned long long)s.shift.patch_merges);
        };
    const collapse::CollapseResult r = collapse::collapse_zeros(md.cx, opt.dry_run ? nullptr : &md.mesh,
                                                                opt.dry_run ? nullptr : &md.emb, col, cs);
    st.arc += cs.arc_collapses, st.patch += cs.patch_collapses, st.block += cs.block_collapses, st.checks += cs.checks_run;
    st.pbis += cs.patch_bisections, st.bbis += cs.block_bisections, st.cbis += cs.cycle_bisections;
    st.shift.edge_splits += cs.shift.edge_splits, st.shift.face_splits += cs.shift.face_splits;
    st.shift.tet_splits += cs.shift.tet_splits, st.shift.collapses += cs.shift.collapses;
    st.shift.node_merges += cs.shift.node_merges, st.shift.patch_merges += cs.shift.patch_merges;
    st.shift.merges_inside += cs.shift.merges_inside, st.shift.arc_merges += cs.shift.arc_merges;
    if (dump_prefix && !opt.dry_run) io::write_complex_vtu(*dump_prefix + "_state.vtu", md.mesh, md.cx, md.emb);
    if (!r.ok) {
        st.message = r.error;
        if (opt.trace) print_two_cycles(md.cx);
        return expected_stop(r.error) ? Outcome::stopped : Outcome::failed;
    }
    st.relax_arc += cs.relax.arc_shifts, st.relax_patch += cs.relax.patch_shifts;
    if (cs.relax.rollbacks > 0) {
        st.message = str("the geometry pass rolled back ", cs.relax.rollbacks, " times (a shift failed mid-way)");
        return Outcome::failed;
    }
    if (hex_count(md.cx) != hexes) {
        st.message = str("the hex count changed from ", hexes, " to ", hex_count(md.cx));
        return Outcome::failed;
    }
    st.tets0 += t0, st.tets1 += md.mesh.n_tets();
    return Outcome::passed;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    ByteSource in(std::span<const std::uint8_t>(data, size));
    Options opt;
    opt.max_blocks = 20;
    opt.max_tets = 1500;
    opt.mixed_merges = true;
    const Case c = decode(in, opt);
    Stats st;
    if (run_case(c, opt, st, nullptr) == Outcome::failed) {
        std::fprintf(stderr, "fuzz_collapse: %s: %s\n", c.describe().c_str(), st.message.c_str());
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
        argc, argv, "fuzz_collapse",
        "fuzz_collapse --seed S --cases N [--max-blocks B] [--max-tets T] [--only K] [--trace] [--dry-run] [--relax] "
        "[--mixed-merges]",
        [&](std::string_view k) {
            bool* flag = k == "--dry-run" ? &opt.dry_run
                         : k == "--trace" ? &opt.trace
                         : k == "--relax" ? &opt.relax
                         : k == "--mixed-merges" ? &opt.mixed_merges
                                                 : nullptr;
            if (!flag) return false;
            *flag = true;
            return true;
        },
        [&](std::string_view k, unsigned long long v) {
            if (k == "--seed") seed = v;
            else if (k == "--cases") cases = v;
            else if (k == "--max-blocks") opt.max_blocks = static_cast<std::uint32_t>(std::max(8ull, v));
            else if (k == "--max-tets") opt.max_tets = static_cast<std::uint32_t>(std::max(800ull, v));
            else if (k == "--only") opt.only = v;
            else return false;
            return true;
        });
    if (bad) return bad;
    std::cout << "fuzz_collapse: seed " << seed << ", " << cases << " cases (blocks <= " << opt.max_blocks
              << ", tets <= " << opt.max_tets << (opt.dry_run ? ", dry run" : "") << (opt.relax ? ", geometry pass" : "")
              << (opt.mixed_merges ? ", mixed merges" : "") << ")" << std::endl;
    ByteSource in(seed);
    Stats st;
    const auto t0 = std::chrono::steady_clock::now();
    std::uint64_t longest_ops = 0;
    for (std::uint64_t ci = 0; ci < cases; ++ci) {
        const Case c = decode(in, opt);
        if (opt.only != ~std::uint64_t{0} && ci != opt.only) continue;
        Outcome o = Outcome::failed;
        const std::uint64_t ops_before = st.arc + st.patch + st.block;
        try {
            o = run_case(c, opt, st, nullptr);
        } catch (const std::exception& e) {
            st.message = std::string("exception: ") + e.what();
        }
        longest_ops = std::max(longest_ops, st.arc + st.patch + st.block - ops_before);
        if (o == Outcome::failed) {
            const std::string prefix = str("fuzz_collapse_", seed, "_", ci);
            std::cout << "FAILED: seed " << seed << " case " << ci << " (" << c.describe() << "): " << st.message << std::endl;
            try {
                Stats again;
                (void)run_case(c, opt, again, &prefix);
                std::cout << "wrote " << prefix << "_input.vtu and " << prefix << "_state.vtu" << std::endl;
            } catch (const std::exception& e) {
                std::cout << "(could not write the case's files: " << e.what() << ")" << std::endl;
            }
            std::cout << st.passed << " passed, " << st.stopped << " stopped, 1 failed" << std::endl;
            return 1;
        }
        if (o == Outcome::stopped) {
            ++st.stopped;
            st.embed_stops += bisection_embedding_stop(st.message);
            std::cout << "  stopped: case " << ci << " (" << c.describe() << "): " << st.message << "\n";
        } else {
            ++st.passed;
        }
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "  " << st.arc << " arc, " << st.patch << " pillow-patch, " << st.block << " block collapses, " << st.pbis << " patch and " << st.bbis
              << " block bisections (" << st.cbis << " along a 2-cycle of zero arcs); "
              << st.checks << (opt.dry_run ? " checks (check_tmesh" : " checks (check_embedding + check_tmesh") << " after every operator); splits: "
              << st.shift.edge_splits << " edge, " << st.shift.face_splits << " face, " << st.shift.tet_splits
              << " tet; de-refinement collapses " << st.shift.collapses << "; node merges " << st.shift.node_merges << " ("
              << st.shift.merges_inside << " at an inner point), arc merges " << st.shift.arc_merges
              << ", patch merges " << st.shift.patch_merges
              << (opt.relax ? str("; geometry pass ", st.relax_arc, " arc and ", st.relax_patch, " patch shifts") : std::string())
              << "; longest case " << longest_ops
              << " operators; tets of the passed cases " << st.tets0 << " -> " << st.tets1 << "; " << s << " s\n"
              << st.passed << " passed, " << st.stopped << " stopped (" << st.embed_stops
              << " at a block bisection whose new patch could not be embedded), 0 failed" << std::endl;
    return 0;
}

#endif
