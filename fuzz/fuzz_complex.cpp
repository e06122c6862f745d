/// fuzz_complex: the libFuzzer entry for the embedded complex and its checkers and, without
/// HEXC_LIBFUZZER, its seeded replay driver (see complex_fuzz.hpp for what one case asserts):
///
///   fuzz_complex --seed S --cases N [--max-blocks B] [--max-tets T] [--mutations M] [--ops K]
///       N cases driven by bytes from std::mt19937_64(S).
///
/// Ends with the line "<passed> passed, <failed> failed" (cases); on failure prints the case's generator
/// parameters and what went wrong, and exits 1. A seeded failure replays with the same arguments.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "complex_fuzz.hpp"
#include "driver_args.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    hexc::fuzz::ByteSource in(std::span<const std::uint8_t>(data, size));
    hexc::fuzz::ComplexRunStats st;
    hexc::fuzz::ComplexCaseOptions opt;
    opt.max_blocks = 20;
    opt.max_tets = 2000;
    opt.ops = 100;
    if (!hexc::fuzz::run_complex_case(in, opt, st)) {
        std::fprintf(stderr, "fuzz_complex: %s: %s\n", st.model.c_str(), st.message.c_str());
        std::abort();
    }
    return 0;
}

#ifndef HEXC_LIBFUZZER

#include <chrono>
#include <iostream>
#include <stdexcept>
#include <string>
#include <string_view>

using namespace hexc::fuzz;

int main(int argc, char** argv) {
    std::uint64_t seed = 1, cases = 4;
    ComplexCaseOptions opt;
    const int bad = hexc::fuzz::parse_driver_args(
        argc, argv, "fuzz_complex",
        "fuzz_complex --seed S --cases N [--max-blocks B] [--max-tets T] [--mutations M] [--ops K]",
        [](std::string_view) { return false; },
        [&](std::string_view k, unsigned long long v) {
            if (k == "--seed") seed = v;
            else if (k == "--cases") cases = v;
            else if (k == "--max-blocks") opt.max_blocks = static_cast<std::uint32_t>(std::max(5ull, v));
            else if (k == "--max-tets") opt.max_tets = static_cast<std::uint32_t>(std::max(1000ull, v));
            else if (k == "--mutations") opt.mutations = static_cast<std::uint32_t>(v);
            else if (k == "--ops") opt.ops = static_cast<std::uint32_t>(v);
            else return false;
            return true;
        });
    if (bad) return bad;
    std::cout << "fuzz_complex: seed " << seed << ", " << cases << " cases (blocks <= " << opt.max_blocks
              << ", tets <= " << opt.max_tets << ", " << opt.mutations << " mutations, " << opt.ops << " ops each)"
              << std::endl;
    ByteSource in(seed);
    ComplexRunStats st;
    const auto t0 = std::chrono::steady_clock::now();
    std::uint64_t passed = 0;
    for (std::uint64_t c = 0; c < cases; ++c) {
        bool ok = false;
        try {
            ok = run_complex_case(in, opt, st);
        } catch (const std::exception& e) {
            st.message = std::string("exception: ") + e.what();
        }
        if (!ok) {
            std::cout << "FAILED: seed " << seed << " case " << c << " (" << st.model << "): " << st.message << "\n"
                      << passed << " passed, 1 failed" << std::endl;
            return 1;
        }
        ++passed;
        std::cout << "  case " << c << ": " << st.model << std::endl;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "  " << st.models << " models accepted; " << st.mutations << " mutations, all caught; "
              << st.ops_applied << " mesh operations (" << st.collapses << " collapses, " << st.vetoed
              << " vetoed) with both checkers after each; " << s << " s\n  by class:";
    for (int k = 0; k < n_mutation_classes; ++k) std::cout << " " << mutation_name(k) << " " << st.by_class[k];
    std::cout << "\n  first rule reported:";
    for (const auto& [rule, n] : st.by_rule) std::cout << " " << rule << " " << n;
    std::cout << "\n" << passed << " passed, 0 failed" << std::endl;
    return 0;
}

#endif
