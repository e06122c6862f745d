#pragma once
/// TetMesh: a half-face tetrahedral mesh as a plain struct of flat arrays (design doc, decision 1).
///
/// Every array is indexed by a typed 32-bit id. A half-face is 4*tet + lf (the face opposite local
/// vertex lf, see core/local.hpp); a face is the pair {h, tet_adj[h]}, and has no id of its own.
/// Elements are created and freed by the local operations in mesh/ops.hpp; freed ids go on LIFO free
/// lists and bump a generation counter (even = alive, odd = dead), so (id, gen) handles held by work
/// queues detect reuse. compact() renumbers densely.
#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/ids.hpp"
#include "core/local.hpp"
#include "core/predicates.hpp"
#include "core/epoch_set.hpp"
#include "core/small_map.hpp"
#include "mesh/delta.hpp"

namespace hexc {

/// Thrown for invalid input to construction (bad indices, non-manifold faces, flat or inverted tets).
struct MeshError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// One tet of the ring around an edge (a, b), with local indices such that (a, b, c, d) is positive.
/// Consecutive ring tets share the face (a, b, d) of the earlier one, whose d is the later one's c.
struct RingTet {
    Tet t;
    std::uint8_t la, lb, lc, ld;
};

/// One tet of a vertex's star as reached by a flood from a seed set: the vertex's local index in it, and
/// the star entry and local face it was reached across (parent NONE for a seed).
struct StarTet {
    Tet t;
    std::uint32_t parent;
    std::uint8_t lv, lf;
};

/// Receives every change the local operations make, after they committed, so per-element data
/// (the embedding's vert_node / edge_arc / hf_patch / tet_block, counters) follows without searching.
class MeshListener {
public:
    virtual ~MeshListener() = default;
    /// Called after every committed operation; `d` names every created, moved, merged or freed element.
    virtual void on_change(const class TetMesh& m, const MeshDelta& d) = 0;
    /// Called by compact() with the old-to-new maps (NONE for dead ids).
    virtual void on_compact(const class TetMesh& m, const struct Compaction& c) = 0;
    /// Veto for edge collapses: return false to forbid moving `from` onto `to` along e. Called last by
    /// can_collapse_edge, after the mesh's own topological and geometric checks passed.
    virtual bool allow_collapse(const class TetMesh& m, Edge e, Vert from, Vert to) {
        (void)m, (void)e, (void)from, (void)to;
        return true;
    }
    /// Veto for flips (mesh/ops.hpp): `tets` is the cavity (2 tets for a 2-3 flip, 3 for a 3-2 flip),
    /// `removed` the edge a 3-2 flip deletes (NONE for 2-3). Called last by can_flip_23 / can_flip_32.
    virtual bool allow_flip(const class TetMesh& m, std::span<const Tet> tets, Edge removed) {
        (void)m, (void)tets, (void)removed;
        return true;
    }
};

/// Old-to-new id maps returned by compact(); NONE marks an id that was dead.
struct Compaction {
    std::vector<Vert> vert;
    std::vector<Edge> edge;
    std::vector<Tet> tet;
    [[nodiscard]] HalfFace half_face(HalfFace h) const {
        const Tet t = tet[tet_of(h).v];
        return t.valid() ? hf(t, lf_of(h)) : HalfFace{};
    }
};

/// What to do with a negatively oriented input tet.
enum class OrientationPolicy { reject, fix };

class TetMesh {
public:
    // ---- the store (public by design: a plain struct; operations and check_topology guard it) ----
    std::vector<Vert> tet_vert;      ///< 4 per tet
    std::vector<HalfFace> tet_adj;   ///< 4 per tet: opposite half-face, NONE on the boundary
    std::vector<Edge> tet_edge;      ///< 6 per tet, local edge order of core/local.hpp
    std::vector<Vec3> tet_uvw;       ///< 4 per tet: parametric coordinates of each corner in the tet's chart
    std::vector<std::uint32_t> tet_gen;
    std::vector<Vert> edge_vert;     ///< 2 per edge
    std::vector<HalfFace> edge_hf;   ///< a half-face whose face contains the edge
    std::vector<std::uint32_t> edge_gen;
    std::vector<Vec3> vert_pos;
    std::vector<HalfFace> vert_hf;   ///< a half-face whose face contains the vertex
    std::vector<std::uint32_t> vert_gen;
    Tet tet_free;                    ///< LIFO free-list heads; the link lives in tet_adj[4t] /
    Edge edge_free;                  ///< edge_hf[e] / vert_hf[v] of the dead element.
    Vert vert_free;

    MeshListener* listener = nullptr;

    TetMesh() = default;

    /// Build from positions and tets (4 vertex indices each). `uvw` holds 4 corners per tet, or is empty
    /// for the identity parametrization (uvw = position). Edges are numbered once with a pair hash.
    /// Throws MeshError naming the tet for out-of-range or repeated indices, a face shared by more than
    /// two tets, a zero-volume tet, or a negative one under OrientationPolicy::reject (fix swaps corners
    /// 2 and 3, uvw included).
    static TetMesh from_arrays(std::span<const Vec3> positions, std::span<const std::array<std::uint32_t, 4>> tets,
                               std::span<const Vec3> uvw = {},
                               OrientationPolicy policy = OrientationPolicy::reject);

    // ---- sizes and liveness ----
    [[nodiscard]] std::uint32_t tet_capacity() const { return static_cast<std::uint32_t>(tet_gen.size()); }
    [[nodiscard]] std::uint32_t edge_capacity() const { return static_cast<std::uint32_t>(edge_gen.size()); }
    [[nodiscard]] std::uint32_t vert_capacity() const { return static_cast<std::uint32_t>(vert_gen.size()); }
    [[nodiscard]] std::uint32_t n_tets() const { return n_tets_; }
    [[nodiscard]] std::uint32_t n_edges() const { return n_edges_; }
    [[nodiscard]] std::uint32_t n_verts() const { return n_verts_; }
    /// Faces counted as (4 T + boundary half-faces) / 2. O(T): for tests and reports.
    [[nodiscard]] std::uint32_t n_faces() const;
    [[nodiscard]] bool alive(Tet t) const { return t.v < tet_gen.size() && !(tet_gen[t.v] & 1u); }
    [[nodiscard]] bool alive(Edge e) const { return e.v < edge_gen.size() && !(edge_gen[e.v] & 1u); }
    [[nodiscard]] bool alive(Vert v) const { return v.v < vert_gen.size() && !(vert_gen[v.v] & 1u); }
    /// Bytes held by the store's arrays (capacity, not size).
    [[nodiscard]] std::size_t memory_bytes() const;
    void reserve(std::size_t verts, std::size_t edges, std::size_t tets);

    // ---- element access ----
    [[nodiscard]] Vert vert(Tet t, int i) const { return tet_vert[4 * t.v + i]; }
    [[nodiscard]] Edge edge(Tet t, int k) const { return tet_edge[6 * t.v + k]; }
    [[nodiscard]] HalfFace opp(HalfFace h) const { return tet_adj[h.v]; }
    [[nodiscard]] bool is_boundary(HalfFace h) const { return !tet_adj[h.v].valid(); }
    [[nodiscard]] const Vec3& pos(Vert v) const { return vert_pos[v.v]; }
    [[nodiscard]] Vert edge_v(Edge e, int i) const { return edge_vert[2 * e.v + i]; }
    [[nodiscard]] std::array<Vert, 3> hf_verts(HalfFace h) const {
        const auto& f = local::face_vert[lf_of(h)];
        const Vert* q = &tet_vert[4 * (h.v >> 2)];
        return {q[f[0]], q[f[1]], q[f[2]]};
    }
    /// Local index (0..3) of v in t, or -1.
    [[nodiscard]] int local_vert(Tet t, Vert v) const {
        const Vert* q = &tet_vert[4 * t.v];
        return q[0] == v ? 0 : q[1] == v ? 1 : q[2] == v ? 2 : q[3] == v ? 3 : -1;
    }
    /// Local index (0..5) of e in t, or -1.
    [[nodiscard]] int local_edge(Tet t, Edge e) const {
        for (int k = 0; k < 6; ++k)
            if (tet_edge[6 * t.v + k] == e) return k;
        return -1;
    }
    /// Six times the signed volume of t, in XYZ.
    [[nodiscard]] double volume6(Tet t) const;
    /// The edge joining a and b, or NONE. O(valence of a).
    [[nodiscard]] Edge find_edge(Vert a, Vert b) const;

    // ---- navigation (all O(local star); results go to caller-owned buffers, cleared first) ----
    /// Tets around e in cyclic order (right-handed about edge_vert[0] -> edge_vert[1]). For a boundary
    /// edge the ring starts at the tet whose face (a, b, c) is on the boundary.
    void edge_ring(Edge e, std::vector<RingTet>& out) const;
    [[nodiscard]] bool is_boundary(Edge e) const;
    [[nodiscard]] bool is_boundary(Vert v) const;
    /// Tets containing v (each once).
    void vert_star(Vert v, std::vector<Tet>& out) const;
    /// Link of v: the faces opposite v in its star, as outward half-faces of the star's tets.
    void vert_link(Vert v, std::vector<HalfFace>& out) const;
    /// Link of e: its ring's vertices c0, c1, ... (closed ring: k vertices; boundary: k + 1).
    void edge_link(Edge e, std::vector<Vert>& out) const;
    /// Vertices adjacent to v (each once).
    void vert_neighbors(Vert v, std::vector<Vert>& out) const;

    // ---- element lifetime (used by the operations; keeps free lists and generations) ----
    // Inline: a split allocates up to ~2k+2 elements, and the free-list pop is a few instructions.
    Tet alloc_tet() {
        ++n_tets_;
        if (!tet_free.valid()) return grow_tet();
        const Tet t = tet_free;
        const HalfFace next = tet_adj[4 * t.v];
        tet_free = next.valid() ? tet_of(next) : Tet{};
        ++tet_gen[t.v];
        return t;
    }
    Edge alloc_edge(Vert a, Vert b) {
        ++n_edges_;
        Edge e = edge_free;
        if (e.valid()) {
            edge_free = Edge{edge_hf[e.v].v};
            ++edge_gen[e.v];
        } else {
            e = grow_edge();
        }
        edge_vert[2 * e.v] = a;
        edge_vert[2 * e.v + 1] = b;
        return e;
    }
    Vert alloc_vert(const Vec3& p) {
        ++n_verts_;
        Vert v = vert_free;
        if (v.valid()) {
            vert_free = Vert{vert_hf[v.v].v};
            ++vert_gen[v.v];
        } else {
            v = grow_vert();
        }
        vert_pos[v.v] = p;
        return v;
    }
    void free_tet(Tet t);
    void free_edge(Edge e);
    void free_vert(Vert v);

    /// Renumber every live element densely, rewrite every array, empty the free lists, and tell the
    /// listener. Post: capacity == count for each kind.
    Compaction compact();

    /// The delta of the last committed operation (recorded only while a listener is attached).
    [[nodiscard]] const MeshDelta& last_delta() const { return delta_; }
    MeshDelta& delta_for_commit() { return delta_; }
    /// Scratch buffers reused by operations so steady-state operations never allocate.
    struct Scratch {
        std::vector<RingTet> ring;
        std::vector<Tet> star_a, star_b, tets;
        std::vector<Vert> verts, verts2;
        std::vector<Edge> edges;         ///< remove_vertex's candidates
        std::vector<Edge> link_edges;    ///< split_edge's new edges (v, c_i)
        std::vector<std::pair<Edge, Edge>> merged;  ///< collapse_edge's (freed, kept) edge pairs
        EpochSet star_seen;              ///< vert_star's visited set
        EpochSet tet_seen, vert_seen;    ///< operation-local visited sets
        SmallMap map_a, map_b;           ///< operation-local maps (link vertex -> position, edge -> edge)
        std::vector<Tet> nav;            ///< private to navigation helpers (find_edge, is_boundary)
        std::vector<RingTet> nav_ring;   ///< private to navigation helpers (is_boundary, edge_link)
        std::vector<HalfFace> hf_queue;  ///< collapse_edge's flood over star(to)
        std::vector<StarTet> star;       ///< collapse_edge's star(from), ring tets first
        std::vector<Vec3> uvw;
    };
    Scratch& scratch() const { return scratch_; }

private:
    /// Append one element of each kind (the free list is empty); out of line, rare after reserve().
    Tet grow_tet();
    Edge grow_edge();
    Vert grow_vert();

    std::uint32_t n_tets_ = 0, n_edges_ = 0, n_verts_ = 0;
    MeshDelta delta_;
    mutable Scratch scratch_;
};

}  // namespace hexc
