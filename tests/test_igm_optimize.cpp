/// engine/igm/optimize: the symmetric Dirichlet energy's gradient, and the global optimisation of an
/// assembled map on generated models (lower energy, every block still bijective, patches still stitched,
/// nodes and arcs unchanged).
#include <doctest/doctest.h>

#include <algorithm>
#include <random>

#include "igm/igm.hpp"
#include "igm/optimize.hpp"
#include "synth/tmesh_gen.hpp"

using namespace hexc;

TEST_CASE("igm_optimize/symmetric Dirichlet: 1 at a rotation, its gradient matches finite differences") {
    const std::array<Vec3, 4> ref{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
    const double vol = 1.0 / 6.0;
    // a rotation about z by 30 degrees, shifted: energy vol · (3 + 3) / 6 = vol
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.5235987755982988, Vec3::UnitZ()).toRotationMatrix();
    std::array<Vec3, 4> u;
    for (int k = 0; k < 4; ++k) u[std::size_t(k)] = rot * ref[std::size_t(k)] + Vec3(2, -1, 0.5);
    std::array<Vec3, 4> g;
    CHECK(igm::symmetric_dirichlet(u, ref, &g) == doctest::Approx(vol));
    for (const Vec3& gk : g) CHECK(gk.norm() < 1e-12);  // a minimum
    // a distorted tet: analytic gradient against central differences
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> d(-0.2, 0.2);
    for (int trial = 0; trial < 5; ++trial) {
        for (int k = 0; k < 4; ++k) u[std::size_t(k)] = 1.7 * ref[std::size_t(k)] + Vec3(d(rng), d(rng), d(rng));
        const double e = igm::symmetric_dirichlet(u, ref, &g);
        REQUIRE(std::isfinite(e));
        CHECK(e > vol);
        for (int k = 0; k < 4; ++k)
            for (int c = 0; c < 3; ++c) {
                const double h = 1e-6;
                auto up = u, dn = u;
                up[std::size_t(k)][c] += h, dn[std::size_t(k)][c] -= h;
                const double fd = (igm::symmetric_dirichlet(up, ref, nullptr) - igm::symmetric_dirichlet(dn, ref, nullptr)) / (2 * h);
                CHECK(g[std::size_t(k)][c] == doctest::Approx(fd).epsilon(1e-5));
            }
    }
    // a flipped tet has no finite energy
    std::swap(u[1], u[2]);
    CHECK(std::isinf(igm::symmetric_dirichlet(u, ref, nullptr)));
}

TEST_CASE("igm_optimize/the optimised map has lower distortion, stays bijective and stitched") {
    for (const std::uint64_t seed : {5u, 9u}) {
        CAPTURE(seed);
        synth::TMeshOptions o;
        o.blocks = 10;
        o.domain = synth::Domain::L;
        o.seed = seed;
        o.features = true;
        o.target_tets = 2000;
        synth::GeneratedTMesh g = synth::generate_tmesh(o);
        synth::random_quantization(g.info, g.model->cx, seed + 17, 0.0);
        const Model& md = *g.model;
        igm::IntegerGridMap map = igm::compute_igm(md.mesh, md.emb, md.cx);
        REQUIRE(map.bijective_blocks() == map.blocks.size());
        const igm::IntegerGridMap before = map;
        const igm::DistortionStats st = igm::optimize_distortion(map);
        MESSAGE("seed ", seed, ": energy ", st.energy_before, " -> ", st.energy_after, ", ", st.iterations,
                " iterations, ", st.variables, " free vertices");
        CHECK_FALSE(st.reverted);
        CHECK(st.variables > 0);
        CHECK(st.energy_after < st.energy_before);
        CHECK(st.energy_after >= 1.0 - 1e-9);  // 1 only at a uniform scaling of every tet
        // every block still bijective (exact)
        for (const igm::BlockMap& bm : map.blocks) CHECK(igm::count_inverted(bm.igm, bm.tets) == 0);
        // nodes and arc vertices did not move; patch maps and block maps agree through the side maps
        std::vector<Vert> on_arcs;
        for (const igm::ArcMap& am : map.arcs) on_arcs.insert(on_arcs.end(), am.verts.begin(), am.verts.end());
        std::sort(on_arcs.begin(), on_arcs.end());
        bool moved_inside = false;
        for (std::size_t b = 0; b < map.blocks.size(); ++b) {
            const igm::BlockMap& bm = map.blocks[b];
            for (std::size_t i = 0; i < bm.verts.size(); ++i) {
                if (std::binary_search(on_arcs.begin(), on_arcs.end(), bm.verts[i])) CHECK(bm.igm[i] == before.blocks[b].igm[i]);
                moved_inside = moved_inside || (bm.igm[i] != before.blocks[b].igm[i]);
            }
            for (const igm::SideMap& s : bm.sides) {
                const igm::PatchMap& pm = map.patches[s.patch.v];
                for (std::size_t j = 0; j < pm.verts.size(); ++j) {
                    const auto it = std::lower_bound(bm.verts.begin(), bm.verts.end(), pm.verts[j]);
                    REQUIRE(it != bm.verts.end());
                    const Vec3 at = Vec3(double(s.origin[0]), double(s.origin[1]), double(s.origin[2])) +
                                    pm.st[j].x() * Vec3(double(s.es[0]), double(s.es[1]), double(s.es[2])) +
                                    pm.st[j].y() * Vec3(double(s.et[0]), double(s.et[1]), double(s.et[2]));
                    CHECK((at - bm.igm[std::size_t(it - bm.verts.begin())]).norm() < 1e-9 * (1 + at.norm()));
                }
            }
        }
        CHECK(moved_inside);
        // deterministic
        igm::IntegerGridMap again = before;
        (void)igm::optimize_distortion(again);
        for (std::size_t b = 0; b < map.blocks.size(); ++b) CHECK(again.blocks[b].igm == map.blocks[b].igm);
    }
}
