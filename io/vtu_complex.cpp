#include "vtu_complex.hpp"

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "atomic_file.hpp"
#include "core/str.hpp"
#include "text_out.hpp"
#include "vtu_xml.hpp"

namespace hexc::io {

namespace {

using namespace vtu_xml;

constexpr std::uint8_t vtk_vertex = 1, vtk_line = 3, vtk_triangle = 5, vtk_tetra = 10;

struct Cell {
    std::int32_t dim;
    std::int32_t cell;      ///< complex cell id, -1 for none
    std::uint32_t mesh_id;  ///< tet, half-face, edge or vertex id
    std::int32_t length;    ///< arc_length for dim 1, else -1
    std::int32_t zero;
    std::uint8_t n;                  ///< corners used in v
    std::array<std::uint32_t, 4> v;  ///< corners, already renumbered
};

[[nodiscard]] std::int32_t as_int(std::uint32_t id) {
    return id == NONE ? -1 : static_cast<std::int32_t>(id);
}

/// Sum of the lengths of halfarcs, or -1 if one is unset or not an arc id.
template <class Range>
[[nodiscard]] std::int64_t sum(const Complex& cx, const Range& halfarcs) {
    std::int64_t s = 0;
    for (const HalfArc h : halfarcs) {
        if (h.arc().v >= cx.n_arcs() || cx.arc_length[h.arc().v] < 0) return -1;
        s += cx.arc_length[h.arc().v];
    }
    return s;
}

/// Whether patch_side can be trusted: 4 distinct begins in cyclic order into a non-empty cycle.
[[nodiscard]] bool sides_ok(const Complex& cx, Patch p) {
    const std::size_t n = cx.patch_arcs[p.v].size();
    const auto& b = cx.patch_side_begin[p.v];
    bool ok = n > 0;
    for (int k = 0; k < 4 && ok; ++k) ok = b[k] < n;
    for (int k = 1; k < 4 && ok; ++k) ok = (b[k] + n - b[0]) % n > (b[k - 1] + n - b[0]) % n;
    return ok;
}

/// Per-cell zero flags (1: zero extent under the quantization). Unset lengths or broken tables give 0.
struct ZeroFlags {
    std::vector<std::int32_t> arc, patch, block;
};

ZeroFlags zero_flags(const Complex& cx) {
    ZeroFlags z;
    z.arc.assign(cx.n_arcs(), 0);
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) z.arc[a] = cx.arc_length[a] == 0;
    z.patch.assign(cx.n_patches(), 0);
    for (std::uint32_t p = 0; p < cx.n_patches() && p < cx.patch_side_begin.size(); ++p)
        if (sides_ok(cx, Patch{p}))
            for (int k = 0; k < 4; ++k) z.patch[p] = z.patch[p] || sum(cx, cx.patch_side(Patch{p}, k)) == 0;
    z.block.assign(cx.n_blocks(), 0);
    for (std::uint32_t b = 0; b < cx.n_blocks() && b < cx.block_frame.size(); ++b)
        for (const auto& run : cx.block_frame[b].edge_arcs)
            z.block[b] = z.block[b] || (!run.empty() && sum(cx, run) == 0);
    return z;
}

[[nodiscard]] std::int32_t flag(const std::vector<std::int32_t>& f, std::uint32_t id) {
    return id < f.size() ? f[id] : 0;
}

struct Grid {
    std::vector<Vert> verts;
    std::vector<std::uint32_t> vert_new;
    std::vector<Cell> cells;
};

/// Every live element in the four layers, after checking the input. Throws std::invalid_argument.
Grid collect(const TetMesh& m, const Complex& cx, const Embedding& emb) {
    if (&emb.complex() != &cx)
        throw std::invalid_argument("write_complex_vtu: the embedding does not embed this complex");
    if (cx.arc_length.size() != cx.n_arcs())
        throw std::invalid_argument("write_complex_vtu: arc_length has the wrong size");
    Grid g;
    g.vert_new.assign(m.vert_capacity(), NONE);
    for (std::uint32_t i = 0; i < m.vert_capacity(); ++i)
        if (m.alive(Vert{i})) {
            g.vert_new[i] = static_cast<std::uint32_t>(g.verts.size());
            g.verts.push_back(Vert{i});
        }
    const ZeroFlags z = zero_flags(cx);
    const auto nv = [&](Vert v) { return g.vert_new[v.v]; };
    for (std::uint32_t i = 0; i < m.tet_capacity(); ++i) {
        const Tet t{i};
        if (!m.alive(t)) continue;
        for (int c = 0; c < 4; ++c)
            if (!m.alive(m.vert(t, c)))
                throw std::invalid_argument(
                    str("write_complex_vtu: tet ", i, " corner ", c, ": vertex ", m.vert(t, c).v, " is not alive"));
        const Block b = emb.block_of(t);
        g.cells.push_back({3,
                           as_int(b.v),
                           i,
                           -1,
                           flag(z.block, b.v),
                           4,
                           {nv(m.vert(t, 0)), nv(m.vert(t, 1)), nv(m.vert(t, 2)), nv(m.vert(t, 3))}});
    }
    for (std::uint32_t i = 0; i < 4 * m.tet_capacity(); ++i) {
        const HalfFace h{i};
        const HalfPatch hp = emb.halfpatch_of(h);
        if (!m.alive(tet_of(h)) || hp.v == NONE || hp.side() != 0) continue;
        const auto f = m.hf_verts(h);
        g.cells.push_back(
            {2, as_int(hp.patch().v), i, -1, flag(z.patch, hp.patch().v), 3, {nv(f[0]), nv(f[1]), nv(f[2]), 0}});
    }
    for (std::uint32_t i = 0; i < m.edge_capacity(); ++i) {
        const Edge e{i};
        const Arc a = emb.arc_of(e);
        if (!m.alive(e) || !a.valid()) continue;
        const std::int32_t len = a.v < cx.n_arcs() ? cx.arc_length[a.v] : -1;
        g.cells.push_back(
            {1, as_int(a.v), i, len, flag(z.arc, a.v), 2, {nv(m.edge_v(e, 0)), nv(m.edge_v(e, 1)), 0, 0}});
    }
    for (const Vert v : g.verts) {
        const Node n = emb.node_of(v);
        if (n.valid()) g.cells.push_back({0, as_int(n.v), v.v, -1, 0, 1, {nv(v), 0, 0, 0}});
    }
    return g;
}

/// One Int32 cell array, from a member of Cell.
void cell_array(TextOut& out, const Grid& g, std::string_view name, std::int32_t Cell::*field) {
    open_array(out, "Int32", name);
    for (const Cell& c : g.cells) out << "          " << c.*field << "\n";
    close_array(out);
}

void write_grid(std::ostream& os, const TetMesh& m, const Grid& g) {
    TextOut out(os);
    out << "<?xml version=\"1.0\"?>\n"
        << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
        << "  <UnstructuredGrid>\n"
        << "    <Piece NumberOfPoints=\"" << g.verts.size() << "\" NumberOfCells=\"" << g.cells.size() << "\">\n"
        << "      <PointData>\n";
    open_array(out, "UInt32", "vert_id");
    for (const Vert v : g.verts) out << "          " << v.v << "\n";
    close_array(out);
    out << "      </PointData>\n      <CellData>\n";
    cell_array(out, g, "dim", &Cell::dim);
    cell_array(out, g, "cell", &Cell::cell);
    open_array(out, "UInt32", "mesh_id");
    for (const Cell& c : g.cells) out << "          " << c.mesh_id << "\n";
    close_array(out);
    cell_array(out, g, "length", &Cell::length);
    cell_array(out, g, "zero", &Cell::zero);
    out << "      </CellData>\n      <Points>\n";
    open_array(out, "Float64", "", 3);
    for (const Vert v : g.verts) {
        const Vec3& p = m.pos(v);
        out << "          " << p[0] << " " << p[1] << " " << p[2] << "\n";
    }
    close_array(out);
    out << "      </Points>\n      <Cells>\n";
    open_array(out, "Int64", "connectivity");
    for (const Cell& c : g.cells) {
        out << "         ";
        for (int k = 0; k < c.n; ++k) out << " " << c.v[static_cast<std::size_t>(k)];
        out << "\n";
    }
    close_array(out);
    open_array(out, "Int64", "offsets");
    std::uint64_t off = 0;
    for (const Cell& c : g.cells) out << "          " << (off += c.n) << "\n";
    close_array(out);
    open_array(out, "UInt8", "types");
    constexpr std::array<std::uint8_t, 4> type_of_dim{vtk_vertex, vtk_line, vtk_triangle, vtk_tetra};
    for (const Cell& c : g.cells) out << "          " << int{type_of_dim[static_cast<std::size_t>(c.dim)]} << "\n";
    close_array(out);
    out << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    out.flush();
}

}  // namespace

void write_complex_vtu(std::ostream& os, const TetMesh& m, const Complex& cx, const Embedding& emb) {
    write_grid(os, m, collect(m, cx, emb));
}

void write_complex_vtu(const std::filesystem::path& path, const TetMesh& m, const Complex& cx, const Embedding& emb) {
    const Grid g = collect(m, cx, emb);  // validate before the file system is touched
    write_file_atomically(path, [&](std::ostream& os) { write_grid(os, m, g); });
}

}  // namespace hexc::io
