#include "vtu.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string_view>
#include <type_traits>

#include "atomic_file.hpp"
#include "text_out.hpp"
#include "vtu_xml.hpp"
#include "core/str.hpp"

namespace hexc::io {

namespace {

using namespace vtu_xml;

constexpr int vtk_tetra = 10;

/// Live elements in increasing id order, and the old-to-new vertex map (NONE for dead vertices).
struct Numbering {
    std::vector<Vert> verts;
    std::vector<Tet> tets;
    std::vector<std::uint32_t> vert_new;
};

/// Post: every live tet's corners are live vertices (else std::invalid_argument). Cost O(capacity).
Numbering number_live(const TetMesh& m) {
    Numbering n;
    n.verts.reserve(m.n_verts());
    n.tets.reserve(m.n_tets());
    n.vert_new.assign(m.vert_capacity(), NONE);
    for (std::uint32_t i = 0; i < m.vert_capacity(); ++i)
        if (m.alive(Vert{i})) {
            n.vert_new[i] = static_cast<std::uint32_t>(n.verts.size());
            n.verts.push_back(Vert{i});
        }
    for (std::uint32_t i = 0; i < m.tet_capacity(); ++i) {
        const Tet t{i};
        if (!m.alive(t)) continue;
        for (int c = 0; c < 4; ++c)
            if (!m.alive(m.vert(t, c)))
                throw std::invalid_argument(str("write_vtu: tet ", i, " corner ", c, ": vertex ", m.vert(t, c).v, " is not alive"));
        n.tets.push_back(t);
    }
    return n;
}

/// Pre: ids are the live ids of the field's element kind. Throws std::invalid_argument naming the field.
void validate_fields(const std::vector<VtuField>& fields, const char* kind, const char* reserved,
                     std::size_t capacity, const auto& ids) {
    std::set<std::string_view> names{reserved};
    for (const VtuField& f : fields) {
        if (f.name.empty()) throw std::invalid_argument(str("write_vtu: a ", kind, " field has no name"));
        // XML 1.0 has no escape for control characters; a name is text for a GUI anyway.
        if (std::any_of(f.name.begin(), f.name.end(), [](char ch) { return static_cast<unsigned char>(ch) < 0x20; }))
            throw std::invalid_argument(str("write_vtu: ", kind, " field name '", f.name, "' has a control character"));
        if (!names.insert(f.name).second)
            throw std::invalid_argument(str("write_vtu: ", kind, " field name '", f.name, "' is used twice or reserved"));
        if (f.components < 1)
            throw std::invalid_argument(str("write_vtu: ", kind, " field '", f.name, "' has ", f.components, " components"));
        const auto nc = static_cast<std::size_t>(f.components);
        std::visit(
            [&](const auto& values) {
                if (values.size() != nc * capacity)
                    throw std::invalid_argument(str("write_vtu: ", kind, " field '", f.name, "' has ", values.size(),
                                                    " entries, expected ", nc, " x ", capacity));
                if constexpr (std::is_same_v<std::decay_t<decltype(values)>, std::span<const double>>) {
                    for (const auto id : ids)
                        for (std::size_t c = 0; c < nc; ++c)
                            if (!std::isfinite(values[nc * id.v + c]))
                                throw std::invalid_argument(str("write_vtu: ", kind, " field '", f.name, "' is not finite at ",
                                                                kind, " ", id.v, " component ", c));
                }
            },
            f.values);
    }
}

/// One DataArray holding, for each id in `ids`, the field's components on one line.
void write_field(TextOut& out, const VtuField& f, const auto& ids) {
    const auto nc = static_cast<std::size_t>(f.components);
    std::visit(
        [&](const auto& values) {
            using T = typename std::decay_t<decltype(values)>::value_type;
            open_array(out, std::is_same_v<T, double> ? "Float64" : "Int32", f.name, f.components);
            for (const auto id : ids) {
                out << "         ";
                for (std::size_t c = 0; c < nc; ++c) out << " " << values[nc * id.v + c];
                out << "\n";
            }
        },
        f.values);
    close_array(out);
}

void write_ids(TextOut& out, std::string_view name, const auto& ids) {
    open_array(out, "UInt32", name, 1);
    for (const auto id : ids) out << "          " << id.v << "\n";
    close_array(out);
}

/// The numbering of m, after checking m and every field. Throws std::invalid_argument.
Numbering prepare(const TetMesh& m, const VtuFields& fields) {
    Numbering n = number_live(m);
    validate_fields(fields.cell, "tet", "tet_id", m.tet_capacity(), n.tets);
    validate_fields(fields.point, "vertex", "vert_id", m.vert_capacity(), n.verts);
    return n;
}

/// Pre: n == prepare(m, fields).
void write_numbered(std::ostream& os, const TetMesh& m, const VtuFields& fields, const Numbering& n) {
    TextOut out(os);
    out << "<?xml version=\"1.0\"?>\n"
        << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
        << "  <UnstructuredGrid>\n"
        << "    <Piece NumberOfPoints=\"" << n.verts.size() << "\" NumberOfCells=\"" << n.tets.size() << "\">\n";
    // VTK's own order inside a Piece: PointData, CellData, Points, Cells.
    out << "      <PointData>\n";
    write_ids(out, "vert_id", n.verts);
    for (const VtuField& f : fields.point) write_field(out, f, n.verts);
    out << "      </PointData>\n      <CellData>\n";
    write_ids(out, "tet_id", n.tets);
    for (const VtuField& f : fields.cell) write_field(out, f, n.tets);
    out << "      </CellData>\n      <Points>\n";
    open_array(out, "Float64", "", 3);
    for (const Vert v : n.verts) {
        const Vec3& p = m.pos(v);
        out << "         ";
        for (int k = 0; k < 3; ++k) out << " " << p[k];
        out << "\n";
    }
    close_array(out);
    out << "      </Points>\n      <Cells>\n";
    open_array(out, "Int64", "connectivity", 1);
    for (const Tet t : n.tets) {
        out << "         ";
        for (int c = 0; c < 4; ++c) out << " " << n.vert_new[m.vert(t, c).v];
        out << "\n";
    }
    close_array(out);
    open_array(out, "Int64", "offsets", 1);
    for (std::size_t i = 1; i <= n.tets.size(); ++i) out << "          " << 4 * i << "\n";
    close_array(out);
    open_array(out, "UInt8", "types", 1);
    for (std::size_t i = 0; i < n.tets.size(); ++i) out << "          " << vtk_tetra << "\n";
    close_array(out);
    out << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    out.flush();
}

}  // namespace

void write_vtu(std::ostream& os, const TetMesh& m, const VtuFields& fields) {
    write_numbered(os, m, fields, prepare(m, fields));
}

void write_vtu(const std::filesystem::path& path, const TetMesh& m, const VtuFields& fields) {
    // Validate before the file system is touched, so invalid input is std::invalid_argument, not an I/O error.
    const Numbering n = prepare(m, fields);
    write_file_atomically(path, [&](std::ostream& os) { write_numbered(os, m, fields, n); });
}

}  // namespace hexc::io
