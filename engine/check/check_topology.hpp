#pragma once
/// check_topology: the exhaustive, O(mesh) validator of TetMesh's invariants. Never called by the
/// operations; tests, fuzzers and `--check` call it after operations.
///
/// Rules (each violation names the rule and the element ids):
///   alive.count        live counts match n_tets/n_edges/n_verts
///   tet.vert           a live tet has 4 distinct live vertices
///   tet.edge           tet_edge[6t+k] is live and joins the tet's local vertices of edge k
///   edge.duplicate     no two live edges join the same pair of vertices
///   edge.used          every live edge is used by a live tet
///   vert.used          every live vertex is used by a live tet
///   adj.involution     tet_adj[tet_adj[h]] == h, between live tets
///   adj.triple         opposite half-faces have the same vertex triple in opposite orientation
///   adj.manifold       no face is shared by more than two tets (no unpaired duplicate triples)
///   edge.anchor        edge_hf[e] is a half-face of a live tet whose face contains e
///   vert.anchor        vert_hf[v] is a half-face of a live tet whose face contains v
///   tet.volume         every live tet has strictly positive volume (exact orientation)
///   free.list          the free lists hold exactly the dead ids, each once, and end
#include <string>
#include <vector>

#include "mesh/tet_mesh.hpp"

namespace hexc {

struct Violation {
    std::string rule;
    std::string detail;
};

struct CheckOptions {
    bool all = false;  ///< collect every violation instead of stopping at the first
};

/// Returns no violation when the mesh is valid.
[[nodiscard]] std::vector<Violation> check_topology(const TetMesh& m, CheckOptions opt = {});

/// "rule: detail" of the first violation, or "" when valid.
[[nodiscard]] std::string first_violation(const std::vector<Violation>& v);

}  // namespace hexc
