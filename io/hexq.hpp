#pragma once
/// Reader and writer of `.hexq` quantization files: one integer length per arc, each arc named by its
/// vertex path in the tet mesh, so a quantization computed elsewhere (the reference quantizations in
/// shared/data/reference-quantizations) can be put on our own complex without sharing arc ids.
///
///   hexq 1
///   <number of arcs>
///   <integer length> <n> <v0> <v1> ... <v(n-1)>     one line per arc
///
/// v0 ... v(n-1) are 0-based vertex ids of the tet mesh, the ordered path of the arc from one end node to
/// the other (either direction). Like the .hexex reader the grammar is line-oriented: one record per line,
/// blank lines skipped, '\r' is whitespace. Errors are io::ParseError "file:line: message".
///
/// Reading is two steps: parse_hexq checks the syntax alone (no model needed); apply_hexq matches every
/// record to an arc of the embedded complex and sets arc_length. read_hexq does both.
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "complex/complex.hpp"
#include "complex/embedding.hpp"
#include "io/hexex.hpp"  // ParseError
#include "mesh/tet_mesh.hpp"

namespace hexc::io {

struct HexqRecord {
    std::int32_t length = 0;  ///< non-negative
    std::vector<Vert> path;   ///< at least 2 vertices
    std::size_t line = 0;     ///< 1-based line of the record
};

struct HexqFile {
    std::string name;            ///< for messages
    std::size_t count_line = 0;  ///< line of the arc count
    std::vector<HexqRecord> arcs;
};

/// Parses .hexq text; `name` is the file name used in messages.
/// Throws ParseError naming the line for: a missing or bad header ("hexq 1"), a count that is not a
/// non-negative integer, a truncated file (fewer records than the count: the line after the last), a
/// record with the wrong number of tokens (2 + n), a length that is not an integer, negative, or beyond
/// int32, n < 2, a vertex token that is not a 32-bit non-negative integer, and trailing content.
/// Cost: O(file size).
[[nodiscard]] HexqFile parse_hexq(std::string_view text, const std::string& name = "<memory>");

/// Checks the records against the mesh alone: every vertex is a live vertex, consecutive vertices are
/// joined by a mesh edge. Throws ParseError naming the record's line. Cost: O(Σ n · vertex valence).
void check_hexq_paths(const HexqFile& f, const TetMesh& m);

/// Matches each record to the arc of `emb` it traces and sets cx.arc_length for every arc.
/// Pre: emb embeds cx in m (checked: std::invalid_argument otherwise) and its anchors are current.
/// Throws ParseError (check_hexq_paths' errors first) for: a count different from cx.n_arcs() (at the
/// count line), an edge of the path on no arc or on a different arc than the path's first edge ("not an
/// arc"), a path that is not the whole arc — an edge repeated, a different edge count, or ends that are
/// not the arc's node vertices ("partial arc") — and an arc given twice.
/// Post: on success every arc got its length from exactly one record; on failure cx is untouched.
/// Cost: O(E + Σ n · vertex valence).
void apply_hexq(const HexqFile& f, const TetMesh& m, const Embedding& emb, Complex& cx);

/// parse_hexq + apply_hexq on the file at `path` (an unreadable file: ParseError at line 0).
void read_hexq(const std::filesystem::path& path, const TetMesh& m, const Embedding& emb, Complex& cx);

/// Writes cx's quantization: for every arc in id order its length and Embedding::arc_path's vertices
/// (arc_node[a][0] to arc_node[a][1]). Output reads back (apply_hexq) to the same arc_length.
/// Pre: checked; throws std::invalid_argument before writing anything if emb does not embed cx, an arc's
/// path cannot be walked (invalid embedding), or a length is unset or negative.
void write_hexq(std::ostream& os, const TetMesh& m, const Embedding& emb, const Complex& cx);

/// Writes atomically (io/atomic_file.hpp): on failure std::runtime_error naming `path`, file untouched;
/// invalid input throws std::invalid_argument without touching the file system.
void write_hexq(const std::filesystem::path& path, const TetMesh& m, const Embedding& emb, const Complex& cx);

}  // namespace hexc::io
