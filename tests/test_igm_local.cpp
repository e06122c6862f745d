/// engine/igm's block-local stage (refine_block_locally) on a block the untanglers leave inverted: block 16
/// of fandisk (MC3D samples) under its coarsest quantization after the collapse, as compute_igm hands it to
/// the stage on 2026-12-22 (54 vertices, 115 tets, one tet inverted with every free vertex's star kernel
/// empty). Main's compute_igm needed a mesh refinement round and a new Tutte map for it.
#include <doctest/doctest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "core/predicates.hpp"
#include "igm/igm.hpp"

using namespace hexc;

namespace {

struct FixtureVert {
    double u, v, w, x, y, z;
    int fixed;
};

// igm position (u, v, w) in the unit cube, XYZ position, 1 on the block's boundary (hex floats: exact)
const FixtureVert kVerts[] = {
    {0x1p+0, 0x0p+0, 0x0p+0, 0x1.c9d451fc4c166p-1, -0x1.04e69f05ea24dp-4, 0x1.e07fed20296b3p-3, 1},
    {0x1p+0, 0x0p+0, 0x1p+0, 0x1.c9d451fc4c166p-1, 0x1.f8969a0ad8a11p-3, 0x1.73b0813cab82p-3, 1},
    {0x1p+0, 0x1.a8559ee13f88cp-1, 0x1p+0, 0x1.9360d0247021dp-2, 0x1.b8088509bf9c6p-3, 0x1.57b41bfbdf091p-9, 1},
    {0x1p+0, 0x1.4fca69b7cb7a6p-1, 0x1p+0, 0x1.f26b723ee1bd2p-2, 0x1.ced1bf7ad4b27p-3, 0x1.0d3f4df3a8d9bp-4, 1},
    {0x1p+0, 0x1.58a162b1978b4p-1, 0x0p+0, 0x1.e31337eb28d86p-2, -0x1.5ea87c8b6bd97p-4, 0x1.c449dbec2480fp-4, 1},
    {0x1p+0, 0x1.00c8936e6a88cp-1, 0x0p+0, 0x1.24fce746cb967p-1, -0x1.3929670196d8fp-4, 0x1.4c5f394b7b289p-3, 1},
    {0x1p+0, 0x1.b0fea1c4900a5p-1, 0x0p+0, 0x1.848909289daep-2, -0x1.8e68ae3f430bfp-4, 0x1.6b5e1cebc9115p-5, 1},
    {0x1p+0, 0x1.f2d803ac6f79ap-2, 0x1p+0, 0x1.2b9e492bc2fc7p-1, 0x1.e04102ff8ec1p-3, 0x1.d351159c49774p-4, 1},
    {0x1p+0, 0x1.4a4724afb223bp-2, 0x1p+0, 0x1.5fa0f9096bb99p-1, 0x1.ec9752977c88ep-3, 0x1.2fbe33acd5b68p-3, 1},
    {0x1p+0, 0x1.552a8ce6c40f4p-2, 0x0p+0, 0x1.5aaf35e310dbfp-1, -0x1.1e9a6f826edabp-4, 0x1.97b5aea3161a2p-3, 1},
    {0x1p+0, 0x1.544c6a68f23b7p-3, 0x0p+0, 0x1.91f4f50a02b84p-1, -0x1.0e0bac05ace83p-4, 0x1.c6aa087ca643dp-3, 1},
    {0x1p+0, 0x1.49e7301d71e31p-3, 0x1p+0, 0x1.9465e89225311p-1, 0x1.f4434e3369b9dp-3, 0x1.5b3fa6defc7a4p-3, 1},
    {0x0p+0, 0x1p+0, 0x1.e4ad49166722dp-1, 0x1.2cb7ab87c099bp-3, 0x1.b0ecb6ea3adb7p-3, 0x1.334c1aae81b11p-4, 1},
    {0x0p+0, 0x1p+0, 0x1.eec95f31fbe26p-2, 0x1.2425fd295bdp-3, 0x1.174407e943d61p-4, 0x1.a8173bc7309f9p-4, 1},
    {0x0p+0, 0x1p+0, 0x1.29d4eb2b487ep-5, 0x1.2130b502147d2p-3, -0x1.23fa38757c55dp-4, 0x1.f871f1ba0b0bfp-4, 1},
    {0x1p+0, 0x1.de446e6a50ab7p-1, 0x1.c79b02638fc82p-2, 0x1.340cc8d873a05p-2, 0x1.87e65f9ff413fp-5, -0x1.e20e05cce18fp-5, 1},
    {0x1.b79a6ac31bb92p-2, 0x1p+0, 0x0p+0, 0x1.b35447b188cdcp-3, -0x1.8059e061d880ep-4, 0x1.f0e3e6fa803dap-5, 1},
    {0x0p+0, 0x1.29d01df591a26p-2, 0x1p+0, 0x1.56a90a3b83196p-1, 0x1.00042c4d90dap-2, 0x1.edce78c31c9adp-3, 1},
    {0x1p+0, 0x1p+0, 0x0p+0, 0x1.39620e6698da2p-2, -0x1.c0d3aa0877bf8p-4, -0x1.a112762a88402p-6, 1},
    {0x0p+0, 0x1.97d7ef6c5518ap-1, 0x1p+0, 0x1.2d360d065658cp-2, 0x1.d8d8d1305e5b2p-3, 0x1.049d2c33ba3afp-3, 1},
    {0x1.7fa60af0a7cfp-4, 0x1p+0, 0x1p+0, 0x1.54a399d6c046dp-3, 0x1.c8780287df1d9p-3, 0x1.c8d897817edf7p-5, 1},
    {0x1p+0, 0x1p+0, 0x1.bffd6e0429cbcp-4, 0x1.2cff2e36ae6ffp-2, -0x1.135876470304dp-4, -0x1.15ef024719d16p-6, 1},
    {0x1p+0, 0x0p+0, 0x1.9eafefb7e3e7dp-2, 0x1.c9d451fc4c166p-1, 0x1.dbc0f503090bcp-5, 0x1.8cd0ba55b3556p-3, 1},
    {0x1p+0, 0x1.02b2bde8dfbebp-4, 0x1.09edcf06acbe1p-1, 0x1.c4e585c99f334p-1, 0x1.5e004883421c4p-4, 0x1.3a19e515dd3a8p-3, 1},
    {0x0p+0, 0x1p+0, 0x0p+0, 0x1.213ed11718e77p-3, -0x1.529f7e66ec2bcp-4, 0x1.fdaf0f8e26c85p-4, 1},
    {0x1p+0, 0x1p+0, 0x1p+0, 0x1.3f8a270524e8fp-2, 0x1.9d0515320c5bep-3, -0x1.27956ae100c6ep-4, 1},
    {0x0p+0, 0x1p+0, 0x1p+0, 0x1.2da1750dfce65p-3, 0x1.d16d63163fed2p-3, 0x1.1c895ccf3d32ep-4, 1},
    {0x0p+0, 0x0p+0, 0x1p+0, 0x1.c9d451fc4c166p-1, 0x1.02c6897d24508p-2, 0x1.09a710a26c898p-2, 1},
    {0x0p+0, 0x0p+0, 0x1.f65a7006155f3p-1, 0x1.c9d451fc4c166p-1, 0x1.f9e044511de83p-3, 0x1.0aae916dbfab5p-2, 1},
    {0x1p+0, 0x0p+0, 0x1.09f3cfadee79fp-1, 0x1.c9d451fc4c166p-1, 0x1.81e3b4e606458p-4, 0x1.859bc71746a94p-3, 1},
    {0x0p+0, 0x0p+0, 0x1.57d3a59f0c7a6p-1, 0x1.c9d451fc4c166p-1, 0x1.37ffa895274a7p-3, 0x1.011f7d838b146p-2, 1},
    {0x1p+0, 0x1.5125b7443cb55p-1, 0x1.cb4d8f4203e2p-2, 0x1.ed3158f3c85bap-2, 0x1.b84c0c5465c8p-5, 0x1.11a59bed189d2p-4, 1},
    {0x1.5fc0cfa947c11p-1, 0x0p+0, 0x1.ba9770ee3faa6p-1, 0x1.c9d451fc4c166p-1, 0x1.a99323f93a6dp-3, 0x1.ae2d0d0d173dep-3, 1},
    {0x0p+0, 0x0p+0, 0x1.0a6499278157bp-1, 0x1.c9d451fc4c166p-1, 0x1.b48179a0fad88p-4, 0x1.f1e5e6327bed7p-3, 1},
    {0x1.30cf4b29ab617p-1, 0x0p+0, 0x1.fbf1c7a4777aap-1, 0x1.c9d451fc4c165p-1, 0x1.f91dda621e9cep-3, 0x1.b604f872fed4ep-3, 1},
    {0x0p+0, 0x1.09c3d007fb6d5p-1, 0x0p+0, 0x1.01b57bbace302p-1, -0x1.173c167637ab6p-4, 0x1.96a09b1f78b33p-3, 1},
    {0x1p+0, 0x1p+0, 0x1.918cd31af857cp-1, 0x1.f9d9fed51469dp-3, 0x1.a4efc461b4192p-3, -0x1.93abb6edd9d66p-7, 1},
    {0x0p+0, 0x0p+0, 0x1.e60527e7ae604p-3, 0x1.c9d451fc4c165p-1, 0x1.484664094c9d1p-6, 0x1.0193f22d08597p-2, 1},
    {0x1.1d9472f2ed2e1p-1, 0x1.97b060ed25bd3p-1, 0x1p+0, 0x1.730b26e25d796p-2, 0x1.c7798265f0596p-3, 0x1.e98b7d559b312p-5, 1},
    {0x1.25d8ebb6d0f26p-1, 0x1.9665c04349112p-2, 0x1p+0, 0x1.4419680d19e26p-1, 0x1.f0d2b31a4ee34p-3, 0x1.6cfe85014680cp-3, 1},
    {0x1.331e1030a7f71p-1, 0x1.b969e07dfca9cp-6, 0x1.e6cd40562fe8cp-1, 0x1.c58a9dbf24f83p-1, 0x1.fe4fc2d9cb266p-3, 0x1.b606dca1d5234p-3, 0},
    {0x1p+0, 0x1.d791a80d89e0cp-5, 0x1.ad4354e0202e5p-1, 0x1.b804d98394748p-1, 0x1.8f43eb906c7f2p-3, 0x1.7183fa664f8c8p-3, 1},
    {0x0p+0, 0x1p+0, 0x1.9899ae2e3c83ap-1, 0x1.29f8580700c1fp-3, 0x1.52e41affc65d9p-3, 0x1.58be338f93fc6p-4, 1},
    {0x0p+0, 0x0p+0, 0x1.cce74740c8a4p-5, 0x1.c9d451fc4c165p-1, -0x1.0bde6ceecd7d7p-5, 0x1.13b2c3b13cb1ap-2, 1},
    {0x0p+0, 0x1.53b52e66c799p-3, 0x0p+0, 0x1.88b253437451cp-1, -0x1.baa3515abeca3p-5, 0x1.0cc6a704d8bb9p-2, 1},
    {0x0p+0, 0x0p+0, 0x0p+0, 0x1.c9d451fc4c166p-1, -0x1.98930c96b1756p-5, 0x1.15b079acc017cp-2, 1},
    {0x1.71fd81f47e9f9p-1, 0x1p+0, 0x1p+0, 0x1.1dfd3d712f8c3p-2, 0x1.0b0459be886b8p-2, -0x1.a552d2e68c7dp-5, 1},
    {0x1.989d00b6b1917p-1, 0x1p+0, 0x1.d8d8ac23a9a71p-1, 0x1.2164f04fdc07ep-2, 0x1.b33a1a768fb8cp-3, -0x1.26cc2f8f2cd2fp-7, 1},
    {0x1.79ae90d6b982ap-1, 0x1.f66bf990ed9b5p-4, 0x1p+0, 0x1.adafe4eb021bep-1, 0x1.384b9278cfd0ep-2, 0x1.740de679f11b2p-3, 1},
    {0x1.acd6ae94bd3dcp-1, 0x1.b5095ebbb2beap-1, 0x1.b56395f81fb3bp-1, 0x1.a689c55387523p-2, 0x1.4f31ae2c43229p-3, 0x1.60c5fcfa8374p-5, 0},
    {0x1.e7cd7be2c0b8p-1, 0x1.3897b5151973p-4, 0x1.831485a68de4fp-1, 0x1.af1d1d4738a3cp-1, 0x1.5a9a9453366e4p-3, 0x1.706db6fb2191cp-3, 0},
    {0x1.e559e6c8bfd85p-1, 0x1.6721a2ad7bd58p-4, 0x1.0bfebbb1c22b5p-2, 0x1.ade4a38327675p-1, 0x1.cf60238165754p-7, 0x1.a622e7c9f6768p-3, 0},
    {0x1.c0dfe16f40be8p-1, 0x1.dfed41d77b9a4p-1, 0x1.a8d26dfc7b19ap-2, 0x1.40bb044993f17p-2, 0x1.bb76da8425265p-5, 0x1.06732f30529bcp-6, 0},
    {0x1.aa0bae40e0376p-1, 0x1.dacce8c761a15p-1, 0x1.e6366c3373d96p-1, 0x1.594aa6f3c1312p-2, 0x1.b23f4bcbfe5aap-3, -0x1.967d61b199728p-8, 0},
};

const std::array<std::uint32_t, 4> kTets[] = {
    {39, 10, 17, 9},
    {38, 5, 35, 4},
    {6, 21, 18, 16},
    {14, 35, 24, 16},
    {47, 25, 15, 36},
    {30, 10, 44, 17},
    {51, 30, 32, 10},
    {32, 11, 40, 41},
    {26, 20, 19, 12},
    {27, 40, 1, 34},
    {44, 10, 9, 17},
    {43, 37, 0, 44},
    {10, 22, 23, 51},
    {28, 40, 17, 27},
    {34, 40, 28, 27},
    {1, 41, 34, 40},
    {34, 40, 32, 28},
    {47, 15, 49, 36},
    {47, 25, 49, 15},
    {49, 15, 2, 31},
    {32, 17, 40, 39},
    {10, 17, 32, 39},
    {32, 39, 40, 11},
    {10, 39, 32, 11},
    {41, 11, 40, 1},
    {32, 10, 30, 17},
    {17, 28, 30, 32},
    {40, 28, 17, 32},
    {4, 6, 35, 38},
    {41, 11, 23, 50},
    {11, 10, 23, 51},
    {11, 50, 41, 32},
    {10, 51, 11, 32},
    {53, 25, 2, 49},
    {39, 9, 17, 35},
    {17, 44, 35, 9},
    {50, 29, 41, 32},
    {52, 15, 49, 6},
    {35, 14, 13, 16},
    {35, 6, 16, 13},
    {4, 6, 49, 31},
    {42, 20, 12, 19},
    {45, 0, 44, 43},
    {31, 7, 3, 49},
    {16, 21, 13, 6},
    {31, 4, 5, 49},
    {49, 2, 3, 31},
    {10, 33, 51, 30},
    {44, 33, 10, 30},
    {44, 37, 10, 33},
    {10, 0, 22, 37},
    {44, 0, 10, 37},
    {22, 33, 51, 10},
    {37, 33, 22, 10},
    {15, 52, 21, 6},
    {36, 15, 49, 52},
    {9, 31, 5, 49},
    {9, 38, 5, 35},
    {39, 38, 9, 35},
    {51, 29, 50, 32},
    {49, 25, 2, 15},
    {49, 7, 3, 39},
    {19, 39, 17, 35},
    {38, 39, 19, 35},
    {38, 13, 19, 42},
    {36, 13, 38, 42},
    {38, 42, 19, 20},
    {36, 42, 38, 20},
    {38, 6, 35, 13},
    {38, 35, 19, 13},
    {52, 6, 38, 13},
    {21, 6, 52, 13},
    {41, 32, 34, 40},
    {41, 29, 1, 32},
    {1, 32, 34, 41},
    {38, 53, 49, 47},
    {38, 53, 2, 49},
    {4, 6, 38, 49},
    {38, 47, 49, 36},
    {52, 49, 38, 6},
    {46, 38, 53, 2},
    {39, 8, 9, 7},
    {9, 7, 49, 39},
    {8, 11, 39, 10},
    {46, 47, 53, 38},
    {8, 39, 9, 10},
    {48, 39, 40, 17},
    {47, 38, 20, 36},
    {38, 2, 3, 49},
    {40, 48, 11, 39},
    {9, 39, 49, 38},
    {40, 48, 17, 27},
    {48, 1, 27, 40},
    {31, 7, 49, 9},
    {49, 3, 38, 39},
    {1, 11, 40, 48},
    {38, 20, 46, 47},
    {49, 4, 5, 38},
    {9, 49, 5, 38},
    {51, 50, 11, 32},
    {11, 51, 23, 50},
    {50, 51, 23, 29},
    {29, 30, 32, 51},
    {22, 33, 29, 51},
    {21, 52, 36, 13},
    {51, 22, 23, 29},
    {36, 52, 38, 13},
    {53, 25, 49, 47},
    {51, 33, 29, 30},
    {15, 36, 21, 52},
    {36, 49, 38, 52},
    {46, 47, 25, 53},
    {41, 50, 23, 29},
    {31, 15, 6, 49},
    {46, 53, 25, 2},
};

igm::BlockMap fixture_block() {
    igm::BlockMap bm;
    bm.size = {1, 1, 1};
    std::uint32_t id = 0;
    for (const FixtureVert& f : kVerts) {
        bm.verts.push_back(Vert{id++});
        bm.igm.emplace_back(f.u, f.v, f.w);
        bm.xyz.emplace_back(f.x, f.y, f.z);
        bm.fixed.push_back(static_cast<std::uint8_t>(f.fixed));
        bm.free_verts += f.fixed ? 0 : 1;
    }
    for (const auto& t : kTets) bm.tets.push_back(t);
    bm.inverted_final = igm::count_inverted(bm.igm, bm.tets);
    return bm;
}

double volume(const igm::BlockMap& bm, const std::array<std::uint32_t, 4>& q, bool map) {
    const auto& p = map ? bm.igm : bm.xyz;
    return (p[q[1]] - p[q[0]]).cross(p[q[2]] - p[q[0]]).dot(p[q[3]] - p[q[0]]) / 6;
}

}  // namespace

TEST_CASE("igm/block-local stage: Newton and splits in the block's own tets make a stuck block bijective") {
    const igm::BlockMap before = fixture_block();
    REQUIRE(before.inverted_final > 0);
    // the XYZ tets are positive (the stage's children inherit that)
    for (const auto& q : before.tets) REQUIRE(orient3d(before.xyz[q[0]], before.xyz[q[1]], before.xyz[q[2]], before.xyz[q[3]]) > 0);
    igm::BlockMap bm = before;
    const bool ok = igm::refine_block_locally(bm, igm::IgmOptions{});
    REQUIRE(ok);
    CHECK(bm.inverted_final == 0);
    CHECK(igm::count_inverted(bm.igm, bm.tets) == 0);
    CHECK(bm.tets.size() >= before.tets.size());
    CHECK(bm.igm.size() == before.igm.size() + bm.local_splits);
    CHECK(bm.verts.size() == bm.igm.size());
    // boundary positions unchanged, new vertices free; the map still tiles the cuboid
    double mapped = 0, xyz = 0, xyz_before = 0;
    for (std::size_t i = 0; i < before.igm.size(); ++i)
        if (before.fixed[i]) CHECK(bm.igm[i] == before.igm[i]);
    for (std::size_t i = before.igm.size(); i < bm.igm.size(); ++i) CHECK(bm.fixed[i] == 0);
    for (const auto& q : bm.tets) {
        CHECK(orient3d(bm.xyz[q[0]], bm.xyz[q[1]], bm.xyz[q[2]], bm.xyz[q[3]]) > 0);
        mapped += volume(bm, q, true);
        xyz += volume(bm, q, false);
    }
    for (const auto& q : before.tets) xyz_before += volume(before, q, false);
    CHECK(mapped == doctest::Approx(1.0).epsilon(1e-9));
    CHECK(xyz == doctest::Approx(xyz_before).epsilon(1e-9));
    // deterministic
    igm::BlockMap again = before;
    REQUIRE(igm::refine_block_locally(again, igm::IgmOptions{}));
    CHECK(again.igm == bm.igm);
    CHECK(again.tets == bm.tets);
}

TEST_CASE("igm/block-local stage: a block it cannot repair is left unchanged") {
    igm::BlockMap bm = fixture_block();
    igm::IgmOptions opt;
    opt.local_passes = 0;  // Newton alone, no splits
    opt.newton_rounds = 1;
    opt.newton_iters = 1;
    const igm::BlockMap before = bm;
    if (!igm::refine_block_locally(bm, opt)) {
        CHECK(bm.igm == before.igm);
        CHECK(bm.tets == before.tets);
        CHECK(bm.inverted_final == before.inverted_final);
    } else {
        CHECK(igm::count_inverted(bm.igm, bm.tets) == 0);
    }
}
