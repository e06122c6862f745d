#pragma once
/// hexcollapse's public API: the steps a host meshing pipeline calls, with plain arrays in and out.
///
///     #include "io/api/hexcollapse.hpp"          // find_package(hexcollapse CONFIG REQUIRED)
///                                                // target_link_libraries(app PRIVATE hexcollapse::io)
///     hexcollapse::Pipeline p = hexcollapse::Pipeline::from_arrays(input);   // or from_file("m.hexex")
///     p.quantize_coarsest();                    // or quantize_hexes(N), set_quantization(lengths), ...
///     p.collapse({}, on_progress);              // removes the zero elements (no-op without any)
///     hexcollapse::HexMesh h = p.mesh({}, on_progress);   // blockwise map + extraction
///
/// Steps run in this order: build (a factory) → quantize (one of the four calls; again replaces it) →
/// collapse (needed when the quantization has zero arcs, else optional) → mesh. Calling a step out of
/// order is an Error of kind `state`.
///
/// Errors: every failure is a hexcollapse::Error (a std::runtime_error) with kind() and a message naming
/// the file and line or the element and rule (e.g. "wall face 40 (vertices 1 2 3): ..." or
/// "the quantization is invalid: quant.patch: patch 3: side 0 sum 5 != side 2 sum 1"). Nothing else is
/// thrown except std::bad_alloc. A failed step leaves the pipeline as before the call where the step
/// has not changed the model yet (bad input, invalid quantization); a collapse that stops part-way
/// (kind `collapse`) leaves it valid but not meshable. A hex mesh with inverted hexes is *not* an error:
/// HexMesh::valid() says so, as `hexcollapse mesh` exits 1 but still writes the mesh.
///
/// This header uses only the standard library; it is implemented on the engine (engine/) and io/ with
/// the same code as `hexcollapse collapse` and `hexcollapse mesh` (io/hexmesh_pipeline.hpp). Not thread
/// safe per Pipeline; distinct Pipelines are independent.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace hexcollapse {

/// Semantic version of the library (the CMake project's).
[[nodiscard]] std::string version();

/// The one error type of the API.
class Error : public std::runtime_error {
public:
    enum class Kind {
        input,         ///< malformed arrays or file; walls that form no complex (BuildError), unsupported input
        quantization,  ///< no valid quantization found, or the given one breaks a rule (named)
        collapse,      ///< the collapse stopped: a locked element or an operator that could not be embedded
        map,           ///< the integer-grid map or the extraction failed (inconsistent quantization)
        state,         ///< a step called out of order, or an argument out of range
    };
    Error(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
    [[nodiscard]] Kind kind() const { return kind_; }

private:
    Kind kind_;
};

/// A tet mesh with per-tet-corner charts, walls and features, as arrays (all indices 0-based).
/// The spans are read during Pipeline::from_arrays only.
struct InputArrays {
    std::span<const double> positions;          ///< 3 per vertex (x, y, z)
    std::span<const std::uint32_t> tets;        ///< 4 vertex indices per tet, positively oriented
    /// 12 per tet: (u, v, w) of each of its 4 corners in the tet's chart (seamless: neighbouring charts
    /// differ by a cube rotation + translation, the MC3D/.hexex convention). Empty: uvw = position.
    std::span<const double> uvw;
    std::span<const std::uint32_t> wall_faces;     ///< 3 vertex indices per wall triangle (any order);
                                                   ///< boundary faces are walls anyway
    std::span<const std::uint32_t> feature_edges;  ///< 2 per feature edge (must lie on walls' arcs)
    std::span<const std::uint32_t> feature_vertices;
    std::span<const std::uint32_t> feature_faces;  ///< 3 per feature face (must be walls)
};

/// Counts of the complex (live cells) and the tet mesh.
struct ComplexInfo {
    std::uint32_t vertices = 0, tets = 0;
    std::uint32_t blocks = 0, patches = 0, arcs = 0, nodes = 0;
    std::uint32_t zero_blocks = 0, zero_patches = 0, zero_arcs = 0;  ///< of the current quantization
    std::uint64_t hexes = 0;  ///< the current quantization's hex count (0 before one is set)
};

/// The pipeline's stages, as the progress callback names them.
enum class Stage { build, quantize, collapse, map, extract };
[[nodiscard]] const char* to_string(Stage s);

/// Progress report. For Stage::collapse, called after every operator: `done` operators so far (total
/// unknown: 0), `tets` the current mesh size; for the other stages once when the stage starts
/// (done = 0) and once when it ends (done = total; map: total = blocks).
struct Progress {
    Stage stage = Stage::build;
    std::uint64_t done = 0, total = 0;
    std::uint32_t tets = 0;
};
/// Called on the calling thread between steps of the engine: keep it cheap (a few counters copied); it
/// must not call back into the Pipeline. An exception thrown by it propagates out of the step (the model
/// is then in an unspecified state: drop the Pipeline).
using ProgressFn = std::function<void(const Progress&)>;

enum class Order { smallest, random, coordinated };
enum class Check { off, end, every };

struct CollapseSettings {
    Order order = Order::smallest;  ///< hexcollapse collapse --order
    std::uint64_t seed = 1;         ///< for Order::random
    Check check = Check::end;       ///< check_embedding + check_tmesh: never, at the end, after every operator
    /// After the collapse, remesh the tet mesh keeping the embedding (paper App. A.3; hexcollapse mesh
    /// --remesh) until every tet's smallest dihedral angle is at least remesh_target_degrees or nothing
    /// improves. Off by default: it costs less than the collapse on the samples now, but has not raised
    /// the share of bijective block maps (README, Remeshing).
    bool remesh = false;
    double remesh_target_degrees = 5;
    /// After the collapses, the geometry pass (paper Sec. 6.2.2; hexcollapse mesh --relax, on there too):
    /// arcs shortened and patches shrunk in the parametric metric by shifts. On by default: it costs a few
    /// percent of the collapse and lowers the inverted tets of the block maps (README, Geometry pass).
    bool relax = true;
    /// Pillow-patch collapses first shrink the patch by edge collapses (hexcollapse collapse
    /// --patch-merge). Off by default, as in hexcollapse mesh: on the samples compared, the block maps came
    /// out bijective less often with it (README, Collapse: patch merges).
    bool patch_merge = false;
    /// Arc collapses first merge the arc's inner vertices along it (hexcollapse collapse --arc-merge). Off
    /// by default, as in hexcollapse mesh: the block maps came out bijective less often with it (README).
    bool arc_merge = false;
};

/// What collapse() did (the paper's Tables 1-3 row).
struct CollapseSummary {
    std::uint64_t arc_collapses = 0, patch_collapses = 0, block_collapses = 0;
    std::uint64_t patch_bisections = 0, block_bisections = 0;
    std::uint64_t edge_splits = 0, face_splits = 0, tet_splits = 0, edge_collapses = 0;
    std::uint64_t node_merges = 0;  ///< arc-collapse steps done by a tet-mesh edge collapse (no refinement)
    std::uint64_t patch_merges = 0;  ///< pillow-patch vertices merged away before the zipper (no refinement)
    std::uint32_t tets_before = 0, tets_after = 0;
    ComplexInfo after;
    double seconds = 0;
    /// The remeshing after the collapse (all 0 when CollapseSettings::remesh is off or nothing collapsed):
    /// smallest dihedral angle (degrees) before and after, operations, seconds. tets_after is after it.
    double min_dihedral_before = 0, min_dihedral_after = 0, remesh_seconds = 0;
    std::uint64_t remesh_operations = 0;
    /// The geometry pass (0 when CollapseSettings::relax is off or nothing collapsed).
    std::uint64_t relax_arc_shifts = 0, relax_patch_shifts = 0;
    [[nodiscard]] std::uint64_t operations() const {
        return arc_collapses + patch_collapses + block_collapses + patch_bisections + block_bisections;
    }
};

struct MapSettings {
    unsigned threads = 0;        ///< blocks mapped in parallel; 0: all cores (results do not depend on it)
    /// rounds of hex vertex smoothing, boundary and feature vertices sliding on their own patch or arc
    /// (hexcollapse mesh --smooth, 10 there too)
    std::uint32_t smooth = 10;
    std::uint32_t max_refinements = 4;  ///< refine-and-map-again rounds for blocks left inverted
    /// lower the assembled map's distortion before extracting (hexcollapse mesh --optimize-map, on there too)
    bool optimize_map = true;
};

/// The hex mesh and its quality.
struct HexMesh {
    std::vector<double> positions;        ///< 3 per vertex
    std::vector<std::uint32_t> hexes;     ///< 8 per hex, VTK order (bottom quad, then top, right-handed)
    std::vector<std::uint32_t> hex_block; ///< the block of each hex (ids of the collapsed complex)
    std::uint32_t inverted = 0;           ///< hexes with scaled Jacobian <= 0
    double min_scaled_jacobian = 0, avg_scaled_jacobian = 0;
    /// Hexes per scaled-Jacobian bin: bin i holds SJ in [-1 + i/10, -1 + (i+1)/10), the last one includes 1.
    std::array<std::uint32_t, 20> sj_histogram{};
    bool conforming = false;              ///< faces shared by two hexes or exactly the boundary patches'
    std::uint32_t blocks = 0, bijective_blocks = 0;  ///< blocks whose tet map is bijective
    std::uint64_t expected_hexes = 0;     ///< the quantization's count (equals n_hexes() when all went well)
    double seconds_map = 0, seconds_extract = 0;
    [[nodiscard]] std::uint32_t n_vertices() const { return static_cast<std::uint32_t>(positions.size() / 3); }
    [[nodiscard]] std::uint32_t n_hexes() const { return static_cast<std::uint32_t>(hexes.size() / 8); }
    [[nodiscard]] bool valid() const { return inverted == 0 && conforming && n_hexes() == expected_hexes; }
};

class Pipeline {
public:
    /// Builds the embedded complex from arrays: the tet mesh, its charts, walls and features. Throws
    /// Error(input) naming the tet / face / edge (out-of-range index, inverted tet, charts that are not
    /// seamless, walls that bound no cuboid blocks, ...).
    [[nodiscard]] static Pipeline from_arrays(const InputArrays& in, const ProgressFn& progress = {});
    /// Reads an MC3D .hexex file (exact rational charts kept) and builds the complex. Throws Error(input)
    /// with "file:line: ..." for a malformed file.
    [[nodiscard]] static Pipeline from_file(const std::string& hexex_path, const ProgressFn& progress = {});

    Pipeline(Pipeline&&) noexcept;
    Pipeline& operator=(Pipeline&&) noexcept;
    ~Pipeline();

    [[nodiscard]] ComplexInfo info() const;

    /// The arcs as vertex paths (input vertex indices, node to node), index = arc id: what a quantization
    /// given to set_quantization() is indexed by. Valid until collapse() (which renumbers the complex).
    [[nodiscard]] std::vector<std::vector<std::uint32_t>> arc_vertices() const;

    /// Quantize: as coarse as the constraints allow (zero elements allowed: collapse() removes them).
    void quantize_coarsest();
    /// Quantize towards `hexes` hexes (>= 1). `min_arc_length` 1 forbids zero arcs.
    void quantize_hexes(std::uint64_t hexes, std::int32_t min_arc_length = 0);
    /// Accept a quantization: one non-negative integer length per arc (arc_vertices() order). Validated
    /// (Error(quantization) names the first violated rule); on error the previous one stays.
    void set_quantization(std::span<const std::int32_t> arc_lengths);
    /// Import a .hexq file (arcs named by vertex paths), validated.
    void load_quantization(const std::string& hexq_path);
    /// The current arc lengths (arc id order; empty before a quantization).
    [[nodiscard]] std::vector<std::int32_t> quantization() const;

    /// Collapses every zero element (paper Sec. 6.2). Without zero elements it does nothing and returns an
    /// empty summary. Throws Error(collapse) naming the element when the run stops (the message is the
    /// CLI's "stopped" line), Error(state) before a quantization.
    CollapseSummary collapse(const CollapseSettings& settings = {}, const ProgressFn& progress = {});

    /// Maps every block onto its integer cuboid and extracts one hex per unit cell. Pre: quantized and no
    /// zero arc left (Error(state) otherwise: call collapse() first). May be called again (e.g. with other
    /// settings); it does not change the model.
    [[nodiscard]] HexMesh mesh(const MapSettings& settings = {}, const ProgressFn& progress = {}) const;

private:
    struct Impl;
    explicit Pipeline(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace hexcollapse
