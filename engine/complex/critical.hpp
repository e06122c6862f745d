#pragma once
/// Critical entities (paper App. B, with the definitions of Brückler et al. 2022a it extends; REFERENCE-NOTES
/// §2.7): the cells a quantization must keep separated and the collapses must not move. mark_critical sets
/// flag_critical on
///   patches: boundary or feature patches (their connected sets are the critical regions);
///   arcs:    singular or feature arcs (critical links), and boundary creases — arcs where two boundary
///            patches with different outward normals meet, compared in one block frame through the
///            patch rotations (the convex and concave edges of the domain, which the reference marks
///            singular);
///   nodes:   feature nodes; nodes where the number of singular-or-crease arcs is neither 0 nor 2 (branch
///            points, domain corners); semi-feature singular branches: nodes with two feature arcs and
///            further non-feature singular arcs, and nodes with no feature arc, two singular arcs, one of
///            them on no feature patch, and some feature patch at the node (a singular curve leaving a
///            feature surface).
/// Other flags are left as they are. Pre: the patch sides' directions (patch_side_dir) and the patch
/// rotations between block frames (patch_rotation) are set.
#include "complex/complex.hpp"

namespace hexc {

/// Cost: O(cells + cycle lengths).
void mark_critical(Complex& cx);

}  // namespace hexc
