#pragma once
/// `hexcollapse demo`: by default the collapse demo (io/cli/collapse_cmd.hpp: run_collapse_demo); with
/// --stress, a refine/de-refine stress of the local operations on a TetGen mesh:
///
/// Each round inserts vertices with split_tet, split_face and split_edge on pseudo-random live elements
/// (in a shuffled order of kinds), then removes every inserted vertex again, newest first, retrying the
/// refused ones while that makes progress. A vertex that still cannot be removed stays in the mesh and
/// is retried in later rounds. With CheckMode::every, check_topology runs after every committed
/// operation and the run stops at the first violation.
///
/// Derefine::remove_vertex uses the engine's remove_vertex, which collapses along the first allowed edge
/// in star order: that is often not the edge the split made (e.g. it collapses a split-face vertex onto
/// an apex, a 2-3 flip), so V comes back but E, F, T drift. Derefine::inverse collapses each vertex onto
/// the vertex its split started from (a corner of the tet, of the face, an end of the edge): newest
/// first that is the exact inverse of the split, so all counts come back; remove_vertex is the fallback.
///
/// Deterministic: one std::mt19937_64 seeded from `seed` drives every choice, bounded draws and the
/// shuffle are written out here (the std distributions differ between standard libraries), and no
/// unordered container is iterated.
#include <array>
#include <cstdint>
#include <ostream>
#include <string>

#include "mesh/ops.hpp"
#include "synth/tetgen_shapes.hpp"

namespace hexc::cli {

/// The demo's input: a generated T-mesh with its embedded complex (the embedding rides along as the mesh's
/// listener, vetoes collapses and is checked too), or a plain TetGen shape.
enum class DemoShape { tmesh, box, ball };
[[nodiscard]] const char* to_string(DemoShape s);

enum class CheckMode { every, end, off };
[[nodiscard]] const char* to_string(CheckMode c);

enum class Derefine { remove_vertex, inverse };
[[nodiscard]] const char* to_string(Derefine d);

struct DemoOptions {
    /// false: the collapse demo (the default: a generated conforming T-mesh with zero elements, collapsed
    /// with checks after every operator, .vtu before and after, the table row); true: the refine/de-refine
    /// stress described above.
    bool stress = false;
    double zeros = 0.3;                 ///< collapse demo: zero probability of the random quantization
    bool tets_given = false, blocks_given = false;  ///< collapse demo: its own defaults unless given
    DemoShape shape = DemoShape::tmesh;
    std::uint32_t blocks = 20;          ///< tmesh: blocks of the generated T-mesh
    std::uint32_t tets = 20000;         ///< TetGen's target tet count (approximate)
    std::uint32_t rounds = 3;
    std::uint32_t splits = 15;          ///< insertions per kind per round (defaults: ~5 s release)
    std::uint64_t seed = 1;
    CheckMode check = CheckMode::every;
    Derefine derefine = Derefine::inverse;
    std::string output;                 ///< .vtu path for the final mesh; empty: none
};

struct MeshCounts {
    std::uint32_t verts = 0, edges = 0, faces = 0, tets = 0;
    constexpr bool operator==(const MeshCounts&) const = default;
};
[[nodiscard]] MeshCounts counts(const TetMesh& m);

/// Attempts of one operation kind, and the refusals by reason (indexed by Refusal).
struct OpTally {
    std::uint64_t applied = 0, refused = 0;
    std::array<std::uint64_t, 7> why{};
    void add(Refusal r);
};

struct DemoStats {
    MeshCounts initial, final;
    OpTally split_tet, split_face, split_edge;
    OpTally collapse_edge;              ///< Derefine::inverse: collapses onto the split's first vertex
    OpTally remove_vertex;
    std::uint64_t not_removed = 0;      ///< inserted vertices still in the final mesh
    double volume_before = 0, volume_after = 0;
    bool checked = false;               ///< check_topology ran at least once
    bool embedded = false;              ///< the input had a complex; check_embedding ran with check_topology
    std::uint32_t blocks = 0, patches = 0, arcs = 0, nodes = 0;  ///< the complex, when embedded
    bool valid = true;                  ///< no violation found (true when unchecked)
    std::string violation;              ///< "rule: detail" of the first violation
    std::string violation_at;           ///< the operation after which it was found
    std::uint64_t checks = 0;
    bool wrote_output = false;
    /// Seconds per phase; check time is not included in split and remove.
    double t_generate = 0, t_split = 0, t_remove = 0, t_check = 0, t_write = 0;
    [[nodiscard]] bool restored() const { return final == initial; }
};

/// Runs the stress. Throws std::runtime_error if TetGen fails or the output cannot be written (the
/// output is not written when a violation was found: the mesh is broken and the writer may reject it).
/// Cost: O(rounds * splits * (local star + mesh size when checking every operation)).
[[nodiscard]] DemoStats run_demo(const DemoOptions& opt);

/// The human-readable summary printed by `hexcollapse demo`.
void print_demo_summary(const DemoOptions& opt, const DemoStats& s, std::ostream& os);

}  // namespace hexc::cli
