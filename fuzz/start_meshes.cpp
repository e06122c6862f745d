#include "start_meshes.hpp"

#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "core/str.hpp"
#include "synth/tetgen_shapes.hpp"

namespace hexc::fuzz {

namespace {

using Quad = std::array<std::uint32_t, 4>;

}  // namespace

TetMesh single_tet() {
    const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const std::vector<Quad> t = {{0, 1, 2, 3}};
    return TetMesh::from_arrays(p, t);
}

TetMesh two_tets() {
    const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, 1}, {0.3, 0.3, -1}};
    const std::vector<Quad> t = {{0, 1, 2, 3}, {0, 2, 1, 4}};
    return TetMesh::from_arrays(p, t);
}

TetMesh edge_ring(int k) {
    std::vector<Vec3> p = {{0, 0, -1}, {0, 0, 1}};
    for (int i = 0; i < k; ++i) {
        const double a = 2 * std::numbers::pi * i / k;
        p.emplace_back(std::cos(a), std::sin(a), 0.0);
    }
    std::vector<Quad> t;
    for (int i = 0; i < k; ++i)
        t.push_back({0, 1, static_cast<std::uint32_t>(2 + i), static_cast<std::uint32_t>(2 + (i + 1) % k)});
    return TetMesh::from_arrays(p, t, {}, OrientationPolicy::fix);
}

TetMesh boundary_fan(int k) {
    std::vector<Vec3> p = {{0, 0, -1}, {0, 0, 1}};
    for (int i = 0; i <= k; ++i) {
        const double a = std::numbers::pi * i / k;
        p.emplace_back(std::cos(a), std::sin(a), 0.0);
    }
    std::vector<Quad> t;
    for (int i = 0; i < k; ++i)
        t.push_back({0, 1, static_cast<std::uint32_t>(2 + i), static_cast<std::uint32_t>(3 + i)});
    return TetMesh::from_arrays(p, t, {}, OrientationPolicy::fix);
}

TetMesh kuhn_grid(int n) {
    const auto N = static_cast<std::uint32_t>(n + 1);
    auto id = [&](std::uint32_t x, std::uint32_t y, std::uint32_t z) { return x + N * (y + N * z); };
    std::vector<Vec3> p;
    for (std::uint32_t z = 0; z < N; ++z)
        for (std::uint32_t y = 0; y < N; ++y)
            for (std::uint32_t x = 0; x < N; ++x) p.emplace_back(x, y, z);
    static constexpr std::array<std::array<int, 3>, 6> perms{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
    std::vector<Quad> t;
    for (std::uint32_t z = 0; z + 1 < N; ++z)
        for (std::uint32_t y = 0; y + 1 < N; ++y)
            for (std::uint32_t x = 0; x + 1 < N; ++x)
                for (const auto& pi : perms) {
                    // the monotone lattice path from (x,y,z) to (x+1,y+1,z+1) through the axes in order pi
                    std::array<std::uint32_t, 3> c{x, y, z};
                    Quad q{};
                    q[0] = id(c[0], c[1], c[2]);
                    for (int s = 0; s < 3; ++s) {
                        ++c[static_cast<std::size_t>(pi[static_cast<std::size_t>(s)])];
                        q[static_cast<std::size_t>(s + 1)] = id(c[0], c[1], c[2]);
                    }
                    t.push_back(q);
                }
    return TetMesh::from_arrays(p, t, {}, OrientationPolicy::fix);
}

const TetMesh& start_mesh(std::uint8_t selector, std::string* name) {
    // 16 variants; the TetGen shapes take half of the selector space.
    static std::array<std::unique_ptr<TetMesh>, 16> cache;
    static std::array<std::string, 16> names;
    const std::size_t i = selector % 16u;
    if (!cache[i]) {
        TetMesh m;
        std::string n;
        switch (i) {
            case 0: case 1: case 2: case 3:
                m = synth::tetgen_shape({synth::Shape::box, 100});  // 153 tets
                n = "tetgen box";
                break;
            case 4: case 5:
                m = synth::tetgen_shape({synth::Shape::ball, 150});  // 356 tets
                n = "tetgen ball";
                break;
            case 6: m = synth::tetgen_shape({synth::Shape::ball, 20}); n = "tetgen ball"; break;  // 86 tets
            case 7: m = synth::tetgen_shape({synth::Shape::box, 10}); n = "tetgen box"; break;    // 22 tets
            case 8: m = kuhn_grid(2); n = "kuhn grid 2"; break;
            case 9: m = kuhn_grid(3); n = "kuhn grid 3"; break;
            case 10: m = single_tet(); n = "single tet"; break;
            case 11: m = two_tets(); n = "two tets"; break;
            case 12: m = edge_ring(3); n = "edge ring 3"; break;
            case 13: m = edge_ring(6); n = "edge ring 6"; break;
            case 14: m = boundary_fan(2); n = "boundary fan 2"; break;
            default: m = boundary_fan(4); n = "boundary fan 4"; break;
        }
        names[i] = str(n, " ", m.n_tets(), " tets");
        cache[i] = std::make_unique<TetMesh>(std::move(m));
    }
    if (name) *name = names[i];
    return *cache[i];
}

}  // namespace hexc::fuzz
