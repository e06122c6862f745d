#pragma once
/// write_vtu: a TetMesh as a VTK XML UnstructuredGrid (.vtu, ASCII), the format ParaView opens directly.
///
/// Only live elements are written, renumbered densely in increasing id order (the mesh is not touched,
/// unlike compact()). Every file carries cell data "tet_id" and point data "vert_id" (UInt32): the
/// original ids, so a picked cell in ParaView names the tet to look at in the engine. Cells are VTK_TETRA
/// (10) with the corners in TetMesh order; VTK's positive orientation (corner 3 on the side the
/// right-handed normal of (0, 1, 2) points to) is the engine's, so positive tets stay positive.
/// Doubles are written in shortest round-trip form, independent of the locale.
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "mesh/tet_mesh.hpp"

namespace hexc::io {

/// A named per-element array, indexed by *original* element id: entry [components * id + c] is component
/// c of element id. Entries of dead elements are ignored. The span must outlive the write call.
struct VtuField {
    std::string name;
    std::variant<std::span<const double>, std::span<const std::int32_t>> values;
    int components = 1;
};

struct VtuFields {
    std::vector<VtuField> cell;   ///< per tet: components * tet_capacity() entries
    std::vector<VtuField> point;  ///< per vertex: components * vert_capacity() entries
};

/// Writes the live part of m as .vtu to `os`.
/// Pre: none (checked). Throws std::invalid_argument, before writing anything, if a live tet has a dead
/// corner, a field has the wrong size, an empty or repeated name (or "tet_id" / "vert_id"), a name with a
/// control character, components < 1, or a non-finite double on a live element (VTK's ASCII reader cannot
/// parse nan or inf).
/// Cost: O(capacity + output size).
void write_vtu(std::ostream& os, const TetMesh& m, const VtuFields& fields = {});

/// Writes the .vtu to `path` atomically (io/atomic_file.hpp): on failure std::runtime_error naming `path`
/// and no file changed; invalid input throws std::invalid_argument without touching the file system.
void write_vtu(const std::filesystem::path& path, const TetMesh& m, const VtuFields& fields = {});

}  // namespace hexc::io
