#pragma once
/// Reader and writer of the .hexex family: the seamless map of the MC3D samples (`*_MC.hexex`, with motorcycle
/// complex walls) and plain libHexEx `.hexex` files (no walls). Grammar: REFERENCE-NOTES.md section 1.
///
///   NV                       then NV lines  x y z
///   NT                       then NT lines  i0 i1 i2 i3  u0 v0 w0  u1 v1 w1  u2 v2 w2  u3 v3 w3
///   [NW                      then NW lines  a b c dist]          walls: optional
///   [FV FE FF                then FV lines v, FE lines a b, FF lines a b c]   features: optional
///
/// The reader is line-oriented: one record per line (blank lines are skipped, '\r' is whitespace). That is
/// the layout every known writer produces, and it is what lets the reader tell the optional sections apart
/// from the content alone: after the tets, a line with one integer is the wall count, a line with three
/// integers is the feature count line, and the end of the file means neither. (The reference reader uses
/// `>>` and needs a command-line flag to know whether walls follow; without it, it parses walls as
/// features.) A record spread over several lines, accepted by `>>`, is rejected here with its line.
///
/// Parameter tokens are decimal doubles or GMP rationals `[-]num/den` of any length (the samples have up to
/// 365-bit numerators). Rationals are canonicalized and rounded to the nearest double (ties to even) for
/// mesh.tet_uvw; the exact values are kept beside them in HexexModel::exact_uvw (a decimal token's exact
/// value is its double's: every finite double is a rational) unless ReadOptions::keep_exact is off. The UVW
/// orientation test is exact on the rationals, not on the rounded doubles. The writer writes a parameter as
/// a rational exactly when its exact value is not its double, so our own output reads back to the same
/// exact model, byte for byte.
#include <gmpxx.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/exact.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc::io {

/// Invalid .hexex input. what() is "file:line: message" (line is 1-based; the line just past the last one
/// for a truncated file).
struct ParseError : std::runtime_error {
    std::string file;
    std::size_t line;
    ParseError(std::string file_, std::size_t line_, const std::string& message);
};

struct HexexModel {
    /// Built with TetMesh::from_arrays (OrientationPolicy::reject): vertex and tet ids are the file's
    /// indices, corners in file order; tet_uvw holds the per-tet-corner parameters (rationals rounded).
    TetMesh mesh;

    bool has_walls = false;                  ///< the file had a wall section (possibly "0")
    std::vector<std::array<Vert, 3>> walls;  ///< the wall triangles as given (order and orientation kept)
    /// wall_hf[i]: a half-face of the mesh face of walls[i]. It is the half-face whose vertex cycle (outward,
    /// core/local.hpp) equals the given triangle when that side's tet exists, else the only half-face.
    std::vector<HalfFace> wall_hf;
    std::vector<float> wall_dist;  ///< the motorcycle distance of each wall (REFERENCE-NOTES 1.1)

    bool has_features = false;  ///< the file had the "FV FE FF" line (possibly "0 0 0")
    std::vector<Vert> feature_verts;
    std::vector<Edge> feature_edges;
    std::vector<HalfFace> feature_faces;  ///< chosen like wall_hf

    /// 4 per tet, like mesh.tet_uvw, or empty (ReadOptions::keep_exact off, or a model built without exact
    /// values): the exact parameters, canonical. Invariant: mesh.tet_uvw[c][k] is the nearest double of
    /// exact_uvw[c][k] (write_hexex checks it). Memory: ~96 B per coordinate (32 B mpq + two limb
    /// allocations), ~1.15 kB per tet: ~6x the rest of the model (measured: BM_read_hexex model_B_per_tet).
    std::vector<Vec3Q> exact_uvw;
    [[nodiscard]] bool has_exact() const { return !exact_uvw.empty(); }

    /// 4 per tet: how many of the corner's 3 parameter tokens were rationals (0..3). For reports.
    std::vector<std::uint8_t> corner_rational;
    std::uint64_t n_rational_tokens = 0;  ///< sum of corner_rational
    /// Tets whose exact chart is positive but whose rounded (double) chart is flat or inverted.
    std::uint32_t n_tets_uvw_rounding_flat = 0;
};

/// What parse_hexex keeps.
struct ReadOptions {
    /// Keep the exact parameters (HexexModel::exact_uvw). Off: doubles only, ~8x less memory per tet; the
    /// UVW orientation test stays exact (it re-reads the tokens it needs).
    bool keep_exact = true;
};

/// A parameter token's value: a decimal token as the nearest double, a rational one exactly (canonical).
using ParamValue = std::variant<double, mpq_class>;

/// Parses one parameter token: a decimal number (std::from_chars grammar, e.g. "0", "-0.5", "1e-3") or a
/// rational "[-]digits/digits" with a non-zero denominator. Throws std::invalid_argument saying why
/// (not a number, zero denominator, not finite, outside the range of double).
[[nodiscard]] ParamValue parse_param_token(std::string_view token);

/// The double nearest to q, ties to even; subnormal results are rounded once, at their own precision;
/// ±inf when |q| rounds above DBL_MAX. (mpq_class::get_d truncates toward zero, an error of up to 1 ulp.)
/// Cost: one mpz division of ~max(bits(num), bits(den)) + 54 bits.
[[nodiscard]] double nearest_double(const mpq_class& q);

/// Whether the canonical q is exactly the double d (then writing d loses nothing). -0.0 equals 0.
/// Cost: O(1) limb operations; no allocation.
[[nodiscard]] bool equals_double(const mpq_class& q, double d);

/// Sign of det(q1-q0, q2-q0, q3-q0) of an exact chart whose nearest doubles are d (d[i][k] = nearest
/// double of q[i][k]): a filter on the doubles decides when it can (the error of the rounding and of det3
/// are bounded), else GMP. Pass exact_doubles = true when every q equals its d (then orient3d on d is
/// exact and q is not read). Cost: ~10 ns when the filter decides.
[[nodiscard]] int orient3d_chart(const std::array<Vec3, 4>& d, const std::array<const Vec3Q*, 4>& q,
                                 bool exact_doubles);

/// Parses .hexex text; `name` is the file name used in error messages.
/// Throws ParseError naming `name` and the line for: a truncated file or a section with fewer lines than
/// its count, a line with the wrong number of tokens, a token that is not a number (or not a non-negative
/// integer where an index or a count is expected), a non-finite number, a vertex index out of range or
/// repeated in a tet, a tet with zero or negative volume in XYZ or in UVW (exact), a vertex used by no
/// tet, a non-manifold or overlapping tet pair, a wall or feature face/edge that is not a mesh element,
/// and trailing content after the last section.
/// Cost: O(file size + T log T) plus GMP work for rationals that do not fit in 53 bits.
[[nodiscard]] HexexModel parse_hexex(std::string_view text, const std::string& name = "<memory>",
                                     const ReadOptions& options = {});

/// Reads the file at `path`; ParseError as parse_hexex (an unreadable file: line 0).
[[nodiscard]] HexexModel read_hexex(const std::filesystem::path& path, const ReadOptions& options = {});

/// Writes the model in the grammar above: positions with 17 significant digits, parameters as shortest
/// round-trip doubles — or, where exact_uvw holds a value that is not its double, as the canonical rational
/// "num/den" — the wall section iff has_walls (`walls` as given, dist as shortest round-trip float), and the
/// feature block always ("0 0 0" when empty, like the reference writer). Feature edges are written as
/// edge_vert, feature faces as the half-face's vertex cycle. Output of a read model reads back to the same
/// model (exact values included), and write(read(write(m))) == write(m) byte for byte. Without exact
/// values the output is decimal: rationals that are no double come back rounded.
/// Pre: checked; throws std::invalid_argument before writing anything if the mesh has dead elements or
/// free-list holes (compact() first), tet_uvw is not 4 per tet, exact_uvw is neither empty nor 4 per tet or
/// holds a value whose nearest double is not the tet_uvw entry, walls and wall_dist differ in size, a
/// feature id is not a live element, or a number is not finite.
/// Cost: O(file size); GMP work only for exact values that are not doubles.
void write_hexex(std::ostream& os, const HexexModel& model);

/// Writes atomically (io/atomic_file.hpp): on failure std::runtime_error naming `path`, file untouched.
void write_hexex(const std::filesystem::path& path, const HexexModel& model);

}  // namespace hexc::io
