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
    static constexpr std::array<std::array<int, 3>, 6> perms{
        {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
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

namespace {

// TetGen's sizes for these bounds (its quality refinement makes small counts coarse-grained).
TetMesh box_153() {
    return synth::tetgen_shape({synth::Shape::box, 100});
}
TetMesh box_22() {
    return synth::tetgen_shape({synth::Shape::box, 10});
}
TetMesh ball_356() {
    return synth::tetgen_shape({synth::Shape::ball, 150});
}
TetMesh ball_86() {
    return synth::tetgen_shape({synth::Shape::ball, 20});
}
TetMesh grid_2() {
    return kuhn_grid(2);
}
TetMesh grid_3() {
    return kuhn_grid(3);
}
TetMesh ring_3() {
    return edge_ring(3);
}
TetMesh ring_6() {
    return edge_ring(6);
}
TetMesh fan_2() {
    return boundary_fan(2);
}
TetMesh fan_4() {
    return boundary_fan(4);
}

struct Variant {
    const char* name;
    TetMesh (*make)();
};

// 16 variants, selected by the first input byte; the TetGen shapes take half of the selector space.
constexpr std::array<Variant, 16> variants{{
    {"tetgen box", box_153},
    {"tetgen box", box_153},
    {"tetgen box", box_153},
    {"tetgen box", box_153},
    {"tetgen ball", ball_356},
    {"tetgen ball", ball_356},
    {"tetgen ball", ball_86},
    {"tetgen box", box_22},
    {"kuhn grid 2", grid_2},
    {"kuhn grid 3", grid_3},
    {"single tet", single_tet},
    {"two tets", two_tets},
    {"edge ring 3", ring_3},
    {"edge ring 6", ring_6},
    {"boundary fan 2", fan_2},
    {"boundary fan 4", fan_4},
}};

}  // namespace

const TetMesh& start_mesh(std::uint8_t selector, std::string* name) {
    static std::array<std::unique_ptr<TetMesh>, variants.size()> cache;
    static std::array<std::string, variants.size()> names;
    const std::size_t i = selector % variants.size();
    if (!cache[i]) {
        cache[i] = std::make_unique<TetMesh>(variants[i].make());
        names[i] = str(variants[i].name, " ", cache[i]->n_tets(), " tets");
    }
    if (name) *name = names[i];
    return *cache[i];
}

}  // namespace hexc::fuzz
