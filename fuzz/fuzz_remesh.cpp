/// fuzz_remesh: the libFuzzer entry for background-mesh remeshing (engine/remesh) and, without
/// HEXC_LIBFUZZER, its seeded driver:
///
///   fuzz_remesh --seed S --cases N [--max-blocks B] [--max-tets T]
///
/// One case decodes generator parameters (domain, block count, target tets, conforming or kd-split
/// T-mesh, features 1 in 8, the zero probability of the random valid quantization, its seed), generates
/// the model (engine/synth/tmesh_gen), collapses its zero elements (collapse::collapse_zeros; a case whose
/// collapse stops is skipped: fuzz_collapse owns those) and remeshes it with a decoded target (5..20°) and
/// operation mix and an operation budget (40..200), running check_topology and check_embedding after every remeshing operation. Outcomes:
///   passed   every check passed, neither the minimum dihedral angle nor the minimum face angle (below the
///            target) dropped, no tet is inverted in its
///            chart, and the hex count (the quantization's volume) is unchanged;
///   skipped  the collapse stopped (not this driver's subject);
///   failed   anything else. A failure prints the case and the error and exits 1.
/// Ends with "<passed> passed, <skipped> skipped, <failed> failed".
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "byte_source.hpp"
#include "driver_args.hpp"
#include "check/check_embedding.hpp"
#include "check/check_topology.hpp"
#include "collapse/collapse.hpp"
#include "core/str.hpp"
#include "quantize/check_quantization.hpp"
#include "remesh/remesh.hpp"
#include "synth/tmesh_gen.hpp"

namespace {

using namespace hexc;
using hexc::fuzz::ByteSource;

struct Options {
    std::uint32_t max_blocks = 12, max_tets = 900;
};

struct Case {
    synth::TMeshOptions gen;
    double zeros = 0.4;
    std::uint64_t qseed = 1;
    remesh::RemeshOptions rm;
    [[nodiscard]] std::string describe() const {
        return str("domain ", synth::to_string(gen.domain), ", blocks ", gen.blocks, ", tets ", gen.target_tets, ", seed ",
                   gen.seed, gen.conforming ? ", conforming" : ", T-mesh", gen.features ? ", features" : "", ", zeros ",
                   zeros, ", quantization seed ", qseed, ", target ", rm.target_min_dihedral, "°, ops ",
                   rm.relocate ? "R" : "", rm.flip ? "F" : "", rm.collapse ? "C" : "", rm.split ? "S" : "");
    }
};

Case decode(ByteSource& in, const Options& opt) {
    Case c;
    c.gen.domain = static_cast<synth::Domain>(in.below(4));
    const std::uint32_t min_blocks = c.gen.domain == synth::Domain::frame ? 8 : 5;
    c.gen.blocks = min_blocks + in.below(std::max<std::uint32_t>(1, opt.max_blocks - min_blocks + 1));
    c.gen.target_tets = 600 + in.below(std::max<std::uint32_t>(1, opt.max_tets - 599));
    c.gen.conforming = in.below(4) != 0;
    c.gen.features = in.below(8) == 0;
    c.gen.seed = in.u32();
    c.zeros = 0.2 + 0.4 * in.below(101) / 100.0;
    c.qseed = in.u32();
    c.rm.target_min_dihedral = 5 + in.below(16);
    // the checkers cost O(mesh) after every operation: a budget keeps a case near a second in debug builds
    // (the worst tets come first, so the budget still reaches the hardest configurations)
    c.rm.max_ops = 40 + in.below(161);
    // one in four cases leaves one operation kind out, so every kind also runs without the others' help
    if (in.below(4) == 0) {
        switch (in.below(4)) {
            case 0: c.rm.relocate = false; break;
            case 1: c.rm.flip = false; break;
            case 2: c.rm.collapse = false; break;
            default: c.rm.split = false; break;
        }
    }
    return c;
}

enum class Outcome { passed, skipped, failed };

struct Stats {
    std::uint64_t passed = 0, skipped = 0, ops = 0, relocations = 0, flips = 0, collapses = 0, splits = 0, tets0 = 0, tets1 = 0;
    double min_before = 180, min_after = 180, sec_remesh = 0;
    std::string message;
};

Outcome run_case(Case c, Stats& st) {
    synth::GeneratedTMesh g = synth::generate_tmesh(c.gen);
    Model& md = *g.model;
    synth::random_quantization(g.info, md.cx, c.qseed, c.zeros);
    collapse::CollapseStats cs;
    const collapse::CollapseResult r = collapse::collapse_zeros(md.cx, &md.mesh, &md.emb, {}, cs);
    if (!r.ok) return Outcome::skipped;
    if (const auto v = check_embedding(md.mesh, md.emb); !v.empty()) {
        st.message = "the collapsed model's embedding is invalid before remeshing: " + first_violation(v);
        return Outcome::failed;
    }
    const std::uint64_t hexes = hex_count(md.cx);
    std::uint64_t n = 0;
    c.rm.after_op = [&](const char* what) {
        ++n;
        auto v = check_topology(md.mesh);
        if (v.empty()) v = check_embedding(md.mesh, md.emb);
        if (!v.empty()) throw std::runtime_error(str("after remeshing operation #", n, " (", what, "): ", first_violation(v)));
    };
    const remesh::RemeshStats rs = remesh::remesh(md.mesh, md.emb, c.rm);
    if (n != rs.ops()) {
        st.message = str(rs.ops(), " operations counted but ", n, " reported to after_op");
        return Outcome::failed;
    }
    if (rs.after.min_dihedral < rs.before.min_dihedral) {
        st.message = str("the minimum dihedral angle dropped from ", rs.before.min_dihedral, " to ", rs.after.min_dihedral);
        return Outcome::failed;
    }
    if (c.rm.keep_face_angle &&
        rs.after.min_face_angle < std::min(rs.before.min_face_angle, c.rm.target_min_dihedral) - 1e-9) {
        st.message = str("the minimum face angle dropped from ", rs.before.min_face_angle, " to ", rs.after.min_face_angle);
        return Outcome::failed;
    }
    for (std::uint32_t t = 0; t < md.mesh.tet_capacity(); ++t) {
        if (!md.mesh.alive(Tet{t})) continue;
        const Vec3* u = &md.mesh.tet_uvw[4 * t];
        if (orient3d(u[0], u[1], u[2], u[3]) <= 0) {
            st.message = str("tet ", t, " is not positive in its chart after remeshing");
            return Outcome::failed;
        }
    }
    if (hex_count(md.cx) != hexes) {
        st.message = str("the hex count changed from ", hexes, " to ", hex_count(md.cx));
        return Outcome::failed;
    }
    st.ops += rs.ops(), st.relocations += rs.relocations, st.flips += rs.flips_23 + rs.flips_32;
    st.collapses += rs.collapses, st.splits += rs.splits, st.tets0 += rs.before.tets, st.tets1 += rs.after.tets;
    st.min_before = std::min(st.min_before, rs.before.min_dihedral);
    st.min_after = std::min(st.min_after, rs.after.min_dihedral);
    st.sec_remesh += rs.seconds;
    return Outcome::passed;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    ByteSource in(std::span<const std::uint8_t>(data, size));
    Options opt;
    opt.max_blocks = 12;
    opt.max_tets = 900;
    const Case c = decode(in, opt);
    Stats st;
    Outcome o = Outcome::failed;
    try {
        o = run_case(c, st);
    } catch (const std::exception& e) {
        st.message = e.what();
    }
    if (o == Outcome::failed) {
        std::fprintf(stderr, "fuzz_remesh: %s: %s\n", c.describe().c_str(), st.message.c_str());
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
        argc, argv, "fuzz_remesh", "fuzz_remesh --seed S --cases N [--max-blocks B] [--max-tets T]",
        [](std::string_view) { return false; },
        [&](std::string_view k, unsigned long long v) {
            if (k == "--seed") seed = v;
            else if (k == "--cases") cases = v;
            else if (k == "--max-blocks") opt.max_blocks = static_cast<std::uint32_t>(std::max(8ull, v));
            else if (k == "--max-tets") opt.max_tets = static_cast<std::uint32_t>(std::max(600ull, v));
            else return false;
            return true;
        });
    if (bad) return bad;
    std::cout << "fuzz_remesh: seed " << seed << ", " << cases << " cases (blocks <= " << opt.max_blocks
              << ", tets <= " << opt.max_tets << ")" << std::endl;
    ByteSource in(seed);
    Stats st;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::uint64_t ci = 0; ci < cases; ++ci) {
        const Case c = decode(in, opt);
        Outcome o = Outcome::failed;
        try {
            o = run_case(c, st);
        } catch (const std::exception& e) {
            st.message = std::string("exception: ") + e.what();
        }
        if (o == Outcome::failed) {
            std::cout << "FAILED: seed " << seed << " case " << ci << " (" << c.describe() << "): " << st.message << std::endl;
            std::cout << st.passed << " passed, " << st.skipped << " skipped, 1 failed" << std::endl;
            return 1;
        }
        ++(o == Outcome::passed ? st.passed : st.skipped);
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "  " << st.ops << " remeshing operations (" << st.relocations << " relocations, " << st.flips << " flips, "
              << st.collapses << " collapses, " << st.splits << " splits), each followed by check_topology + "
              << "check_embedding; tets " << st.tets0 << " -> " << st.tets1 << "; worst min dihedral " << st.min_before
              << "° -> " << st.min_after << "°; remesh " << st.sec_remesh << " s of " << s << " s\n"
              << st.passed << " passed, " << st.skipped << " skipped, 0 failed" << std::endl;
    return 0;
}

#endif
