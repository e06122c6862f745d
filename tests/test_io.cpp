/// io/: atomic file output, the .vtu writer, and the hexcollapse program (run in-process).
#include <doctest/doctest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "cli/cli.hpp"
#include "cli/demo.hpp"
#include "fixtures.hpp"
#include "io/atomic_file.hpp"
#include "io/vtu.hpp"
#include "mesh/ops.hpp"
#include "test_files.hpp"
#include "cli_run.hpp"

namespace fs = std::filesystem;
using namespace hexc;
using namespace hexc::test_files;

namespace {

/// The minimal .vtu reader the tests need: the Piece counts and each DataArray's tokens by Name.
struct VtuFile {
    std::size_t n_points = 0, n_cells = 0;
    std::string text;

    explicit VtuFile(std::string t) : text(std::move(t)) {
        n_points = attr_number("NumberOfPoints");
        n_cells = attr_number("NumberOfCells");
    }
    [[nodiscard]] std::size_t attr_number(std::string_view attr) const {
        const std::string key = std::string(attr) + "=\"";
        const auto at = text.find(key);
        REQUIRE(at != std::string::npos);
        std::size_t x = 0;
        const char* b = text.data() + at + key.size();
        std::from_chars(b, text.data() + text.size(), x);
        return x;
    }
    /// Whitespace-separated tokens of the DataArray with this Name ("" for the unnamed Points array).
    [[nodiscard]] std::vector<std::string> array(std::string_view name) const {
        std::size_t at = 0;
        if (name.empty()) {
            at = text.find("<Points>");
            REQUIRE(at != std::string::npos);
            at = text.find("<DataArray", at);
        } else {
            at = text.find("Name=\"" + std::string(name) + "\"");
        }
        REQUIRE(at != std::string::npos);
        const std::size_t open_end = text.find('>', at) + 1, close = text.find("</DataArray>", open_end);
        std::istringstream in(text.substr(open_end, close - open_end));
        std::vector<std::string> tok;
        for (std::string s; in >> s;) tok.push_back(s);
        return tok;
    }
    [[nodiscard]] std::vector<double> numbers(std::string_view name) const {
        std::vector<double> out;
        for (const std::string& s : array(name)) out.push_back(std::stod(s));
        return out;
    }
};

}  // namespace

// ---- atomic_file ----------------------------------------------------------------------------------

TEST_CASE("atomic_file/writes and replaces") {
    TempDir d;
    const fs::path p = d.path / "out.txt";
    io::write_file_atomically(p, "first");
    CHECK(slurp(p) == "first");
    io::write_file_atomically(p, [](std::ostream& os) { os << "second " << 2; });
    CHECK(slurp(p) == "second 2");
    CHECK(d.entries() == std::vector<std::string>{"out.txt"});
}

TEST_CASE("atomic_file/large output streams through") {
    TempDir d;
    const fs::path p = d.path / "big.txt";
    const std::string chunk(1000, 'x');
    io::write_file_atomically(p, [&](std::ostream& os) {
        for (int i = 0; i < 300; ++i) os << chunk;
    });
    CHECK(fs::file_size(p) == 300'000);
}

TEST_CASE("atomic_file/a throwing writer leaves the old file and no temporary") {
    TempDir d;
    const fs::path p = d.path / "keep.txt";
    io::write_file_atomically(p, "old content");
    try {
        io::write_file_atomically(p, [](std::ostream& os) {
            os << std::string(100'000, 'y');  // past the buffer: the temporary file has bytes on disk
            throw std::logic_error("writer gave up");
        });
        FAIL("no exception");
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        CHECK(what.find(p.string()) != std::string::npos);
        CHECK(what.find("writer gave up") != std::string::npos);
    }
    CHECK(slurp(p) == "old content");
    CHECK(d.entries() == std::vector<std::string>{"keep.txt"});
}

TEST_CASE("atomic_file/missing directory throws naming the path") {
    TempDir d;
    const fs::path p = d.path / "no_such_dir" / "out.txt";
    try {
        io::write_file_atomically(p, "x");
        FAIL("no exception");
    } catch (const std::runtime_error& e) {
        CHECK(std::string(e.what()).find(p.string()) != std::string::npos);
    }
    CHECK(d.entries().empty());
}

TEST_CASE("atomic_file/a directory as target fails cleanly") {
    TempDir d;
    fs::create_directory(d.path / "sub");
    CHECK_THROWS_AS(io::write_file_atomically(d.path / "sub", "x"), std::runtime_error);
    CHECK(d.entries() == std::vector<std::string>{"sub"});
    CHECK(fs::is_empty(d.path / "sub"));
}

// ---- vtu ------------------------------------------------------------------------------------------

TEST_CASE("vtu/single tet") {
    const TetMesh m = fixtures::single_tet();
    std::ostringstream os;
    io::write_vtu(os, m);
    const VtuFile f(os.str());
    CHECK(f.n_points == 4);
    CHECK(f.n_cells == 1);
    CHECK(f.array("connectivity") == std::vector<std::string>{"0", "1", "2", "3"});
    CHECK(f.array("offsets") == std::vector<std::string>{"4"});
    CHECK(f.array("types") == std::vector<std::string>{"10"});
    CHECK(f.array("tet_id") == std::vector<std::string>{"0"});
    CHECK(f.array("vert_id") == std::vector<std::string>{"0", "1", "2", "3"});
    CHECK(f.numbers("") == std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1});
    CHECK(f.text.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\""));
    CHECK(f.text.ends_with("</VTKFile>\n"));
}

TEST_CASE("vtu/only live elements, compactly numbered, mesh untouched") {
    TetMesh m = fixtures::tetgen_ball(500);
    // Split then collapse: leaves dead ids on the free lists and live ids above them.
    for (std::uint32_t t = 0; t < 40; t += 4) REQUIRE(split_tet(m, Tet{t}, Eigen::Vector4d::Constant(0.25)).ok());
    REQUIRE(remove_vertex(m, Vert{m.vert_capacity() - 3}).ok());
    REQUIRE(remove_vertex(m, Vert{m.vert_capacity() - 7}).ok());
    REQUIRE(m.n_verts() < m.vert_capacity());
    REQUIRE(m.n_tets() < m.tet_capacity());
    const auto caps = std::array{m.vert_capacity(), m.tet_capacity(), m.n_verts(), m.n_tets()};

    TempDir d;
    const fs::path p = d.path / "ball.vtu";
    io::write_vtu(p, m);
    CHECK(std::array{m.vert_capacity(), m.tet_capacity(), m.n_verts(), m.n_tets()} == caps);
    const VtuFile f(slurp(p));
    REQUIRE(f.n_points == m.n_verts());
    REQUIRE(f.n_cells == m.n_tets());
    const std::vector<double> conn = f.numbers("connectivity"), vid = f.numbers("vert_id"), tid = f.numbers("tet_id");
    const std::vector<double> pts = f.numbers("");
    REQUIRE(conn.size() == 4 * f.n_cells);
    REQUIRE(vid.size() == f.n_points);
    REQUIRE(tid.size() == f.n_cells);
    REQUIRE(pts.size() == 3 * f.n_points);
    CHECK(f.numbers("offsets").back() == 4.0 * f.n_cells);
    for (std::size_t c = 0; c < f.n_cells; ++c) {
        const Tet t{static_cast<std::uint32_t>(tid[c])};
        REQUIRE(m.alive(t));
        for (int i = 0; i < 4; ++i) {
            const auto local = static_cast<std::size_t>(conn[4 * c + i]);
            REQUIRE(local < f.n_points);
            // The written corner is the tet's corner, position bit-exact (shortest round-trip doubles).
            const Vert v{static_cast<std::uint32_t>(vid[local])};
            CHECK(v == m.vert(t, i));
            for (int k = 0; k < 3; ++k) CHECK(pts[3 * local + k] == m.pos(v)[k]);
        }
    }
    CHECK(d.entries() == std::vector<std::string>{"ball.vtu"});
}

TEST_CASE("vtu/named cell and point data") {
    const TetMesh m = fixtures::edge_ring(5);
    std::vector<double> quality(m.tet_capacity());
    std::vector<std::int32_t> block(m.tet_capacity());
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        quality[t] = m.volume6(Tet{t}) / 6;
        block[t] = -static_cast<std::int32_t>(t);
    }
    std::vector<double> pos3;
    for (const Vec3& p : m.vert_pos) pos3.insert(pos3.end(), {p[0], p[1], p[2]});
    io::VtuFields fields;
    fields.cell.push_back({"quality", std::span<const double>(quality), 1});
    fields.cell.push_back({"block<&>", std::span<const std::int32_t>(block), 1});
    fields.point.push_back({"xyz", std::span<const double>(pos3), 3});
    std::ostringstream os;
    io::write_vtu(os, m, fields);
    const VtuFile f(os.str());
    CHECK(f.text.find("<DataArray type=\"Float64\" Name=\"quality\" format=\"ascii\">") != std::string::npos);
    CHECK(f.text.find("Name=\"block&lt;&amp;&gt;\"") != std::string::npos);
    CHECK(f.text.find("Name=\"xyz\" NumberOfComponents=\"3\"") != std::string::npos);
    CHECK(f.numbers("quality") == quality);
    CHECK(f.numbers("block&lt;&amp;&gt;") == std::vector<double>{0, -1, -2, -3, -4});
    CHECK(f.numbers("xyz") == f.numbers(""));
}

TEST_CASE("vtu/invalid input throws invalid_argument before touching the file system") {
    const TetMesh m = fixtures::single_tet();
    TempDir d;
    const fs::path p = d.path / "bad.vtu";
    const std::vector<double> wrong_size(2, 0.0), nan_value(1, std::nan(""));
    const std::vector<double> ok(1, 1.0);
    auto with_cell = [](io::VtuField f) {
        io::VtuFields x;
        x.cell.push_back(std::move(f));
        return x;
    };
    CHECK_THROWS_AS(io::write_vtu(p, m, with_cell({"a", std::span<const double>(wrong_size), 1})), std::invalid_argument);
    CHECK_THROWS_AS(io::write_vtu(p, m, with_cell({"a", std::span<const double>(nan_value), 1})), std::invalid_argument);
    CHECK_THROWS_AS(io::write_vtu(p, m, with_cell({"", std::span<const double>(ok), 1})), std::invalid_argument);
    CHECK_THROWS_AS(io::write_vtu(p, m, with_cell({"tet_id", std::span<const double>(ok), 1})), std::invalid_argument);
    CHECK_THROWS_AS(io::write_vtu(p, m, with_cell({"a", std::span<const double>(ok), 0})), std::invalid_argument);
    CHECK_THROWS_AS(io::write_vtu(p, m, with_cell({"a\nb", std::span<const double>(ok), 1})), std::invalid_argument);
    io::VtuFields twice = with_cell({"a", std::span<const double>(ok), 1});
    twice.cell.push_back({"a", std::span<const double>(ok), 1});
    CHECK_THROWS_AS(io::write_vtu(p, m, twice), std::invalid_argument);
    CHECK(d.entries().empty());
}

TEST_CASE("vtu/write into a missing directory throws with the path and leaves no temporary") {
    const TetMesh m = fixtures::single_tet();
    TempDir d;
    const fs::path p = d.path / "missing" / "mesh.vtu";
    try {
        io::write_vtu(p, m);
        FAIL("no exception");
    } catch (const std::runtime_error& e) {
        CHECK(std::string(e.what()).find(p.string()) != std::string::npos);
    }
    CHECK(d.entries().empty());
    CHECK(!fs::exists(p));
}

// ---- demo -----------------------------------------------------------------------------------------

TEST_CASE("demo/inverse derefinement restores the initial mesh") {
    cli::DemoOptions opt;
    opt.tets = 2000;
    opt.rounds = 2;
    opt.splits = 10;
    opt.derefine = cli::Derefine::inverse;
    const cli::DemoStats s = cli::run_demo(opt);
    CHECK(s.valid);
    CHECK(s.checked);
    CHECK(s.checks == 1 + s.split_tet.applied + s.split_face.applied + s.split_edge.applied +
                          s.collapse_edge.applied + s.remove_vertex.applied);
    CHECK(s.split_tet.applied + s.split_face.applied + s.split_edge.applied > 0);
    CHECK(s.not_removed == 0);
    CHECK(s.restored());
    CHECK(s.volume_after == doctest::Approx(s.volume_before).epsilon(1e-12));
}

TEST_CASE("demo/remove_vertex derefinement ends valid with every vertex removed") {
    cli::DemoOptions opt;
    opt.tets = 2000;
    opt.rounds = 2;
    opt.splits = 10;
    const cli::DemoStats s = cli::run_demo(opt);
    CHECK(s.valid);
    CHECK(s.not_removed == 0);
    // NB: remove_vertex collapses along the first allowed edge, often not the split's own edge, so only
    // the vertex count is guaranteed to come back (E, F, T change by flips); see demo.hpp.
    CHECK(s.final.verts == s.initial.verts);
}

TEST_CASE("demo/deterministic for a seed, and the seed matters") {
    cli::DemoOptions opt;
    opt.shape = cli::DemoShape::ball;
    opt.tets = 600;
    opt.rounds = 2;
    opt.splits = 15;
    opt.check = cli::CheckMode::end;
    opt.seed = 42;
    const cli::DemoStats a = cli::run_demo(opt), b = cli::run_demo(opt);
    CHECK(a.final == b.final);
    CHECK(a.volume_after == b.volume_after);
    CHECK(a.remove_vertex.applied == b.remove_vertex.applied);
    CHECK(a.split_face.refused == b.split_face.refused);
    opt.seed = 43;
    const cli::DemoStats c = cli::run_demo(opt);
    CHECK((c.final != a.final || c.volume_after != a.volume_after));
    CHECK(a.checks == 2);  // --check end: the generated mesh and the final one
}

TEST_CASE("demo/-o writes the final mesh") {
    TempDir d;
    cli::DemoOptions opt;
    opt.tets = 300;
    opt.rounds = 1;
    opt.splits = 5;
    opt.check = cli::CheckMode::off;
    opt.output = (d.path / "final.vtu").string();
    const cli::DemoStats s = cli::run_demo(opt);
    CHECK(!s.checked);
    REQUIRE(s.wrote_output);
    const VtuFile f(slurp(opt.output));
    CHECK(f.n_points == s.final.verts);
    CHECK(f.n_cells == s.final.tets);
    CHECK(d.entries() == std::vector<std::string>{"final.vtu"});
}

// ---- the program ----------------------------------------------------------------------------------

TEST_CASE("cli/help and version exit 0 on stdout") {
    std::string out, err;
    CHECK(run({"--help"}, out, err) == cli::exit_ok);
    CHECK(out.find("Usage: hexcollapse <command>") != std::string::npos);
    CHECK(err.empty());
    CHECK(run({"demo", "--help"}, out, err) == cli::exit_ok);
    CHECK(out.find("Usage: hexcollapse demo") != std::string::npos);
    CHECK(out.find("--tets N") != std::string::npos);
    CHECK(run({"help", "demo"}, out, err) == cli::exit_ok);
    CHECK(out.find("Usage: hexcollapse demo") != std::string::npos);
    CHECK(run({"--version"}, out, err) == cli::exit_ok);
    CHECK(out.starts_with("hexcollapse "));
}

TEST_CASE("cli/usage errors exit 2 naming the culprit, with a hint on stderr") {
    std::string out, err;
    CHECK(run({}, out, err) == cli::exit_usage);
    CHECK(err.find("no command") != std::string::npos);

    CHECK(run({"frobnicate"}, out, err) == cli::exit_usage);
    CHECK(err.find("unknown command 'frobnicate'") != std::string::npos);
    CHECK(err.find("Try 'hexcollapse --help'") != std::string::npos);
    CHECK(out.empty());

    CHECK(run({"--frob"}, out, err) == cli::exit_usage);
    CHECK(err.find("unknown option '--frob'") != std::string::npos);

    CHECK(run({"demo", "--frob"}, out, err) == cli::exit_usage);
    CHECK(err.find("hexcollapse demo: unknown option '--frob'") != std::string::npos);
    CHECK(err.find("Try 'hexcollapse demo --help'") != std::string::npos);

    CHECK(run({"demo", "--tets", "abc"}, out, err) == cli::exit_usage);
    CHECK(err.find("invalid value 'abc' for --tets") != std::string::npos);
    CHECK(run({"demo", "--tets", "12x"}, out, err) == cli::exit_usage);
    CHECK(run({"demo", "--tets", "0"}, out, err) == cli::exit_usage);
    CHECK(run({"demo", "--tets", "-5"}, out, err) == cli::exit_usage);
    CHECK(run({"demo", "--seed", "18446744073709551616"}, out, err) == cli::exit_usage);
    CHECK(run({"demo", "--tets"}, out, err) == cli::exit_usage);
    CHECK(err.find("option '--tets' needs a value") != std::string::npos);
    CHECK(run({"demo", "--shape", "torus"}, out, err) == cli::exit_usage);
    CHECK(err.find("invalid value 'torus' for --shape") != std::string::npos);
    CHECK(run({"demo", "--check", "sometimes"}, out, err) == cli::exit_usage);
    CHECK(run({"demo", "--derefine", "magic"}, out, err) == cli::exit_usage);
    CHECK(run({"demo", "stray"}, out, err) == cli::exit_usage);
    CHECK(err.find("unexpected argument 'stray'") != std::string::npos);
    CHECK(run({"demo", "--help=yes"}, out, err) == cli::exit_usage);
    CHECK(run({"help", "frobnicate"}, out, err) == cli::exit_usage);
}

TEST_CASE("cli/demo runs and prints the summary") {
    std::string out, err;
    CHECK(run({"demo", "--stress", "--tets=300", "--rounds", "1", "--splits", "5", "--seed=9", "--check=end", "--derefine",
               "inverse"},
              out, err) == cli::exit_ok);
    CHECK(err.empty());
    CHECK(out.find("seed 9, check end, derefine inverse") != std::string::npos);
    CHECK(out.find("counts restored    yes") != std::string::npos);
    CHECK(out.find("check_topology     + check_embedding valid (2 checks)") != std::string::npos);
    CHECK(out.find("complex            |B| 20") != std::string::npos);
    // the plain shapes have no complex
    CHECK(run({"demo", "--stress", "--shape", "box", "--tets=300", "--rounds", "1", "--splits", "5", "--check=end"}, out, err) ==
          cli::exit_ok);
    CHECK(out.find("check_topology     valid (2 checks)") != std::string::npos);
}

TEST_CASE("cli/an unwritable output is a runtime error, exit 3") {
    TempDir d;
    const std::string target = (d.path / "missing" / "x.vtu").string();
    std::string out, err;
    CHECK(run({"demo", "--tets", "100", "--rounds", "0", "-o", target}, out, err) == cli::exit_runtime);
    CHECK(err.find(target) != std::string::npos);
    CHECK(d.entries().empty());
}
