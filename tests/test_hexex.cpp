/// io/hexex: the .hexex reader and writer (grammar, every error class, round trips, the MC3D samples).
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "check/check_topology.hpp"
#include "core/str.hpp"
#include "io/hexex.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;
using namespace hexc;
using namespace hexc::test_files;
using io::HexexModel;
using io::ParseError;

namespace {

std::string to_text(const HexexModel& m) {
    std::ostringstream os;
    io::write_hexex(os, m);
    return os.str();
}

// Two tets sharing the face (1 2 3): A = (0 1 2 3) on the origin side, B = (1 2 3 4) beyond it.
// Lines 1-6 vertices, 7-9 tets, then (with walls) 10-13 walls, 14-18 features.
const std::string verts = "5\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n";
const std::string tet_a = "0 1 2 3  0 0 0  1 0 0  0 1 0  0 0 1\n";
const std::string tet_b = "1 2 3 4  1 0 0  0 1 0  0 0 1  1 1 1\n";
const std::string tets = "2\n" + tet_a + tet_b;
const std::string walls = "3\n0 2 1 0\n1 2 3 0.5\n4 3 2 1.5\n";
const std::string features = "1 1 2\n0\n0 1\n1 0 2\n3 2 1\n";

/// Where real inputs live: $HEXCOLLAPSE_DATA, else ../shared/data next to the repository.
bool same_cycle(const std::array<Vert, 3>& p, const std::array<Vert, 3>& q) {
    for (int r = 0; r < 3; ++r)
        if (p[0] == q[r] && p[1] == q[(r + 1) % 3] && p[2] == q[(r + 2) % 3]) return true;
    return false;
}

std::string pow2(unsigned e) {
    mpz_class z = 1;
    z <<= e;
    return z.get_str();
}

}  // namespace

// ---- numbers ---------------------------------------------------------------------------------------

TEST_CASE("hexex/nearest_double rounds correctly where get_d truncates") {
    using io::nearest_double;
    CHECK(nearest_double(mpq_class(1, 10)) == 0.1);
    CHECK(mpq_class(1, 10).get_d() != 0.1);  // the reason nearest_double exists
    CHECK(nearest_double(mpq_class(-1, 10)) == -0.1);
    CHECK(nearest_double(mpq_class(1, 3)) == 1.0 / 3.0);
    CHECK(nearest_double(mpq_class(0)) == 0.0);
    const mpz_class two53 = mpz_class(1) << 53;
    CHECK(nearest_double(mpq_class(two53 + 1)) == 0x1p53);      // tie -> even
    CHECK(nearest_double(mpq_class(two53 + 3)) == 0x1p53 + 4);  // tie -> even (up)
    CHECK(nearest_double(mpq_class(-(two53 + 3))) == -(0x1p53 + 4));
    // Subnormals round once, at 2^-1074.
    const mpz_class s1075 = mpz_class(1) << 1075, s1076 = mpz_class(1) << 1076;
    CHECK(nearest_double(mpq_class(mpz_class(1), s1075)) == 0.0);        // half the least subnormal: tie -> 0
    CHECK(nearest_double(mpq_class(mpz_class(3), s1076)) == 0x1p-1074);  // 0.75 ulp -> 1 ulp
    CHECK(nearest_double(mpq_class(mpz_class(3), s1075)) == 0x1p-1073);  // 1.5 ulp tie -> 2 ulp
    CHECK(nearest_double(mpq_class(mpz_class(1), mpz_class(1) << 5000)) == 0.0);
    // Overflow: DBL_MAX stays, DBL_MAX + half an ulp ties to even = 2^1024 = inf.
    constexpr double dmax = std::numeric_limits<double>::max();
    CHECK(nearest_double(mpq_class(dmax)) == dmax);
    const mpq_class tie = mpq_class(dmax) + mpq_class(mpz_class(1) << 970);
    CHECK(std::isinf(nearest_double(tie)));
    CHECK(nearest_double(tie - mpq_class(1)) == dmax);
    CHECK(std::isinf(nearest_double(mpq_class(mpz_class(1) << 5000))));
    // IEEE division is correctly rounded: nearest_double(x / y) over exact rationals must agree.
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> mant(1.0, 2.0);
    std::uniform_int_distribution<int> ex(-300, 300);
    for (int i = 0; i < 3000; ++i) {
        const double x = std::ldexp(mant(rng), ex(rng)) * (i % 2 ? -1 : 1), y = std::ldexp(mant(rng), ex(rng));
        const mpq_class q = mpq_class(x) / mpq_class(y);
        REQUIRE(io::nearest_double(q) == x / y);
    }
}

TEST_CASE("hexex/parse_param_token yields doubles and canonical rationals") {
    using io::parse_param_token;
    CHECK(std::get<double>(parse_param_token("0")) == 0.0);
    CHECK(std::get<double>(parse_param_token("-0.5")) == -0.5);
    CHECK(std::get<double>(parse_param_token("1e-3")) == 1e-3);
    const mpq_class h = std::get<mpq_class>(parse_param_token("2/4"));
    CHECK(h.get_num() == 1);
    CHECK(h.get_den() == 2);
    CHECK(std::get<mpq_class>(parse_param_token("-6/4")) == mpq_class(-3, 2));
    CHECK(std::get<mpq_class>(parse_param_token("0/7")) == 0);
    const std::string big = "3612891060377632155569350283587121752156197/735771163762987935429711997673117191241728";
    CHECK(std::get<mpq_class>(parse_param_token(big)) == mpq_class(big));
    for (const char* bad : {"", "abc", "1/0", "1/-2", "+1/2", "1//2", "1/2/3", "/2", "1/", "- 1/2", "inf", "nan",
                            "1e999", "0x1p3", "1.5/2"})
        CHECK_THROWS_AS(static_cast<void>(parse_param_token(bad)), std::invalid_argument);
}

// ---- grammar ---------------------------------------------------------------------------------------

TEST_CASE("hexex/plain decimal file without walls or features") {
    const HexexModel m = io::parse_hexex(verts + tets);
    CHECK(m.mesh.n_verts() == 5);
    CHECK(m.mesh.n_tets() == 2);
    CHECK(m.mesh.n_faces() == 7);
    CHECK_FALSE(m.has_walls);
    CHECK_FALSE(m.has_features);
    CHECK(m.walls.empty());
    CHECK(m.n_rational_tokens == 0);
    CHECK(m.corner_rational == std::vector<std::uint8_t>(8, 0));
    CHECK(check_topology(m.mesh).empty());
    // Per-tet-corner charts in file order; here the identity.
    for (std::uint32_t t = 0; t < 2; ++t)
        for (int i = 0; i < 4; ++i) CHECK(m.mesh.tet_uvw[4 * t + i] == m.mesh.pos(m.mesh.vert(Tet{t}, i)));
    // Blank lines, CRLF, tabs and a missing final newline are fine.
    const HexexModel m2 = io::parse_hexex("\n5\r\n0 0 0\r\n\n1\t0 0\n0 1 0\n0 0 1\n1 1 1\n2\n" + tet_a + "\n  \n" +
                                          "1 2 3 4  1 0 0  0 1 0  0 0 1  1 1 1");
    CHECK(m2.mesh.n_tets() == 2);
    CHECK(m2.mesh.tet_uvw == m.mesh.tet_uvw);
}

TEST_CASE("hexex/rational and mixed tokens") {
    // uvw = ((x - 1) / 2, y / 2, z / 2), spelled with canonical, non-canonical and zero rationals.
    const std::string text = verts +
                             "2\n"
                             "0 1 2 3  -1/2 0 0  0/1 0 0  -2/4 1/2 0  -1/2 0 1/2\n"
                             "1 2 3 4  0 0 0  -1/2 1/2 0  -1/2 0 1/2  0 1/2 1/2\n";
    const HexexModel m = io::parse_hexex(text);
    CHECK(m.corner_rational == std::vector<std::uint8_t>{1, 1, 2, 2, 0, 2, 2, 2});
    CHECK(m.n_rational_tokens == 12);
    CHECK(m.n_tets_uvw_rounding_flat == 0);
    for (std::uint32_t t = 0; t < 2; ++t)
        for (int i = 0; i < 4; ++i) {
            const Vec3& p = m.mesh.pos(m.mesh.vert(Tet{t}, i));
            CHECK(m.mesh.tet_uvw[4 * t + i] == Vec3((p[0] - 1) / 2, p[1] / 2, p[2] / 2));
        }
    // A long rational (from s15c) is rounded to the nearest double.
    const std::string big = "3612891060377632155569350283587121752156197/735771163762987935429711997673117191241728";
    const HexexModel b =
        io::parse_hexex("4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1\n0 1 2 3  0 0 0  " + big + " 0 0  0 1 0  0 0 1\n");
    CHECK(b.mesh.tet_uvw[1][0] == io::nearest_double(mpq_class(big)));
    CHECK(b.n_rational_tokens == 1);
}

TEST_CASE("hexex/uvw orientation is decided on the exact rationals") {
    const std::string pos4 = "4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1\n";
    // Positive exactly, but w = 2^-1100 rounds to 0: accepted, and counted.
    const HexexModel m = io::parse_hexex(pos4 + "0 1 2 3  0 0 0  1 0 0  0 1 0  0 0 1/" + pow2(1100) + "\n");
    CHECK(m.mesh.tet_uvw[3][2] == 0.0);
    CHECK(m.n_tets_uvw_rounding_flat == 1);
    // Exactly flat (d = b/3 + c/7 with b = (1,1,1), c = (1,2,3)) however the doubles round: rejected.
    try {
        static_cast<void>(io::parse_hexex(pos4 + "0 1 2 3  0 0 0  1 1 1  1 2 3  10/21 13/21 16/21\n", "flat.hexex"));
        FAIL("an exactly flat chart was accepted");
    } catch (const ParseError& e) {
        CHECK(std::string(e.what()) == "flat.hexex:7: tet 0: zero volume in UVW (degenerate chart)");
    }
}

TEST_CASE("hexex/walls, features, both") {
    SUBCASE("walls only") {
        const HexexModel m = io::parse_hexex(verts + tets + walls);
        CHECK(m.has_walls);
        CHECK_FALSE(m.has_features);
        REQUIRE(m.walls.size() == 3);
        CHECK(m.walls[2] == std::array<Vert, 3>{Vert{4}, Vert{3}, Vert{2}});
        CHECK(m.wall_dist == std::vector<float>{0.0f, 0.5f, 1.5f});
        // The half-face with the wall's own cycle where it exists: A's faces f3 = (0 2 1) and f0 = (1 2 3);
        // the boundary face (4 3 2) of B is given inward, so its only half-face f0 = (2 3 4) is taken.
        CHECK(m.wall_hf == std::vector<HalfFace>{hf(Tet{0}, 3), hf(Tet{0}, 0), hf(Tet{1}, 0)});
        CHECK_FALSE(same_cycle(m.mesh.hf_verts(m.wall_hf[2]), m.walls[2]));
    }
    SUBCASE("empty wall section") {
        const HexexModel m = io::parse_hexex(verts + tets + "0\n");
        CHECK(m.has_walls);
        CHECK(m.walls.empty());
        CHECK_FALSE(m.has_features);
    }
    SUBCASE("features only") {
        const HexexModel m = io::parse_hexex(verts + tets + features);
        CHECK_FALSE(m.has_walls);
        CHECK(m.has_features);
        CHECK(m.feature_verts == std::vector<Vert>{Vert{0}});
        REQUIRE(m.feature_edges.size() == 1);
        CHECK(m.mesh.edge_v(m.feature_edges[0], 0) == Vert{0});
        CHECK(m.mesh.edge_v(m.feature_edges[0], 1) == Vert{1});
        // (1 0 2) is A's f3 = (0 2 1); (3 2 1) is the interior face seen from B: B's f3 = (1 3 2).
        CHECK(m.feature_faces == std::vector<HalfFace>{hf(Tet{0}, 3), hf(Tet{1}, 3)});
    }
    SUBCASE("empty feature block") {
        const HexexModel m = io::parse_hexex(verts + tets + "0 0 0\n");
        CHECK(m.has_features);
        CHECK_FALSE(m.has_walls);
        CHECK(m.feature_faces.empty());
    }
    SUBCASE("both") {
        const HexexModel m = io::parse_hexex(verts + tets + walls + features);
        CHECK(m.has_walls);
        CHECK(m.has_features);
        CHECK(m.walls.size() == 3);
        CHECK(m.feature_faces.size() == 2);
        CHECK(check_topology(m.mesh).empty());
    }
}

// ---- errors ----------------------------------------------------------------------------------------

TEST_CASE("hexex/every error names the file and the line") {
    struct Case {
        const char* name;
        std::string text;
        std::size_t line;
        std::string phrase;
    };
    const std::string six_verts = "6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n";
    const std::string a15 = "0 1 2 3  0 0 0  1 0 0  0 1 0  0 0\n";
    const std::vector<Case> cases = {
        // truncated
        {"empty file", "", 1, "unexpected end of file: expected the vertex count"},
        {"truncated vertices", "5\n0 0 0\n1 0 0\n", 4, "unexpected end of file: expected vertex 2 of 5"},
        {"no tet count", verts, 7, "unexpected end of file: expected the tet count"},
        {"truncated tets", verts + "2\n" + tet_a, 9, "expected tet 1 of 2"},
        {"truncated walls", verts + tets + "3\n0 2 1 0\n", 12, "expected wall 1 of 3"},
        {"truncated features", verts + tets + "1 1 2\n0\n0 1\n1 0 2\n", 14, "expected feature face 1 of 2"},
        // count mismatch and token counts
        {"more vertices than counted", "4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n" + tets, 6,
         "expected 1 token (the tet count), got 3; more vertex lines than the vertex count says?"},
        {"more tets than counted", verts + "1\n" + tet_a + tet_b, 9,
         "got 16 tokens; more tet lines than the tet count says?"},
        {"more walls than counted", verts + tets + "2\n0 2 1 0\n1 2 3 0.5\n4 3 2 1.5\n", 13,
         "more wall lines than the wall count says?"},
        {"fewer vertices than counted", "6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n" + tets, 7,
         "expected 3 tokens (x y z), got 1; fewer vertex lines than the vertex count says?"},
        {"fewer tets than counted", verts + "3\n" + tet_a + tet_b + walls, 10,
         "got 1; fewer tet lines than the tet count says?"},
        {"short tet line", verts + "2\n" + a15 + tet_b, 8,
         "expected 16 tokens (4 vertex ids and 12 parameters), got 15"},
        {"long vertex line", "5\n0 0 0 0\n", 2, "expected 3 tokens (x y z), got 4"},
        {"wall line without dist", verts + tets + "1\n0 2 1\n", 11, "expected 4 tokens (a b c dist), got 3"},
        {"feature counts on two lines", verts + tets + "1 1\n", 10,
         "expected the wall count (1 integer) or the feature counts"},
        // not a number
        {"count not a number", "five\n", 1, "the vertex count: 'five' is not a non-negative integer"},
        {"position not a number", "5\n0 0 0\n1 abc 0\n", 3, "vertex 1: 'abc' is not a number"},
        {"parameter not a number", verts + "1\n0 1 2 3  0 0 0  1/x 0 0  0 1 0  0 0 1\n", 8,
         "tet 0 corner 1 parameter u: '1/x' is not a number"},
        {"zero denominator", verts + "1\n0 1 2 3  0 0 0  1 0 0  0 1/0 0  0 0 1\n", 8,
         "parameter v: '1/0' has a zero denominator"},
        {"hex float", verts + "1\n0 1 2 3  0 0 0  0x1p0 0 0  0 1 0  0 0 1\n", 8, "'0x1p0' is not a number"},
        {"negative index", verts + "1\n-1 1 2 3  0 0 0  1 0 0  0 1 0  0 0 1\n", 8,
         "tet 0 vertex 0: '-1' is not a non-negative integer"},
        {"fractional index", verts + tets + "1\n0 2 1.5 0\n", 11, "wall 0: '1.5' is not a non-negative integer"},
        {"wall dist not a number", verts + tets + "1\n0 2 1 far\n", 11, "wall 0 dist: 'far' is not a number"},
        // non-finite
        {"infinite position", "5\n0 inf 0\n", 2, "vertex 0: 'inf' is not finite"},
        {"nan parameter", verts + "1\n0 1 2 3  nan 0 0  1 0 0  0 1 0  0 0 1\n", 8, "'nan' is not finite"},
        {"overflowing decimal", "5\n0 0 1e999\n", 2, "'1e999' is outside the range of double"},
        {"overflowing rational", verts + "1\n0 1 2 3  0 0 0  1" + std::string(400, '0') + "/3 0 0  0 1 0  0 0 1\n", 8,
         "is outside the range of double"},
        {"infinite wall dist", verts + tets + "1\n0 2 1 -inf\n", 11, "'-inf' is not finite"},
        // indices
        {"tet index out of range", verts + "1\n0 1 2 7  0 0 0  1 0 0  0 1 0  0 0 1\n", 8,
         "tet 0: vertex index 7 out of range [0, 5)"},
        {"tet index repeated", verts + "2\n" + tet_a + "1 2 2 4  1 0 0  0 1 0  0 1 0  1 1 1\n", 9,
         "tet 1: vertex 2 repeated"},
        {"wall index out of range", verts + tets + "1\n0 2 9 0\n", 11, "wall 0: vertex index 9 out of range [0, 5)"},
        {"feature vertex out of range", verts + tets + "1 0 0\n5\n", 11,
         "feature vertex 0: vertex index 5 out of range"},
        // not mesh elements
        {"wall not a face", verts + tets + "2\n0 2 1 0\n0 1 4 0\n", 12,
         "wall 1: triangle (0 1 4) is not a face of the mesh"},
        {"degenerate wall", verts + tets + "1\n0 0 1 0\n", 11, "wall 0: triangle (0 0 1) is not a face of the mesh"},
        {"feature edge not an edge", verts + tets + "0 1 0\n0 4\n", 11,
         "feature edge 0: (0 4) is not an edge of the mesh"},
        {"feature face not a face", verts + tets + "0 0 1\n0 1 4\n", 11,
         "feature face 0: triangle (0 1 4) is not a face"},
        // volumes
        {"flat in XYZ", "4\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n1\n0 1 2 3  0 0 0  1 0 0  0 1 0  0 0 1\n", 7,
         "tet 0: zero volume in XYZ (degenerate)"},
        {"inverted in XYZ", verts + "2\n" + tet_a + "2 1 3 4  0 1 0  1 0 0  0 0 1  1 1 1\n", 9,
         "tet 1: negative volume in XYZ (inverted)"},
        {"flat in UVW", verts + "2\n0 1 2 3  0 0 0  1 0 0  0 1 0  1 1 0\n" + tet_b, 8,
         "tet 0: zero volume in UVW (degenerate chart)"},
        {"flipped in UVW", verts + "2\n" + tet_a + "1 2 3 4  0 1 0  1 0 0  0 0 1  1 1 1\n", 9,
         "tet 1: negative volume in UVW (flipped chart)"},
        {"flipped in UVW, rational", verts + "1\n0 1 2 3  0 0 0  0 1/2 0  1/2 0 0  0 0 1/2\n", 8,
         "tet 0: negative volume in UVW"},
        // mesh structure (from_arrays' messages, placed at the first tet they name)
        {"loose vertex", verts + "1\n" + tet_a, 6, "vertex 4 is used by no tet"},
        {"overlapping tets",
         "5\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0.1 0.1 0.1\n2\n" + tet_a + "4 1 2 3  0 0 0  1 0 0  0 1 0  0 0 1\n", 8,
         "tets 0 and 1 lie on the same side of their shared face (overlap)"},
        {"non-manifold face", six_verts + "2 2 2\n3\n" + tet_a + tet_b + "1 2 3 5  1 0 0  0 1 0  0 0 1  2 2 2\n", 9,
         "face (1 2 3) is shared by 3 tets (non-manifold)"},
        // trailing content
        {"garbage after features", verts + tets + walls + features + "junk\n", 19,
         "trailing content after the feature block: 'junk'"},
        {"garbage after tets", verts + tets + "junk\n", 10, "the wall count: 'junk' is not a non-negative integer"},
        {"garbage after walls", verts + tets + walls + "x y\n", 14,
         "expected the feature counts line 'FV FE FF' or the end of the file after 3 walls, got 2 tokens"},
    };
    TempDir d;
    for (const Case& c : cases) {
        const std::string name = c.name;
        CAPTURE(name);
        const fs::path p = d.file("bad.hexex", c.text);
        try {
            static_cast<void>(io::read_hexex(p));
            FAIL_CHECK(str("accepted: ", c.name));
        } catch (const ParseError& e) {
            const std::string what = e.what();
            CAPTURE(what);
            CHECK(e.file == p.string());
            CHECK(e.line == c.line);
            CHECK(what.rfind(str(p.string(), ':', c.line, ": "), 0) == 0);
            CHECK(what.find(c.phrase) != std::string::npos);
        }
    }
    // Every ParseError is a std::runtime_error, and an unreadable file has no line.
    try {
        static_cast<void>(io::read_hexex(d.path / "missing.hexex"));
        FAIL("a missing file was read");
    } catch (const std::runtime_error& e) {
        const auto* pe = dynamic_cast<const ParseError*>(&e);
        REQUIRE(pe != nullptr);
        CHECK(pe->line == 0);
        CHECK(std::string(e.what()).find("missing.hexex: cannot open for reading") != std::string::npos);
    }
    try {
        static_cast<void>(io::read_hexex(d.path));
        FAIL("a directory was read");
    } catch (const ParseError& e) {
        CHECK(e.line == 0);
        CHECK(std::string(e.what()).find("is a directory") != std::string::npos);
    }
}

// ---- writer ----------------------------------------------------------------------------------------

TEST_CASE("hexex/round trip is byte-stable") {
    const std::string rational = verts +
                                 "2\n"
                                 "0 1 2 3  -1/2 0 0  0/1 0 0  -2/4 1/2 0  -1/2 0 1/2\n"
                                 "1 2 3 4  0 0 0  -1/2 1/2 0  -1/3 0 1/2  0 1/2 1/2\n";
    for (const std::string& text : {verts + tets, verts + tets + walls, verts + tets + features,
                                    verts + tets + walls + features, rational + walls}) {
        const HexexModel a = io::parse_hexex(text);
        const std::string s1 = to_text(a);
        const HexexModel b = io::parse_hexex(s1);
        const std::string s2 = to_text(b);
        CHECK(s1 == s2);
        CHECK(b.mesh.vert_pos == a.mesh.vert_pos);
        CHECK(b.mesh.tet_vert == a.mesh.tet_vert);
        CHECK(b.mesh.tet_uvw == a.mesh.tet_uvw);
        CHECK(b.walls == a.walls);
        CHECK(b.wall_hf == a.wall_hf);
        CHECK(b.wall_dist == a.wall_dist);
        CHECK(b.has_walls == a.has_walls);
        CHECK(b.has_features);  // the block is always written
        CHECK(b.feature_verts == a.feature_verts);
        CHECK(b.feature_edges == a.feature_edges);
        CHECK(b.feature_faces == a.feature_faces);
        CHECK(b.exact_uvw == a.exact_uvw);
        // Only -1/3 is no double; the dyadic rationals are written as their (exact) decimals.
        CHECK(b.n_rational_tokens == (text == rational + walls ? 1u : 0u));
    }
    // The exact text of a small model: 17 digits for positions, shortest for parameters and dists, a
    // rational where the exact value is no double — or, without exact values, its nearest double.
    const std::string small =
        "4\n0.1 0 0\n1 0 0\n0 1 0\n0 0 1\n1\n0 1 2 3  2/6 0 0  1/2 0 0  0 1 0  0 0 1\n1\n0 2 1 "
        "21.632673263549805\n";
    CHECK(to_text(io::parse_hexex(small)) ==
          "4\n0.10000000000000001 0 0\n1 0 0\n0 1 0\n0 0 1\n1\n"
          "0 1 2 3 1/3 0 0 0.5 0 0 0 1 0 0 0 1\n1\n0 2 1 21.632673\n0 0 0\n");
    CHECK(to_text(io::parse_hexex(small, "small", {.keep_exact = false})) ==
          "4\n0.10000000000000001 0 0\n1 0 0\n0 1 0\n0 0 1\n1\n"
          "0 1 2 3 0.3333333333333333 0 0 0.5 0 0 0 1 0 0 0 1\n1\n0 2 1 21.632673\n0 0 0\n");
}

TEST_CASE("hexex/equals_double") {
    using io::equals_double;
    CHECK(equals_double(mpq_class(0), 0.0));
    CHECK(equals_double(mpq_class(0), -0.0));
    CHECK(equals_double(mpq_class(1, 2), 0.5));
    CHECK(equals_double(mpq_class(-3, 1024), -3.0 / 1024));
    CHECK_FALSE(equals_double(mpq_class(1, 3), 1.0 / 3));
    CHECK_FALSE(equals_double(mpq_class(1, 10), 0.1));
    CHECK(equals_double(mpq_class(0.1), 0.1));  // 0.1's double is a dyadic rational
    CHECK_FALSE(equals_double(mpq_class(1, 2), 0.25));
    const mpz_class two53 = mpz_class(1) << 53;
    CHECK(equals_double(mpq_class(two53), 0x1p53));
    CHECK_FALSE(equals_double(mpq_class(two53 + 1), 0x1p53));                        // 54 bits: no double
    CHECK(equals_double(mpq_class(mpz_class(1) << 1000), 0x1p1000));                 // big integers with zeros
    CHECK(equals_double(mpq_class(mpz_class(1), mpz_class(1) << 1074), 0x1p-1074));  // the least subnormal
    CHECK_FALSE(equals_double(mpq_class(mpz_class(1), mpz_class(1) << 1075), 0.0));
    CHECK_FALSE(equals_double(mpq_class(mpz_class(1) << 1100), std::numeric_limits<double>::infinity()));
    std::mt19937_64 rng(7);
    for (int i = 0; i < 2000; ++i) {
        const double x = std::ldexp(static_cast<double>(rng() >> 11), static_cast<int>(rng() % 200) - 150);
        REQUIRE(equals_double(mpq_class(x), x));
        REQUIRE_FALSE(equals_double(mpq_class(x) + mpq_class(mpz_class(1), mpz_class(1) << 1100), x));
    }
}

TEST_CASE("hexex/exact parameters are kept, and survive read -> write -> read") {
    // Decimal tokens are their doubles exactly; rationals canonical; long ones kept whole.
    const std::string big = "3612891060377632155569350283587121752156197/735771163762987935429711997673117191241728";
    const std::string text = verts +
                             "2\n"
                             "0 1 2 3  0.1 0 0  1.1 0 0  0.1 1/3 0  0.1 0 2/6\n"
                             "1 2 3 4  1 0 0  0 1/3 0  0 0 1/3  " +
                             big + " 1/3 1/3\n" + walls + features;
    const HexexModel m = io::parse_hexex(text);
    REQUIRE(m.has_exact());
    REQUIRE(m.exact_uvw.size() == 8);
    CHECK(m.exact_uvw[0][0] == mpq_class(0.1));
    CHECK(m.exact_uvw[0][0] != mpq_class(1, 10));
    CHECK(m.exact_uvw[2][1] == mpq_class(1, 3));
    CHECK(m.exact_uvw[3][2].get_num() == 1);  // canonical
    CHECK(m.exact_uvw[7][0] == mpq_class(big));
    for (std::size_t c = 0; c < 8; ++c)
        for (int k = 0; k < 3; ++k)
            CHECK(m.mesh.tet_uvw[c][k] == io::nearest_double(m.exact_uvw[c][static_cast<std::size_t>(k)]));
    const std::string s1 = to_text(m);
    CHECK(s1.find(big) != std::string::npos);
    CHECK(s1.find(" 1/3 ") != std::string::npos);
    const HexexModel b = io::parse_hexex(s1);
    CHECK(b.exact_uvw == m.exact_uvw);
    CHECK(b.mesh.tet_uvw == m.mesh.tet_uvw);
    CHECK(to_text(b) == s1);
    // Without keeping them: nothing kept, the same doubles, the same (exact) orientation decisions.
    const HexexModel d = io::parse_hexex(text, "d", {.keep_exact = false});
    CHECK_FALSE(d.has_exact());
    CHECK(d.mesh.tet_uvw == m.mesh.tet_uvw);
    CHECK(d.n_rational_tokens == m.n_rational_tokens);
    CHECK(to_text(d).find('/') == std::string::npos);
    // The writer refuses exact values that disagree with the doubles, or of the wrong count.
    HexexModel bad = m;
    bad.mesh.tet_uvw[2][1] = 0.5;  // exact 1/3
    CHECK_THROWS_AS(io::write_hexex(std::cout, bad), std::invalid_argument);
    bad = m;
    bad.exact_uvw[0][0] = mpq_class(1, 10);  // its nearest double is 0.1, which tet_uvw holds: fine
    CHECK(to_text(bad).find("1/10") != std::string::npos);
    bad.exact_uvw.pop_back();
    CHECK_THROWS_AS(io::write_hexex(std::cout, bad), std::invalid_argument);
    // The exactly-flat chart is rejected with and without exact values kept.
    const std::string flat = "4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1\n0 1 2 3  0 0 0  1 1 1  1 2 3  10/21 13/21 16/21\n";
    for (const bool keep : {true, false})
        CHECK_THROWS_AS(static_cast<void>(io::parse_hexex(flat, "flat", {.keep_exact = keep})), ParseError);
}

TEST_CASE("hexex/write to a path is atomic and validates first") {
    TempDir d;
    HexexModel m = io::parse_hexex(verts + tets + walls + features);
    const fs::path p = d.path / "out.hexex";
    io::write_hexex(p, m);
    CHECK(slurp(p) == to_text(m));
    CHECK(to_text(io::read_hexex(p)) == slurp(p));
    // Invalid models throw std::invalid_argument and leave the file alone.
    m.wall_dist.pop_back();
    CHECK_THROWS_AS(io::write_hexex(p, m), std::invalid_argument);
    m.wall_dist.push_back(std::numeric_limits<float>::infinity());
    CHECK_THROWS_AS(io::write_hexex(p, m), std::invalid_argument);
    m.wall_dist.back() = 1.5f;
    m.feature_verts.push_back(Vert{99});
    CHECK_THROWS_AS(io::write_hexex(p, m), std::invalid_argument);
    m.feature_verts.pop_back();
    CHECK(slurp(p) == to_text(m));
    CHECK_THROWS_AS(io::write_hexex(d.path / "no_such_dir" / "x.hexex", m), std::runtime_error);
}

// ---- the MC3D samples ------------------------------------------------------------------------------

TEST_CASE("hexex/every MC3D sample loads, is valid and round-trips") {
    const fs::path root = data_root() / "mc3d-samples";
    std::vector<fs::path> files = files_under(root, ".hexex");
    if (files.empty()) {
        MESSAGE(str("no MC3D samples under ", root.string(), " (set HEXCOLLAPSE_DATA); skipping"));
        return;
    }
    std::sort(files.begin(), files.end());
    std::ostringstream table;
    table << "\n"
          << std::left << std::setw(34) << "file" << std::right << std::setw(6) << "V" << std::setw(6) << "T"
          << std::setw(7) << "walls" << std::setw(6) << "bnd" << std::setw(6) << "int" << std::setw(5) << "FV"
          << std::setw(5) << "FE" << std::setw(6) << "FF" << std::setw(9) << "rational" << std::setw(7) << "%"
          << std::setw(9) << "read ms"
          << "\n";
    double total_ms = 0;
    for (const fs::path& f : files) {
        CAPTURE(f.string());
        const auto t0 = std::chrono::steady_clock::now();
        const HexexModel m = io::read_hexex(f);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        total_ms += ms;
        const TetMesh& mesh = m.mesh;
        CHECK(mesh.n_tets() > 0);
        CHECK(m.has_walls);
        CHECK(m.walls.size() > 0);
        CHECK(m.wall_hf.size() == m.walls.size());
        CHECK(std::all_of(m.wall_hf.begin(), m.wall_hf.end(), [](HalfFace h) { return h.valid(); }));
        const auto violations = check_topology(mesh);
        CHECK_MESSAGE(violations.empty(), first_violation(violations));

        // Facts about the data: which walls are boundary faces, and how are they oriented?
        std::uint32_t n_bnd_walls = 0, n_bnd_outward = 0, n_dist0 = 0, n_ff_bnd = 0;
        std::set<std::array<std::uint32_t, 3>> wall_faces;
        for (std::size_t w = 0; w < m.walls.size(); ++w) {
            const HalfFace h = m.wall_hf[w];
            // The reader's contract: a wall's half-face is that triangle, in some orientation.
            auto a = m.walls[w];
            auto b = mesh.hf_verts(h);
            std::array<std::uint32_t, 3> ka{a[0].v, a[1].v, a[2].v}, kb{b[0].v, b[1].v, b[2].v};
            std::sort(ka.begin(), ka.end());
            std::sort(kb.begin(), kb.end());
            CHECK(ka == kb);
            wall_faces.insert(ka);
            if (mesh.is_boundary(h)) {
                ++n_bnd_walls;
                n_bnd_outward += same_cycle(b, a);
            }
            n_dist0 += m.wall_dist[w] == 0.0f;
        }
        std::uint32_t n_bnd_faces = 0;
        for (std::uint32_t i = 0; i < 4 * mesh.n_tets(); ++i) n_bnd_faces += mesh.is_boundary(HalfFace{i});
        // REFERENCE-NOTES 1.1/1.3: every mesh-boundary face is a wall, and each wall is listed once.
        CHECK(n_bnd_walls == n_bnd_faces);
        CHECK(wall_faces.size() == m.walls.size());
        for (const HalfFace h : m.feature_faces) n_ff_bnd += mesh.is_boundary(h);
        const std::uint64_t n_tokens = 12ull * mesh.n_tets();
        table << std::left << std::setw(34) << f.stem().string().substr(0, 33) << std::right << std::setw(6)
              << mesh.n_verts() << std::setw(6) << mesh.n_tets() << std::setw(7) << m.walls.size() << std::setw(6)
              << n_bnd_walls << std::setw(6) << m.walls.size() - n_bnd_walls << std::setw(5) << m.feature_verts.size()
              << std::setw(5) << m.feature_edges.size() << std::setw(6) << m.feature_faces.size() << std::setw(9)
              << m.n_rational_tokens << std::setw(7) << std::fixed << std::setprecision(1)
              << 100.0 * static_cast<double>(m.n_rational_tokens) / static_cast<double>(n_tokens) << std::setw(9)
              << std::setprecision(2) << ms << "\n";
        MESSAGE(str(f.filename().string(), ": V=", mesh.n_verts(), " T=", mesh.n_tets(), " walls=", m.walls.size(),
                    " (boundary ", n_bnd_walls, " of ", n_bnd_faces, " boundary faces, given outward ", n_bnd_outward,
                    ", distinct faces ", wall_faces.size(), ", dist 0: ", n_dist0,
                    ") features V/E/F=", m.feature_verts.size(), "/", m.feature_edges.size(), "/",
                    m.feature_faces.size(), " (F on boundary ", n_ff_bnd, ") rational tokens ", m.n_rational_tokens,
                    "/", n_tokens, " uvw flat after rounding ", m.n_tets_uvw_rounding_flat, " read ", ms, " ms"));

        // Our own output of the sample is byte-stable and keeps every double.
        const std::string s1 = to_text(m);
        const HexexModel b = io::parse_hexex(s1, "rewritten " + f.filename().string());
        CHECK(to_text(b) == s1);
        CHECK(b.mesh.vert_pos == mesh.vert_pos);
        CHECK(b.mesh.tet_uvw == mesh.tet_uvw);
        CHECK(b.walls == m.walls);
        CHECK(b.wall_hf == m.wall_hf);
        CHECK(b.wall_dist == m.wall_dist);
        CHECK(b.feature_edges == m.feature_edges);
        CHECK(b.feature_faces == m.feature_faces);
        CHECK(b.exact_uvw == m.exact_uvw);
        CHECK(b.n_rational_tokens <= m.n_rational_tokens);  // dyadic rationals come back as decimals
    }
    table << "total read time " << std::setprecision(1) << total_ms << " ms for " << files.size() << " files";
    MESSAGE(table.str());
}
