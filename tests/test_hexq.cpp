/// io/hexq (quantization files: round trip, every error class, the reference quantizations) and
/// io/vtu_complex (the complex as one .vtu), on the embedded Kuhn-grid fixture.
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/str.hpp"
#include "embedded_grid.hpp"
#include "io/hexex.hpp"
#include "io/hexq.hpp"
#include "io/vtu_complex.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;
using namespace hexc;
using namespace hexc::test_files;
using io::ParseError;

namespace {

/// One block of 2 x 1 x 1 coarse cells, 2 x 2 x 2 Kuhn cubes each: arcs of 2 edges, a patch per coarse face.
/// Lengths: arc a gets 1 + a % 3 (a quantization need not be valid for the file format).
std::unique_ptr<Model> model() {
    fixtures::GridSpec g;
    g.gx = 2;
    g.s = 2;
    auto md = fixtures::grid_model(g);
    for (std::uint32_t a = 0; a < md->cx.n_arcs(); ++a) md->cx.arc_length[a] = static_cast<std::int32_t>(1 + a % 3);
    return md;
}

std::string to_text(const Model& md) {
    std::ostringstream os;
    io::write_hexq(os, md.mesh, md.emb, md.cx);
    return os.str();
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

std::string join(const std::vector<std::string>& lines) {
    std::string s;
    for (const auto& l : lines) s += l + "\n";
    return s;
}

std::vector<std::uint32_t> ints(const std::string& line) {
    std::istringstream in(line);
    std::vector<std::uint32_t> v;
    for (long long x; in >> x;) v.push_back(static_cast<std::uint32_t>(x));
    return v;
}

std::string record(std::int64_t length, const std::vector<std::uint32_t>& path) {
    std::string s = str(length, " ", path.size());
    for (const auto v : path) s += str(" ", v);
    return s;
}

/// The error parse + apply throw for `text`, or "" when it is accepted; cx must stay untouched on error.
std::string error_of(Model& md, const std::string& text) {
    const auto before = md.cx.arc_length;
    try {
        io::apply_hexq(io::parse_hexq(text, "q.hexq"), md.mesh, md.emb, md.cx);
    } catch (const ParseError& e) {
        CHECK(md.cx.arc_length == before);
        CHECK(e.file == "q.hexq");
        CHECK(std::string(e.what()).starts_with(str("q.hexq:", e.line, ": ")));
        return e.what();
    }
    return "";
}

}  // namespace

TEST_CASE("hexq/round trip through text and file") {
    auto md = model();
    REQUIRE(md->cx.n_arcs() > 12);
    const auto lengths = md->cx.arc_length;
    const std::string text = to_text(*md);
    const auto lines = lines_of(text);
    REQUIRE(lines.size() == md->cx.n_arcs() + 2);
    CHECK(lines[0] == "hexq 1");
    CHECK(lines[1] == std::to_string(md->cx.n_arcs()));
    CHECK(ints(lines[2]).size() == 2 + 3);  // every arc spans 2 edges: 3 vertices

    for (auto& l : md->cx.arc_length) l = Complex::kUnset;
    io::apply_hexq(io::parse_hexq(text), md->mesh, md->emb, md->cx);
    CHECK(md->cx.arc_length == lengths);

    // either direction, any record order, blank lines and '\r' are accepted
    std::vector<std::string> rev{"hexq 1", "", lines[1] + "\r"};
    for (std::size_t i = lines.size() - 1; i >= 2; --i) {
        auto v = ints(lines[i]);
        std::reverse(v.begin() + 2, v.end());
        rev.push_back(record(v[0], {v.begin() + 2, v.end()}) + (i % 2 ? "  \r" : ""));
    }
    for (auto& l : md->cx.arc_length) l = Complex::kUnset;
    io::apply_hexq(io::parse_hexq(join(rev) + "\n\n"), md->mesh, md->emb, md->cx);
    CHECK(md->cx.arc_length == lengths);

    TempDir d;
    const fs::path p = d.path / "m.hexq";
    io::write_hexq(p, md->mesh, md->emb, md->cx);
    CHECK(slurp(p) == text);
    for (auto& l : md->cx.arc_length) l = Complex::kUnset;
    io::read_hexq(p, md->mesh, md->emb, md->cx);
    CHECK(md->cx.arc_length == lengths);
    CHECK(to_text(*md) == text);  // byte-stable
    CHECK_THROWS_AS(io::read_hexq(d.path / "missing.hexq", md->mesh, md->emb, md->cx), ParseError);
    CHECK_THROWS_AS(io::read_hexq(d.path, md->mesh, md->emb, md->cx), ParseError);
}

TEST_CASE("hexq/write validates before touching anything") {
    auto md = model();
    TempDir d;
    const fs::path p = d.path / "m.hexq";
    md->cx.arc_length[3] = Complex::kUnset;
    CHECK_THROWS_WITH_AS(io::write_hexq(p, md->mesh, md->emb, md->cx), "write_hexq: arc 3 has no length",
                         std::invalid_argument);
    md->cx.arc_length[3] = -4;
    CHECK_THROWS_WITH_AS(to_text(*md), "write_hexq: arc 3 has negative length -4", std::invalid_argument);
    CHECK_FALSE(fs::exists(p));
    md->cx.arc_length[3] = 0;  // zero is a length
    CHECK_NOTHROW(io::write_hexq(p, md->mesh, md->emb, md->cx));
    CHECK(fs::exists(p));
    Complex other;
    CHECK_THROWS_AS(io::write_hexq(p, md->mesh, md->emb, other), std::invalid_argument);
    CHECK_THROWS_AS(io::apply_hexq(io::parse_hexq(slurp(p)), md->mesh, md->emb, other), std::invalid_argument);
}

TEST_CASE("hexq/every error names the file and the line") {
    auto md = model();
    const std::string text = to_text(*md);
    const auto L = lines_of(text);
    const std::size_t n = L.size() - 2;  // records on lines 3 .. n+2
    REQUIRE(error_of(*md, text).empty());
    auto with = [&](std::size_t line, const std::string& content) {  // line is 1-based
        auto l = L;
        l[line - 1] = content;
        return join(l);
    };
    auto without = [&](std::size_t line) {
        auto l = L;
        l.erase(l.begin() + static_cast<std::ptrdiff_t>(line - 1));
        return join(l);
    };
    const auto r0 = ints(L[2]);  // arc 0: length, 3, v0 v1 v2
    const std::vector<std::uint32_t> p0(r0.begin() + 2, r0.end());

    // syntax
    CHECK(error_of(*md, "") == "q.hexq:1: unexpected end of file: expected the header 'hexq 1'");
    CHECK(error_of(*md, with(1, "hexc 1")) == "q.hexq:1: bad header: expected 'hexq 1', got 'hexc 1'");
    CHECK(error_of(*md, with(1, "hexq 2")) == "q.hexq:1: unsupported hexq version '2' (this reader knows 1)");
    CHECK(error_of(*md, with(2, "twelve")).starts_with("q.hexq:2: arc count: expected one non-negative integer"));
    CHECK(error_of(*md, with(2, "-3")).starts_with("q.hexq:2: arc count"));
    CHECK(error_of(*md, without(n + 2)) ==
          str("q.hexq:", n + 2, ": unexpected end of file: expected arc record ", n, " of ", n));
    CHECK(error_of(*md, with(3, record(-1, p0))) == "q.hexq:3: negative length -1");
    CHECK(error_of(*md, with(3, "1.5 3 " + str(p0[0], " ", p0[1], " ", p0[2]))) ==
          "q.hexq:3: length '1.5' is not an integer");
    CHECK(error_of(*md, with(3, record(3000000000LL, p0))) == "q.hexq:3: length 3000000000 is too large");
    CHECK(error_of(*md, with(3, str("1 4 ", p0[0], " ", p0[1], " ", p0[2]))) ==
          "q.hexq:3: expected 4 vertices after the count 4, got 3");
    CHECK(error_of(*md, with(3, str("1 1 ", p0[0]))).starts_with("q.hexq:3: a path of 1 vertices"));
    CHECK(error_of(*md, with(3, "1")).starts_with("q.hexq:3: expected '<length> <n> <v0> ... <v(n-1)>'"));
    CHECK(error_of(*md, with(3, str("1 2 ", p0[0], " x"))) == "q.hexq:3: vertex 'x' (position 1) is not a vertex id");
    CHECK(error_of(*md, text + "0 2 1 2\n") ==
          str("q.hexq:", n + 3, ": trailing content after the last of ", n, " arc records: '0 2 1 2'"));

    // against the model
    CHECK(error_of(*md, with(3, record(1, {p0[0], 99999, p0[2]}))) ==
          str("q.hexq:3: vertex 99999 (position 1) is out of range: the mesh has ", md->mesh.vert_capacity(),
              " vertices"));
    CHECK(error_of(*md, with(3, record(1, {p0[0], p0[2]}))) ==
          str("q.hexq:3: not an edge: vertices ", p0[0], " and ", p0[2],
              " (positions 0 and 1) are not joined by a mesh edge"));
    {
        // an edge at arc 0's first node that is on no arc (the grid has interior and face-diagonal edges there)
        std::vector<Vert> nb;
        md->mesh.vert_neighbors(Vert{p0[0]}, nb);
        const auto it = std::find_if(
            nb.begin(), nb.end(), [&](Vert w) { return !md->emb.arc_of(md->mesh.find_edge(Vert{p0[0]}, w)).valid(); });
        REQUIRE(it != nb.end());
        CHECK(error_of(*md, with(3, record(1, {p0[0], it->v}))) ==
              str("q.hexq:3: not an arc: edge ", p0[0], "-", it->v, " (positions 0 and 1) is on no arc"));
    }
    {
        // arc 0 continued onto another arc at its end node
        const Arc a0 = md->emb.arc_of(md->mesh.find_edge(Vert{p0[0]}, Vert{p0[1]}));
        std::size_t j = 3;
        std::vector<std::uint32_t> q;
        for (; j < L.size() && q.empty(); ++j) {
            auto r = ints(L[j]);
            if (r.back() == p0[2]) std::reverse(r.begin() + 2, r.end());  // run it away from arc 0's end
            if (r[2] == p0[2] && r[3] != p0[1]) q = {r.begin() + 2, r.end()};
        }
        REQUIRE(!q.empty());
        const Arc b = md->emb.arc_of(md->mesh.find_edge(Vert{q[0]}, Vert{q[1]}));
        CHECK(error_of(*md, with(3, record(1, {p0[0], p0[1], p0[2], q[1]}))) ==
              str("q.hexq:3: not an arc: edge ", p0[2], "-", q[1], " (positions 2 and 3) is on arc ", b.v,
                  ", the path started on arc ", a0.v));
    }
    CHECK(error_of(*md, with(3, record(1, {p0[0], p0[1]}))) ==
          "q.hexq:3: partial arc 0: the path has 1 edges, the arc 2");
    CHECK(error_of(*md, with(3, record(1, {p0[1], p0[0], p0[1]}))) ==
          "q.hexq:3: partial arc 0: the path runs over an edge twice");
    {
        // the right number of edges on arc 0, but not from node to node: arc 0 traced halfway and back is
        // refused as a repeated edge above; a 2-edge arc has no other 2-edge walk, so check the ends on a
        // hand-broken embedding instead: node 0's vertex moved to the arc's middle vertex
        const Node n0 = md->cx.arc_node[0][0];
        const Vert keep = md->emb.node_vert(n0);
        md->emb.set_node_vert(n0, Vert{p0[1]});
        CHECK(error_of(*md, text).starts_with("q.hexq:3: partial arc 0: the path runs from vertex "));
        md->emb.set_node_vert(n0, keep);
    }
    CHECK(error_of(*md, with(4, L[2])) == "q.hexq:4: duplicate arc 0: already given on line 3");
    {
        auto l = L;
        l.erase(l.begin() + 2);
        l[1] = std::to_string(n - 1);
        CHECK(error_of(*md, join(l)) == str("q.hexq:2: wrong count: the file has ", n - 1, " arcs, the complex ", n));
    }
    REQUIRE(error_of(*md, text).empty());
}

TEST_CASE("hexq/the reference quantizations parse") {
    const fs::path dir = data_root() / "reference-quantizations";
    if (!fs::is_directory(dir)) {
        MESSAGE(str("no reference quantizations under ", dir.string(), " (set HEXCOLLAPSE_DATA); skipping"));
        return;
    }
    std::map<std::string, fs::path> files;  // sorted: deterministic
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".hexq") files[e.path().filename().string()] = e.path();
    REQUIRE(!files.empty());
    for (const auto& [name, p] : files) {
        CAPTURE(name);
        const io::HexqFile f = io::parse_hexq(slurp(p), p.string());
        CHECK(!f.arcs.empty());
        for (const auto& r : f.arcs) CHECK(r.path.size() >= 2);
    }
    // The smallest model: every path is a chain of mesh edges of its .hexex (the builder checks the rest).
    const fs::path q = dir / "s01c_cube.hexq", hexex = data_root() / "mc3d-samples" / "hex-me" / "s01c_cube_MC.hexex";
    if (fs::exists(q) && fs::exists(hexex)) {
        const io::HexqFile f = io::parse_hexq(slurp(q), q.string());
        const io::HexexModel m = io::read_hexex(hexex);
        CHECK(f.arcs.size() == 12);  // a cube: 12 arcs
        CHECK_NOTHROW(io::check_hexq_paths(f, m.mesh));
        std::map<std::uint32_t, int> ends;  // each corner ends 3 arcs
        for (const auto& r : f.arcs) ++ends[r.path.front().v], ++ends[r.path.back().v];
        CHECK(ends.size() == 8);
        for (const auto& [v, k] : ends) CHECK(k == 3);
    }
}

TEST_CASE("vtu_complex/one file with every layer") {
    auto md = model();
    md->cx.arc_length[0] = 0;  // arc 0 (2 edges) is a zero arc
    TempDir d;
    const fs::path p = d.path / "c.vtu";
    io::write_complex_vtu(p, md->mesh, md->cx, md->emb);
    const std::string xml = slurp(p);

    // well-formed enough: every tag closes, in order
    std::vector<std::string> stack;
    for (std::size_t i = xml.find('<'); i != std::string::npos; i = xml.find('<', i + 1)) {
        const std::size_t j = xml.find('>', i);
        REQUIRE(j != std::string::npos);
        const std::string tag = xml.substr(i + 1, j - i - 1);
        if (tag.starts_with("?")) continue;
        const std::string nm = tag.substr(tag[0] == '/', tag.find_first_of(" />", 1) - (tag[0] == '/'));
        if (tag[0] == '/') {
            REQUIRE(!stack.empty());
            CHECK(stack.back() == nm);
            stack.pop_back();
        } else if (!tag.ends_with("/")) {
            stack.push_back(nm);
        }
    }
    CHECK(stack.empty());

    // the values of one named DataArray
    auto array = [&](const std::string& name) {
        const std::size_t a = xml.find("Name=\"" + name + "\"");
        REQUIRE(a != std::string::npos);
        const std::size_t b = xml.find('>', a) + 1, e = xml.find("</DataArray>", b);
        std::istringstream in(xml.substr(b, e - b));
        std::vector<long long> v;
        for (long long x; in >> x;) v.push_back(x);
        return v;
    };
    std::uint32_t patch_faces = 0, arc_edges = 0, nodes = 0;
    for (std::uint32_t h = 0; h < 4 * md->mesh.tet_capacity(); ++h)
        patch_faces += md->emb.halfpatch_of(HalfFace{h}).v != NONE && md->emb.halfpatch_of(HalfFace{h}).side() == 0;
    for (std::uint32_t e = 0; e < md->mesh.edge_capacity(); ++e) arc_edges += md->emb.arc_of(Edge{e}).valid();
    for (std::uint32_t v = 0; v < md->mesh.vert_capacity(); ++v) nodes += md->emb.node_of(Vert{v}).valid();
    CHECK(patch_faces == 2 * 2 * (4 * 2 + 4 * 2 + 2 * 2));  // the 4 x 2 x 2 grid's surface squares, 2 triangles each
    CHECK(nodes == md->cx.n_nodes());
    const std::size_t cells = md->mesh.n_tets() + patch_faces + arc_edges + nodes;
    CHECK(xml.find(str("NumberOfPoints=\"", md->mesh.n_verts(), "\" NumberOfCells=\"", cells, "\"")) !=
          std::string::npos);

    const auto types = array("types"), dim = array("dim"), cell = array("cell"), len = array("length"),
               zero = array("zero"), offsets = array("offsets");
    REQUIRE(types.size() == cells);
    REQUIRE(dim.size() == cells);
    std::map<long long, std::size_t> by_type, zero_by_dim;
    for (std::size_t i = 0; i < cells; ++i) {
        ++by_type[types[i]];
        if (zero[i]) ++zero_by_dim[dim[i]];
        const long long want_type = dim[i] == 3 ? 10 : dim[i] == 2 ? 5 : dim[i] == 1 ? 3 : 1;
        CHECK(types[i] == want_type);
        if (dim[i] == 1) CHECK(len[i] == md->cx.arc_length[static_cast<std::size_t>(cell[i])]);
    }
    CHECK(by_type[10] == md->mesh.n_tets());
    CHECK(by_type[5] == patch_faces);
    CHECK(by_type[3] == arc_edges);
    CHECK(by_type[1] == nodes);
    CHECK(zero_by_dim[1] == 2);  // arc 0's two edges
    CHECK(offsets.back() == static_cast<long long>(4 * md->mesh.n_tets() + 3 * patch_faces + 2 * arc_edges + nodes));
    CHECK(array("connectivity").size() == static_cast<std::size_t>(offsets.back()));
    CHECK(array("vert_id").size() == md->mesh.n_verts());

    Complex other;
    CHECK_THROWS_AS(io::write_complex_vtu(d.path / "x.vtu", md->mesh, other, md->emb), std::invalid_argument);
    CHECK_FALSE(fs::exists(d.path / "x.vtu"));
}
