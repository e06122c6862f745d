#pragma once
/// Embedding: the inverse embedding Ĩ of paper Sec. 3.2 stored densely on the tet mesh, the counters that
/// make "is on an arc / on a patch" O(1), and one anchor per cell from which forward images are walked.
///
///   tet   -> Block       (block_of)
///   half-face -> HalfPatch (halfpatch_of; the opposite half-face carries the opposite halfpatch, so a
///                           face's patch and the side each tet sees are both O(1))
///   edge  -> Arc         (arc_of)
///   vertex -> Node       (node_of)
///
/// The inverse maps are the source of truth (ARCHITECTURE decision 3). Everything else here is derived
/// and kept in sync incrementally through MeshListener::on_change, in O(size of the delta):
///   vert_arc_edges[v]   live arc edges at v            (v is on an arc  <=> > 0)
///   vert_patch_faces[v] patch faces containing v       (v is on a patch <=> > 0; arcs and nodes included)
///   edge_patch_faces[e] patch faces containing e       (e is on a patch <=> > 0)
///   node_vert[n]                         the vertex of node n
///   arc_first[a], arc_last[a]            the edges of arc a at arc_node[a][0] and arc_node[a][1]
///   patch_anchor[p]                      a half-face of halfpatch 2p+0
///   block_anchor[b]                      a tet of block b
///
/// Conventions the embedding relies on (check_embedding verifies them):
///   - a boundary patch has its block on side 0: patch_block[p] == {b, NONE};
///   - every arc has end nodes (closed node-less arcs of toroidal blocks are split before embedding).
///
/// The embedding is also the mesh's veto: allow_collapse refuses an edge collapse that would move a node,
/// move a vertex off its cell's closure, or merge elements of the complex (see embedding.cpp).
#include <cstdint>
#include <vector>

#include "complex/complex.hpp"
#include "mesh/tags.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc {

/// The lowest-dimensional cell whose open image I*(s) contains a mesh element.
struct CellRef {
    int dim = -1;                  ///< 0 node, 1 arc, 2 patch, 3 block, -1 none
    std::uint32_t id = NONE;
    constexpr auto operator<=>(const CellRef&) const = default;
};

class Embedding final : public MeshListener {
public:
    /// Pre: `c` outlives the embedding. Every element starts unassigned (NONE).
    Embedding(const TetMesh& m, const Complex& c);

    // ---- assignment (generator, builder, tests); call rebuild() afterwards ----
    void set_block(Tet t, Block b) { tags_.tet[t.v] = b.v; }
    /// Sets h to halfpatch hp and its opposite half-face (if any) to hp.opp().
    void set_halfpatch(const TetMesh& m, HalfFace h, HalfPatch hp);
    void set_arc(Edge e, Arc a) { tags_.edge[e.v] = a.v; }
    void set_node(Vert v, Node n) { tags_.vert[v.v] = n.v; }
    /// Recomputes counters and anchors from the inverse maps. O(mesh). Cells without any element get
    /// NONE anchors (check_embedding reports them). An arc's first/last edge is its smallest-id edge at
    /// the end node; a loop arc (both ends one node) thereby gets a direction, which set_arc_ends can fix.
    void rebuild(const TetMesh& m);
    /// Pre: first/last are edges of a at its end nodes. For loop arcs, whose direction rebuild guesses.
    void set_arc_ends(Arc a, Edge first, Edge last) {
        arc_first_[a.v] = first;
        arc_last_[a.v] = last;
    }
    /// Anchor setters for builders that know better than rebuild(), and for mutation tests.
    void set_node_vert(Node n, Vert v) { node_vert_[n.v] = v; }
    void set_patch_anchor(Patch p, HalfFace h) { patch_anchor_[p.v] = h; }
    void set_block_anchor(Block b, Tet t) { block_anchor_[b.v] = t; }
    /// Resizes the per-cell arrays after cells were added to or removed from the complex.
    void fit_cells();

    // ---- incremental edits: the shift operators' primitives (engine/shift). Each changes one element's
    //      cell and keeps the counters exact in O(1); anchors are the caller's (it knows the replacement) ----
    /// Moves tet t to block b.
    void move_tet(Tet t, Block b) { tags_.tet[t.v] = b.v; }
    /// Puts the face of h into halfpatch hp as seen from h (the opposite half-face gets hp.opp()), or into
    /// no patch (hp invalid). Updates the patch-face counters of its 3 edges and 3 vertices.
    void assign_face(const TetMesh& m, HalfFace h, HalfPatch hp);
    /// Puts edge e into arc a (invalid: no arc). Updates the arc-edge counters of its 2 vertices.
    void assign_edge(const TetMesh& m, Edge e, Arc a);
    /// Moves node n to vertex v (the old vertex loses the node).
    void move_node(Node n, Vert v);
    /// Recomputes arc a's first and last edges from its end nodes' vertices. O(star of the node vertices).
    void refresh_arc_ends(const TetMesh& m, Arc a);

    // ---- inverse maps ----
    [[nodiscard]] Block block_of(Tet t) const { return Block{tags_.tet[t.v]}; }
    [[nodiscard]] HalfPatch halfpatch_of(HalfFace h) const {
        HalfPatch hp;
        hp.v = tags_.hf[h.v];
        return hp;
    }
    [[nodiscard]] Patch patch_of(HalfFace h) const {
        const std::uint32_t x = tags_.hf[h.v];
        return x == NONE ? Patch{} : Patch{x >> 1};
    }
    [[nodiscard]] Arc arc_of(Edge e) const { return Arc{tags_.edge[e.v]}; }
    [[nodiscard]] Node node_of(Vert v) const { return Node{tags_.vert[v.v]}; }
    /// Raw channels (checkers and tests read them; mutation tests write them).
    [[nodiscard]] TagChannels& tags() { return tags_; }
    [[nodiscard]] const TagChannels& tags() const { return tags_; }

    // ---- counters ----
    [[nodiscard]] std::uint32_t arc_edges_at(Vert v) const { return vert_arc_edges[v.v]; }
    [[nodiscard]] std::uint32_t patch_faces_at(Vert v) const { return vert_patch_faces[v.v]; }
    [[nodiscard]] std::uint32_t patch_faces_at(Edge e) const { return edge_patch_faces[e.v]; }
    [[nodiscard]] bool on_arc(Vert v) const { return vert_arc_edges[v.v] > 0; }
    [[nodiscard]] bool on_patch(Vert v) const { return vert_patch_faces[v.v] > 0; }
    [[nodiscard]] bool on_patch(Edge e) const { return edge_patch_faces[e.v] > 0; }
    /// Cell whose open image contains v: its node, else its arc, else its patch, else its block.
    /// O(1) for nodes and block-interior vertices, O(star(v)) otherwise.
    [[nodiscard]] CellRef cell_of(const TetMesh& m, Vert v) const;
    /// Cell whose open image contains e: its arc, else its patch, else its block. O(ring(e)).
    [[nodiscard]] CellRef cell_of(const TetMesh& m, Edge e) const;

    // ---- anchors and forward images (walked from the anchors; results go to caller buffers) ----
    [[nodiscard]] Vert node_vert(Node n) const { return node_vert_[n.v]; }
    [[nodiscard]] Edge arc_first(Arc a) const { return arc_first_[a.v]; }
    [[nodiscard]] Edge arc_last(Arc a) const { return arc_last_[a.v]; }
    [[nodiscard]] HalfFace patch_anchor(Patch p) const { return patch_anchor_[p.v]; }
    [[nodiscard]] Tet block_anchor(Block b) const { return block_anchor_[b.v]; }
    /// The edges of arc a in order from arc_node[a][0] to arc_node[a][1], and the n+1 vertices.
    /// Returns false (with what was walked) if the walk leaves the arc's structure (invalid embedding).
    /// O(length · vertex valence).
    bool arc_path(const TetMesh& m, Arc a, std::vector<Edge>& edges, std::vector<Vert>& verts) const;
    /// The half-faces of halfpatch 2p+0, flooded from the anchor across edges within the patch. O(|p|).
    void patch_halffaces(const TetMesh& m, Patch p, std::vector<HalfFace>& out) const;
    /// The tets of block b, flooded from the anchor across non-patch faces. O(|b|).
    void block_tets(const TetMesh& m, Block b, std::vector<Tet>& out) const;

    // ---- MeshListener ----
    void on_change(const TetMesh& m, const MeshDelta& d) override;
    void on_compact(const TetMesh& m, const Compaction& c) override;
    bool allow_collapse(const TetMesh& m, Edge e, Vert from, Vert to) override;
    /// Lets the next collapse of e from `from` move a node vertex (a node merge, engine/shift
    /// node_merge, which checked the cell rules itself); the no-merge and link rules still apply.
    /// The permission lasts until clear_node_merge() or another permit.
    void permit_node_merge(Edge e, Vert from) {
        merge_edge_ = e;
        merge_from_ = from;
    }
    void clear_node_merge() { merge_edge_ = Edge{}, merge_from_ = Vert{}; }
    /// The cell rules of allow_collapse that need no star, for callers that try several collapses of one
    /// vertex (de-refinement): `from` may not move at all (a node), only along an arc edge (an arc
    /// vertex), only along a patch edge on no arc (a patch vertex), or anywhere (a block vertex).
    /// `merge`: the edge permit_node_merge lets `from` collapse along whatever its cells. O(1).
    struct MoveRule {
        enum Kind : std::uint8_t { nowhere, along_arc, in_patch, anywhere } kind = anywhere;
        Edge merge;
    };
    [[nodiscard]] MoveRule move_rule(Vert from) const {
        MoveRule r;
        if (from == merge_from_) r.merge = merge_edge_;
        r.kind = tags_.vert[from.v] != NONE    ? MoveRule::nowhere
                 : vert_arc_edges[from.v] > 0   ? MoveRule::along_arc
                 : vert_patch_faces[from.v] > 0 ? MoveRule::in_patch
                                                : MoveRule::anywhere;
        return r;
    }
    /// Whether rule r of e's end `from` lets a collapse move `from` along e. allow_collapse(e, from)
    /// refuses whenever this does (it also checks, on the star, that the arc or patch is the only one at
    /// `from`, and the merge rules). O(1).
    [[nodiscard]] bool admits(const MoveRule& r, Edge e) const {
        if (e == r.merge) return true;
        switch (r.kind) {
            case MoveRule::nowhere: return false;
            case MoveRule::along_arc: return tags_.edge[e.v] != NONE;
            case MoveRule::in_patch: return tags_.edge[e.v] == NONE && edge_patch_faces[e.v] > 0;
            case MoveRule::anywhere: return true;
        }
        return false;
    }
    /// A flip keeps the embedding when its cavity lies in the image of one block: every cavity tet in the
    /// same block, no face between two cavity tets in a patch, and the removed edge (3-2) in no arc and
    /// no patch. The new inner faces and edge then lie in that block's open image too.
    bool allow_flip(const TetMesh& m, std::span<const Tet> tets, Edge removed) override;

    /// The complex this embeds.
    [[nodiscard]] const Complex& complex() const { return *cx_; }

    // Counters are public for the checker and mutation tests; the listener keeps them in sync.
    std::vector<std::uint32_t> vert_arc_edges, vert_patch_faces, edge_patch_faces;

private:
    void fit_mesh(const TetMesh& m);
    /// The edge of arc a at its end node `end` (0 or 1), skipping `exclude` (a loop's other end). O(star).
    [[nodiscard]] Edge arc_end_edge(const TetMesh& m, Arc a, int end, Edge exclude) const;
    /// The half-face next to h across the face's edge k (vertices k, k+1 of the face) that faces the same
    /// side, i.e. the first face with any halfpatch met rotating about the edge through h's side.
    [[nodiscard]] HalfFace next_on_side(const TetMesh& m, HalfFace h, int k) const;
    void note_lost_anchors(const MeshDelta& d);
    void update_collapse_counters(const TetMesh& m, const MeshDelta& d);
    void update_split_counters(const TetMesh& m, const MeshDelta& d);
    void repair_split_anchors(const TetMesh& m, const MeshDelta& d);
    void repair_collapse_anchors(const TetMesh& m, const MeshDelta& d);
    void on_flip(const TetMesh& m, const MeshDelta& d);

    const Complex* cx_;
    TagChannels tags_;
    std::vector<Vert> node_vert_;
    std::vector<Edge> arc_first_, arc_last_;
    std::vector<HalfFace> patch_anchor_;
    std::vector<Tet> block_anchor_;
    // anchors lost by the current delta (filled before the tags change)
    std::vector<std::uint32_t> lost_arc_, lost_patch_, lost_block_;
    mutable std::vector<Tet> star_;
    Edge merge_edge_;  ///< permit_node_merge
    Vert merge_from_;
    mutable std::vector<RingTet> ring_;
    mutable std::vector<Edge> edges_;
    mutable EpochSet seen_;
};

}  // namespace hexc
