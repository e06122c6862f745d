#pragma once
/// Spatial sort of a TetMesh's store: vertices and tets renumbered along a Hilbert curve through the
/// bounding box, so that the tets of a star, their corners and their edges lie near each other in the
/// arrays (a local operation on a 10^5-tet mesh then touches fewer distinct cache lines).
///
/// An explicit step, not part of TetMesh::from_arrays: readers that promise the file's ids (io/hexex)
/// keep them; synth::tetgen_shape sorts by default (ShapeOptions::spatial_sort).
#include "mesh/tet_mesh.hpp"

namespace hexc {

/// Renumbers every live element: vertices by the Hilbert key of their position, tets by the key of
/// their centroid (ties by old id: deterministic), edges as from_arrays numbers them (sorted new vertex
/// pairs). Corner order (hence orientation) and per-corner charts are kept; free lists end empty. Tells
/// the listener through on_compact, like compact(). Returns the old-to-new maps (NONE for dead ids).
/// Cost O(T log T). Post: check_topology as before, n_* unchanged, capacity == count.
Compaction spatial_sort(TetMesh& m);

/// The 63-bit Hilbert key (21 bits per axis) of p in the box [lo, hi]; points outside are clamped.
[[nodiscard]] std::uint64_t hilbert_key(const Vec3& p, const Vec3& lo, const Vec3& hi);

}  // namespace hexc
