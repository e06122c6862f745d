#pragma once
/// run_complex_case: the core of the complex fuzzer, shared by the libFuzzer entry and the seeded driver.
///
/// One case decodes generator parameters (blocks, tets, domain, features, singular arcs, seed), generates
/// a T-mesh (engine/synth/tmesh_gen), and then asserts:
///   1. acceptance: check_topology, check_embedding and check_tmesh accept the generated complex, and
///      check_tmesh also under the generator's random quantization (with zeros);
///   2. rejection: each of `mutations` random single mutations — one of the classes below, on a random
///      element — is reported by the checker it breaks; the model is restored after each and accepted
///      again at the end;
///   3. maintenance: `ops` random mesh operations with the embedding as listener (splits of every kind,
///      edge collapses and vertex removals under the embedding's veto) keep check_topology and
///      check_embedding clean after every operation.
///
/// Mutation classes (each breaks at least one rule by construction; see complex_fuzz.cpp):
///   tet_block_other tet_block_none hf_pair hf_sides_swapped boundary_untag face_extra_patch arc_edge_untag
///   edge_extra_arc node_move counter cycle_reverse block_patch_drop arc_length_bump patch_dir arc_ends_swap
#include <array>
#include <cstdint>
#include <map>
#include <string>

#include "byte_source.hpp"

namespace hexc::fuzz {

inline constexpr int n_mutation_classes = 15;
[[nodiscard]] const char* mutation_name(int k);

struct ComplexCaseOptions {
    std::uint32_t max_blocks = 40;
    std::uint32_t max_tets = 4000;
    std::uint32_t mutations = 15;
    std::uint32_t ops = 200;
};

struct ComplexRunStats {
    std::uint64_t models = 0, mutations = 0, ops_applied = 0, collapses = 0, vetoed = 0;
    std::array<std::uint64_t, n_mutation_classes> by_class{};
    std::map<std::string, std::uint64_t> by_rule;  ///< first rule reported for each mutation (ordered map)
    bool failed = false;
    std::string message;
    std::string model;  ///< the generator parameters of the last case
};

/// Runs one case; accumulates into `st`. Returns false on the first failure (st.message says what).
bool run_complex_case(ByteSource& in, const ComplexCaseOptions& opt, ComplexRunStats& st);

}  // namespace hexc::fuzz
