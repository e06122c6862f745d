#include "io/hexmesh_out.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "core/str.hpp"
#include "io/atomic_file.hpp"
#include "io/text_out.hpp"
#include "io/vtu_xml.hpp"

namespace hexc::io {

namespace {

/// The six faces of a VTK hex with right-hand normals pointing OUT of the hex.
constexpr std::array<std::array<int, 4>, 6> kFaceOut{
    {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};

/// The quads written besides the hexes: those of boundary and feature patches.
std::vector<std::size_t> tagged_quads(const hex::HexMesh& h) {
    std::vector<std::size_t> out;
    for (std::size_t q = 0; q < h.quads.size(); ++q)
        if (h.quad_flags[q] & (flag_boundary | flag_feature)) out.push_back(q);
    return out;
}

void point(TextOut& out, const Vec3& p) { out << p[0] << " " << p[1] << " " << p[2]; }

}  // namespace

void write_hex_medit(std::ostream& os, const hex::HexMesh& h) {
    TextOut out(os);
    out << "MeshVersionFormatted 2\nDimension 3\nVertices\n" << h.n_verts() << "\n";
    for (std::uint32_t v = 0; v < h.n_verts(); ++v) {
        point(out, h.pos[v]);
        out << " " << int{h.vert_flags[v]} << "\n";
    }
    const auto quads = tagged_quads(h);
    out << "Quadrilaterals\n" << quads.size() << "\n";
    for (const std::size_t q : quads) {
        for (const std::uint32_t v : h.quads[q]) out << v + 1 << " ";
        out << h.quad_patch[q].v + 1 << "\n";
    }
    out << "Hexahedra\n" << h.n_hexes() << "\n";
    for (std::size_t i = 0; i < h.hexes.size(); ++i) {
        for (const std::uint32_t v : h.hexes[i]) out << v + 1 << " ";
        out << h.hex_block[i].v + 1 << "\n";
    }
    out << "End\n";
    out.flush();
}

void write_hex_vtu(std::ostream& os, const hex::HexMesh& h) {
    using namespace vtu_xml;
    const auto quads = tagged_quads(h);
    const std::size_t n_cells = h.hexes.size() + quads.size();
    TextOut out(os);
    out << "<?xml version=\"1.0\"?>\n"
        << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
        << "  <UnstructuredGrid>\n"
        << "    <Piece NumberOfPoints=\"" << h.n_verts() << "\" NumberOfCells=\"" << n_cells << "\">\n"
        << "      <PointData>\n";
    open_array(out, "Int32", "cell_dim");
    for (const auto d : h.vert_dim) out << "          " << int{d} << "\n";
    close_array(out);
    open_array(out, "Int32", "cell");
    for (const auto c : h.vert_cell) out << "          " << (c == NONE ? -1 : static_cast<std::int64_t>(c)) << "\n";
    close_array(out);
    open_array(out, "Int32", "boundary");
    for (const auto f : h.vert_flags) out << "          " << ((f & flag_boundary) ? 1 : 0) << "\n";
    close_array(out);
    open_array(out, "Int32", "feature");
    for (const auto f : h.vert_flags) out << "          " << ((f & flag_feature) ? 1 : 0) << "\n";
    close_array(out);
    out << "      </PointData>\n      <CellData>\n";
    auto cell_ints = [&](const char* name, auto hex_value, auto quad_value) {
        open_array(out, "Int32", name);
        for (std::size_t i = 0; i < h.hexes.size(); ++i) out << "          " << hex_value(i) << "\n";
        for (const std::size_t q : quads) out << "          " << quad_value(q) << "\n";
        close_array(out);
    };
    cell_ints("dim", [](std::size_t) { return 3; }, [](std::size_t) { return 2; });
    cell_ints("block", [&](std::size_t i) { return static_cast<std::int64_t>(h.hex_block[i].v); },
              [](std::size_t) { return -1; });
    cell_ints("patch", [](std::size_t) { return -1; },
              [&](std::size_t q) { return static_cast<std::int64_t>(h.quad_patch[q].v); });
    cell_ints("boundary", [](std::size_t) { return 0; },
              [&](std::size_t q) { return (h.quad_flags[q] & flag_boundary) ? 1 : 0; });
    cell_ints("feature", [](std::size_t) { return 0; },
              [&](std::size_t q) { return (h.quad_flags[q] & flag_feature) ? 1 : 0; });
    open_array(out, "Float64", "scaled_jacobian");
    for (const auto& x : h.hexes) {
        std::array<Vec3, 8> p;
        for (int c = 0; c < 8; ++c) p[c] = h.pos[x[c]];
        out << "          " << hex::scaled_jacobian(p) << "\n";
    }
    for (std::size_t i = 0; i < quads.size(); ++i) out << "          0\n";
    close_array(out);
    out << "      </CellData>\n      <Points>\n";
    open_array(out, "Float64", "", 3);
    for (const Vec3& p : h.pos) {
        out << "          ";
        point(out, p);
        out << "\n";
    }
    close_array(out);
    out << "      </Points>\n      <Cells>\n";
    open_array(out, "Int64", "connectivity");
    for (const auto& x : h.hexes) {
        out << "         ";
        for (const std::uint32_t v : x) out << " " << v;
        out << "\n";
    }
    for (const std::size_t q : quads) {
        out << "         ";
        for (const std::uint32_t v : h.quads[q]) out << " " << v;
        out << "\n";
    }
    close_array(out);
    open_array(out, "Int64", "offsets");
    std::uint64_t off = 0;
    for (std::size_t i = 0; i < h.hexes.size(); ++i) out << "          " << (off += 8) << "\n";
    for (std::size_t i = 0; i < quads.size(); ++i) out << "          " << (off += 4) << "\n";
    close_array(out);
    open_array(out, "UInt8", "types");
    for (std::size_t i = 0; i < h.hexes.size(); ++i) out << "          12\n";  // VTK_HEXAHEDRON
    for (std::size_t i = 0; i < quads.size(); ++i) out << "          9\n";    // VTK_QUAD
    close_array(out);
    out << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    out.flush();
}

void write_hex_ovm(std::ostream& os, const hex::HexMesh& h) {
    // edges and faces numbered by first appearance over the hexes in order (deterministic)
    using EdgeKey = std::array<std::uint32_t, 2>;
    using FaceKey = std::array<std::uint32_t, 4>;
    std::vector<std::pair<EdgeKey, std::uint32_t>> edge_index;   // sorted key -> id
    std::vector<std::pair<FaceKey, std::uint32_t>> face_index;
    std::vector<EdgeKey> edges;                                  // id -> (from, to) as first seen
    std::vector<std::array<std::uint32_t, 4>> faces;             // id -> vertex cycle as first seen
    // pass 1: collect unique keys with first-seen order
    struct FaceUse {
        FaceKey sorted;
        std::array<std::uint32_t, 4> cycle;
        std::uint64_t order;
    };
    std::vector<FaceUse> uses;
    uses.reserve(6 * h.hexes.size());
    for (const auto& x : h.hexes)
        for (const auto& f : kFaceOut) {
            FaceUse u{{}, {x[f[0]], x[f[1]], x[f[2]], x[f[3]]}, uses.size()};
            u.sorted = u.cycle;
            std::sort(u.sorted.begin(), u.sorted.end());
            uses.push_back(u);
        }
    std::vector<FaceUse> by_key = uses;
    std::stable_sort(by_key.begin(), by_key.end(), [](const FaceUse& a, const FaceUse& b) { return a.sorted < b.sorted; });
    // face id = rank of first use; keep the first-seen cycle as the face's orientation
    std::vector<std::uint64_t> first_orders;
    for (std::size_t i = 0; i < by_key.size(); ++i)
        if (i == 0 || by_key[i].sorted != by_key[i - 1].sorted) first_orders.push_back(by_key[i].order);
    std::sort(first_orders.begin(), first_orders.end());
    for (const std::uint64_t o : first_orders) faces.push_back(uses[o].cycle);
    for (std::uint32_t f = 0; f < faces.size(); ++f) {
        FaceKey k = faces[f];
        std::sort(k.begin(), k.end());
        face_index.push_back({k, f});
    }
    std::sort(face_index.begin(), face_index.end());
    // edges by first appearance along the faces
    std::vector<std::pair<EdgeKey, std::uint64_t>> edge_uses;
    for (const auto& c : faces)
        for (int i = 0; i < 4; ++i) edge_uses.push_back({{std::min(c[i], c[(i + 1) % 4]), std::max(c[i], c[(i + 1) % 4])}, edge_uses.size()});
    {
        auto sorted = edge_uses;
        std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        std::vector<std::uint64_t> firsts;
        for (std::size_t i = 0; i < sorted.size(); ++i)
            if (i == 0 || sorted[i].first != sorted[i - 1].first) firsts.push_back(sorted[i].second);
        std::sort(firsts.begin(), firsts.end());
        for (const std::uint64_t o : firsts) {
            const std::size_t f = o / 4, i = o % 4;
            edges.push_back({faces[f][i], faces[f][(i + 1) % 4]});
        }
        for (std::uint32_t e = 0; e < edges.size(); ++e)
            edge_index.push_back({{std::min(edges[e][0], edges[e][1]), std::max(edges[e][0], edges[e][1])}, e});
        std::sort(edge_index.begin(), edge_index.end());
    }
    auto halfedge = [&](std::uint32_t a, std::uint32_t b) {
        const EdgeKey k{std::min(a, b), std::max(a, b)};
        const auto it = std::lower_bound(edge_index.begin(), edge_index.end(), std::make_pair(k, 0u));
        const std::uint32_t e = it->second;
        return 2 * e + (edges[e][0] == a ? 0 : 1);
    };
    TextOut out(os);
    out << "OVM ASCII\nVertices\n" << h.n_verts() << "\n";
    for (const Vec3& p : h.pos) {
        point(out, p);
        out << "\n";
    }
    out << "Edges\n" << edges.size() << "\n";
    for (const auto& e : edges) out << e[0] << " " << e[1] << "\n";
    out << "Faces\n" << faces.size() << "\n";
    for (const auto& c : faces) {
        out << "4";
        for (int i = 0; i < 4; ++i) out << " " << halfedge(c[i], c[(i + 1) % 4]);
        out << "\n";
    }
    out << "Polyhedra\n" << h.n_hexes() << "\n";
    for (const auto& x : h.hexes) {
        out << "6";
        for (const auto& f : kFaceOut) {
            const std::array<std::uint32_t, 4> cyc{x[f[0]], x[f[1]], x[f[2]], x[f[3]]};
            FaceKey k = cyc;
            std::sort(k.begin(), k.end());
            const auto it = std::lower_bound(face_index.begin(), face_index.end(), std::make_pair(k, 0u));
            const std::uint32_t fid = it->second;
            // same cyclic orientation as the outward cycle? OVM wants the half-face pointing inward
            const auto& c = faces[fid];
            const std::size_t s = static_cast<std::size_t>(std::find(c.begin(), c.end(), cyc[0]) - c.begin());
            const bool same = c[(s + 1) % 4] == cyc[1];
            out << " " << 2 * fid + (same ? 1 : 0);
        }
        out << "\n";
    }
    out.flush();
}

void write_hex_mesh(const std::filesystem::path& path, const hex::HexMesh& h) {
    const std::string ext = path.extension().string();
    void (*writer)(std::ostream&, const hex::HexMesh&) = nullptr;
    if (ext == ".mesh") writer = write_hex_medit;
    if (ext == ".vtu") writer = write_hex_vtu;
    if (ext == ".ovm") writer = write_hex_ovm;
    if (!writer)
        throw std::invalid_argument(str("write_hex_mesh: unknown output format '", ext, "' of ", path.string(),
                                        ": expected .mesh, .vtu or .ovm"));
    write_file_atomically(path, [&](std::ostream& os) { writer(os, h); });
}

}  // namespace hexc::io
