#pragma once
/// run_ops: the core of the mesh-operation fuzzer, shared by the libFuzzer entry and the seeded replay
/// driver (STYLE.md practice 11).
///
/// Decodes bytes into (operation, live element, parameters) — split_tet, split_face, split_edge,
/// collapse_edge, remove_vertex and, rarely, compact() — and applies an operation only when its
/// predicate passes. A refused operation is still handed to the committing function, which must return
/// the predicate's reason, leave every array of the store and every tag bit-identical, and not call the
/// listener. After every applied operation it checks, each against the pre-operation mesh:
///   - check_topology (all rules), and vertex links: no pinched vertex, every link a sphere or a disk;
///   - the documented changes of V, E, F, T, hence the Euler characteristic;
///   - generation counters (kept while alive, +1 on free and on reuse, 0 in new slots);
///   - the documented shape of the result (child i of a split is its parent with one corner replaced
///     by the new vertex; a collapse replaces `from` by `to` in every surviving tet);
///   - the TagChannels rules of mesh/tags.hpp, predicted from the old mesh without reading the delta:
///     a child tet has its parent's tag, a child half-face lying in a parent face has that face's tag
///     (else NONE), an edge on an old edge has its tag, glued faces and merged edges merge as stated,
///     everything else keeps its tag; tags stay in range and dead elements hold NONE; with face-
///     consistent start tags both sides of every face stay equal; compact() moves tags by old2new;
///   - volume: a split keeps the volume of its parents, an interior collapse that of star(from);
///   - the parametrization: with identity charts every corner's uvw equals its vertex position, bit for
///     bit; with assign_rigid_charts' charts no operation takes a tet off its chart beyond what it
///     inherits (see check_charts), which checks the transport of `to`'s coordinates across faces.
/// The mesh size is kept near the start size (at least 24 tets): collapses are favoured above 3x, splits
/// below 0.5x.
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>

#include "byte_source.hpp"
#include "mesh/ops.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc::fuzz {

enum class FuzzOp : std::uint8_t { split_tet, split_face, split_edge, collapse_edge, remove_vertex, compact };
inline constexpr int n_fuzz_ops = 6;
[[nodiscard]] const char* to_string(FuzzOp op);

struct RunStats {
    std::uint64_t attempts = 0;  ///< operations decoded
    std::uint64_t applied = 0;   ///< predicate passed, committed and checked
    std::uint64_t refused = 0;   ///< predicate refused; checked bit-identical
    std::uint64_t skipped = 0;   ///< no live element found within the retries
    std::uint64_t restarts = 0;  ///< endless input: restarts from the start mesh when stuck
    std::array<std::uint64_t, n_fuzz_ops> applied_by_op{}, refused_by_op{};
    std::array<std::uint64_t, 8> refusals{};  ///< by Refusal value
    std::uint32_t min_tets = std::numeric_limits<std::uint32_t>::max(), max_tets = 0;
    bool face_consistent_tags = false;  ///< the start tags agreed on both sides of every face
    double max_volume_error = 0;        ///< worst |6V after - 6V before| / (R L^2), see volume_scale
    double max_chart_error = 0;         ///< rigid charts: worst |uvw - chart(pos)| (drift)
    bool failed = false;
    std::string message;  ///< on failure: "op #n (attempt a): <op>(<args>): <first violation>", a from 0
};

struct RunOptions {
    std::uint64_t max_applied = 0;   ///< stop after this many applied operations (0: until the input ends)
    std::uint64_t max_attempts = 0;  ///< fail as "stalled" after this many decoded operations (0: no limit)
    std::uint64_t trace_from = std::numeric_limits<std::uint64_t>::max();  ///< print each attempt from here on
    int tag_mode = -1;  ///< start tags: 0 independent per half-face, 1 face-consistent, -1 from the input
    std::uint64_t progress_every = 0;  ///< call `progress` every this many applied operations
    std::function<void(const RunStats&, const TetMesh&)> progress;
};

/// Gives every tet one of four fixed rigid charts (uvw = R pos + t, R a rotation by quarter turns),
/// drawn per tet, so that neighbouring charts differ and collapses must transport parametric coordinates
/// across faces. run_ops recognizes these charts and checks that every tet keeps one.
void assign_rigid_charts(TetMesh& m, std::uint64_t seed);

/// Runs operations on m until the options or the input say stop, or the first violation. The tags are
/// drawn from the input's first bytes. Restores m.listener before returning.
RunStats run_ops(TetMesh& m, ByteSource& in, const RunOptions& opt = {});

/// The libFuzzer entry's body: byte 0 picks a start mesh (start_meshes.hpp, low 4 bits) and whether it
/// gets rigid charts (bit 4); the rest drives run_ops on a copy. LLVMFuzzerTestOneInput aborts when this fails; the
/// replay driver reports and exits 1.
RunStats fuzz_one_input(const std::uint8_t* data, std::size_t size);

}  // namespace hexc::fuzz
