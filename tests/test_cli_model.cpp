// hexcollapse generate / info, in-process: a generated model reads back valid with its quantization, and
// every kind of corrupted input ends with an error that names what is wrong and a non-zero exit code.
#include <doctest/doctest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "build/build_complex.hpp"
#include "cli/cli.hpp"
#include "io/hexex.hpp"
#include "test_files.hpp"
#include "cli_run.hpp"

namespace fs = std::filesystem;
using namespace hexc;
using namespace hexc::test_files;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

void write_lines(const fs::path& p, const std::vector<std::string>& lines) {
    std::ofstream os(p, std::ios::binary);
    for (const auto& l : lines) os << l << "\n";
}

/// Line indices (0-based) of the sections of a generated .hexex: counts line of tets, walls, features.
struct Layout {
    std::size_t nt_line, nw_line, feat_line;
};
Layout layout(const std::vector<std::string>& l) {
    const std::size_t nv = std::stoul(l[0]);
    const std::size_t nt_line = nv + 1, nt = std::stoul(l[nt_line]);
    const std::size_t nw_line = nt_line + nt + 1, nw = std::stoul(l[nw_line]);
    return {nt_line, nw_line, nw_line + nw + 1};
}

}  // namespace

TEST_CASE("cli/generate then info: the model reads back valid with its quantization") {
    TempDir d;
    const std::string model = (d.path / "m.hexex").string(), q = (d.path / "m.hexq").string();
    std::string out, err;
    REQUIRE(run({"generate", "--blocks", "14", "--tets", "3000", "--seed", "4", "--domain", "U", "--features", "-o",
                 model},
                out, err) == 0);
    CHECK(out.find("generated") != std::string::npos);
    CHECK(d.entries() == std::vector<std::string>{"m.hexex", "m.hexq"});  // nothing half-written left behind
    const std::string vtu = (d.path / "m.vtu").string();
    REQUIRE(run({"info", model, "--quantization", q, "--vtu", vtu}, out, err) == 0);
    CHECK(slurp(vtu).find("<VTKFile") != std::string::npos);
    CHECK(out.find("|B| 14") != std::string::npos);
    CHECK(out.find("check_embedding valid") != std::string::npos);
    CHECK(out.find("check_tmesh     valid") != std::string::npos);
    CHECK(out.find("zero elements") != std::string::npos);
    // the same options give byte-identical files
    const std::string first = slurp(model), first_q = slurp(q);
    REQUIRE(run({"generate", "--blocks", "14", "--tets", "3000", "--seed", "4", "--domain", "U", "--features", "-o",
                 model},
                out, err) == 0);
    CHECK(slurp(model) == first);
    CHECK(slurp(q) == first_q);
}

TEST_CASE("cli/info rejects corrupted input with a clear error and a non-zero exit code") {
    TempDir d;
    const fs::path model = d.path / "m.hexex", q = d.path / "m.hexq";
    std::string out, err;
    REQUIRE(run({"generate", "--blocks", "8", "--tets", "2000", "--seed", "9", "--features", "-o", model.string()}, out,
                err) == 0);
    const auto lines = lines_of(slurp(model));
    const Layout lay = layout(lines);
    const fs::path bad = d.path / "bad.hexex";

    SUBCASE("truncated file") {
        write_lines(bad, std::vector<std::string>(lines.begin(), lines.begin() + lay.nw_line - 5));
        CHECK(run({"info", bad.string()}, out, err) == cli::exit_runtime);
        CHECK(err.find("bad.hexex:") != std::string::npos);
    }
    SUBCASE("wrong tet count") {
        auto l = lines;
        l[lay.nt_line] = std::to_string(std::stoul(l[lay.nt_line]) + 1);
        write_lines(bad, l);
        CHECK(run({"info", bad.string()}, out, err) == cli::exit_runtime);
        CHECK(err.find("bad.hexex:") != std::string::npos);
    }
    SUBCASE("a missing interior wall face") {
        const io::HexexModel hm = io::read_hexex(model);
        std::size_t w = 0;
        while (!hm.mesh.opp(hm.wall_hf[w]).valid()) ++w;
        auto l = lines;
        l.erase(l.begin() + static_cast<std::ptrdiff_t>(lay.nw_line + 1 + w));
        l[lay.nw_line] = std::to_string(hm.walls.size() - 1);
        write_lines(bad, l);
        CHECK(run({"info", bad.string()}, out, err) == cli::exit_runtime);
        CHECK_MESSAGE(err.find("wall") != std::string::npos, err);
    }
    SUBCASE("a dangling feature edge (not on any arc)") {
        io::HexexModel hm = io::read_hexex(model);
        BuildInput in;
        in.walls = hm.wall_hf;
        const auto md = build_complex(hm.mesh, in);
        Edge plain;
        for (std::uint32_t e = 0; e < md->mesh.n_edges() && !plain.valid(); ++e)
            if (!md->emb.arc_of(Edge{e}).valid()) plain = Edge{e};
        auto l = lines;
        std::istringstream counts(l[lay.feat_line]);
        std::size_t fv, fe, ff;
        counts >> fv >> fe >> ff;
        l[lay.feat_line] = std::to_string(fv) + " " + std::to_string(fe + 1) + " " + std::to_string(ff);
        l.insert(l.begin() + static_cast<std::ptrdiff_t>(lay.feat_line + 1 + fv),
                 std::to_string(md->mesh.edge_v(plain, 0).v) + " " + std::to_string(md->mesh.edge_v(plain, 1).v));
        write_lines(bad, l);
        CHECK(run({"info", bad.string()}, out, err) == cli::exit_runtime);
        CHECK_MESSAGE(err.find("feature edge") != std::string::npos, err);
    }
    SUBCASE("a quantization with a wrong arc count") {
        auto l = lines_of(slurp(q));
        l[1] = std::to_string(std::stoul(l[1]) - 1);
        l.pop_back();
        write_lines(d.path / "bad.hexq", l);
        CHECK(run({"info", model.string(), "-q", (d.path / "bad.hexq").string()}, out, err) == cli::exit_runtime);
        CHECK(err.find("bad.hexq:2:") != std::string::npos);
    }
    SUBCASE("an invalid quantization: one arc one longer") {
        auto l = lines_of(slurp(q));
        const auto sp = l[2].find(' ');
        l[2] = std::to_string(std::stoi(l[2].substr(0, sp)) + 1) + l[2].substr(sp);
        write_lines(d.path / "bad.hexq", l);
        CHECK(run({"info", model.string(), "-q", (d.path / "bad.hexq").string()}, out, err) == cli::exit_violation);
        CHECK(out.find("quant.patch") != std::string::npos);
        CHECK(out.find("invalid") != std::string::npos);
    }
    SUBCASE("usage errors") {
        CHECK(run({"info"}, out, err) == cli::exit_usage);
        CHECK(run({"generate", "--blocks", "8"}, out, err) == cli::exit_usage);
        CHECK(err.find("-o MODEL.hexex") != std::string::npos);
        CHECK(run({"generate", "--domain", "torus", "-o", "x.hexex"}, out, err) == cli::exit_usage);
    }
}

TEST_CASE("cli/collapse: a generated conforming model collapses (dry run and embedded), stats JSON with the table's keys") {
    TempDir d;
    const std::string model = (d.path / "c.hexex").string(), q = (d.path / "c.hexq").string();
    std::string out, err;
    REQUIRE(run({"generate", "--conforming", "--blocks", "27", "--tets", "3000", "--seed", "2", "--zeros", "0.4", "-o",
                 model},
                out, err) == 0);
    const std::string stats = (d.path / "s.json").string();
    const int rc = run({"collapse", model, "-q", q, "--dry-run", "--stats", stats}, out, err);
    CHECK_MESSAGE(rc == 0, out, err);
    CHECK(out.find("zero left      0") != std::string::npos);
    const std::string js = slurp(stats);
    for (const char* key : {"\"input\"", "\"vertices\"", "\"walls\"", "\"complex_before\"", "\"zero\"", "\"ops\"",
                            "\"arc_collapses\"", "\"patch_collapses\"", "\"block_collapses\"", "\"patch_bisections\"",
                            "\"block_bisections\"", "\"complex_after\"", "\"refinement\"", "\"edge_splits\"",
                            "\"face_splits\"", "\"tet_splits\"", "\"edge_collapses\"", "\"tets_after\"",
                            "\"zero_remaining\"", "\"valid\"", "\"checks_run\"", "\"seconds\"", "\"quantize\"",
                            "\"collapse\"", "\"total\""})
        CHECK_MESSAGE(js.find(key) != std::string::npos, key);
    // the embedded run, checks after every operator, the complex before and after as .vtu
    const std::string before = (d.path / "before.vtu").string(), after = (d.path / "after.vtu").string();
    const int rc2 = run({"collapse", model, "-q", q, "--check", "every", "--before", before, "-o", after}, out, err);
    CHECK_MESSAGE(rc2 == 0, out, err);
    CHECK(slurp(before).find("<VTKFile") != std::string::npos);
    CHECK(slurp(after).find("<VTKFile") != std::string::npos);
    // usage errors
    CHECK(run({"collapse", model, "--order", "sideways"}, out, err) == 2);
    CHECK(err.find("invalid value 'sideways' for --order") != std::string::npos);
    CHECK(run({"collapse"}, out, err) == 2);
}

TEST_CASE("cli/generate --shape ring then info: the toroidal block is cut, the complex is valid") {
    TempDir d;
    const std::string model = (d.path / "ring.hexex").string();
    std::string out, err;
    REQUIRE(run({"generate", "--shape", "ring", "--sectors", "8", "-o", model}, out, err) == 0);
    CHECK(d.entries() == std::vector<std::string>{"ring.hexex"});
    CHECK(out.find("tets           192") != std::string::npos);
    REQUIRE(run({"info", model}, out, err) == 0);
    CHECK(out.find("split          1 toroidal, 1 self-adjacent (0 edges split, 16 wall faces added)") != std::string::npos);
    CHECK(out.find("|B| 2  |P| 10  |A| 16  |N| 8") != std::string::npos);
    CHECK(out.find("check_tmesh     valid") != std::string::npos);
    CHECK(run({"generate", "--shape", "donut", "-o", model}, out, err) == 2);
    CHECK(err.find("invalid value 'donut' for --shape") != std::string::npos);
}

TEST_CASE("cli/mesh on the ring: split, quantized, mapped and extracted, and the coarsest quantization stops named") {
    TempDir d;
    const std::string model = (d.path / "ring.hexex").string(), hexes = (d.path / "ring.mesh").string();
    std::string out, err;
    REQUIRE(run({"generate", "--shape", "ring", "-o", model}, out, err) == 0);
    REQUIRE(run({"mesh", model, "--hexes", "200", "--threads", "1", "-o", hexes}, out, err) == 0);
    CHECK(out.find("|B| 2  |P| 10  |A| 16  |N| 8") != std::string::npos);
    CHECK(out.find("hexes          180 ") != std::string::npos);
    CHECK(out.find("inverted 0") != std::string::npos);
    CHECK(out.find("conforming     yes") != std::string::npos);
    // the coarsest quantization gives one of the two blocks zero length round the ring: collapsing it
    // would leave one block touching itself, so the collapse refuses (a loop arc) and names the arc
    CHECK(run({"mesh", model, "--coarsest", "--threads", "1"}, out, err) == 1);
    CHECK(out.find("it would become a loop") != std::string::npos);
}
