// A host program on the installed hexcollapse: builds a bar of three unit cubes (tets, walls at x = 1
// and x = 2, identity charts) from plain arrays and runs the pipeline through the public API three ways:
// the coarsest quantization (zero blocks: collapsed), a quantization given per arc, and an invalid one.
// Exit 0 when every check holds; each failed check prints what it expected.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "io/api/hexcollapse.hpp"

namespace {

int failures = 0;

void expect(bool ok, const std::string& what) {
    if (!ok) {
        std::fprintf(stderr, "FAILED: %s\n", what.c_str());
        ++failures;
    }
}

/// The bar [0,3]x[0,1]x[0,1], n x n x n sub-cubes per unit cube, each cut into 6 positive tets around
/// its main diagonal (Kuhn), so the cube faces are triangulated consistently.
struct Bar {
    std::vector<double> positions;
    std::vector<std::uint32_t> tets, walls;
};

Bar make_bar(std::uint32_t n) {
    Bar b;
    const std::uint32_t nx = 3 * n + 1, ny = n + 1;
    auto id = [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) { return i + nx * (j + ny * k); };
    for (std::uint32_t k = 0; k < ny; ++k)
        for (std::uint32_t j = 0; j < ny; ++j)
            for (std::uint32_t i = 0; i < nx; ++i)
                b.positions.insert(b.positions.end(), {double(i) / n, double(j) / n, double(k) / n});
    // the 6 paths from corner 0 to corner 7 of a cube, one tet each: corners (0, a, a+b, 7)
    const int axes[6][2] = {{0, 1}, {1, 0}, {1, 2}, {2, 1}, {2, 0}, {0, 2}};
    for (std::uint32_t k = 0; k < n; ++k)
        for (std::uint32_t j = 0; j < n; ++j)
            for (std::uint32_t i = 0; i < 3 * n; ++i)
                for (const auto& ax : axes) {
                    std::uint32_t c[3] = {i, j, k};
                    const std::uint32_t v0 = id(c[0], c[1], c[2]);
                    ++c[ax[0]];
                    const std::uint32_t v1 = id(c[0], c[1], c[2]);
                    ++c[ax[1]];
                    const std::uint32_t v2 = id(c[0], c[1], c[2]);
                    const std::uint32_t v3 = id(i + 1, j + 1, k + 1);
                    // orientation: (v1 - v0, v2 - v0, v3 - v0) is positive iff the axis pair is even
                    const bool even = (ax[0] + 1) % 3 == ax[1];
                    if (even) b.tets.insert(b.tets.end(), {v0, v1, v2, v3});
                    else b.tets.insert(b.tets.end(), {v0, v2, v1, v3});
                }
    // walls: the faces of the planes x = 1 and x = 2 (the Kuhn cut of each square along j == k diagonal)
    for (const std::uint32_t i : {n, 2 * n})
        for (std::uint32_t k = 0; k < n; ++k)
            for (std::uint32_t j = 0; j < n; ++j) {
                const std::uint32_t a = id(i, j, k), bb = id(i, j + 1, k), c = id(i, j + 1, k + 1), d = id(i, j, k + 1);
                b.walls.insert(b.walls.end(), {a, bb, c, a, c, d});
            }
    return b;
}

hexcollapse::InputArrays arrays(const Bar& b) {
    hexcollapse::InputArrays in;
    in.positions = b.positions;
    in.tets = b.tets;
    in.wall_faces = b.walls;
    return in;
}

/// Coarsest: one hex along x for the whole bar, so two of the three blocks have zero thickness and are
/// collapsed; the result is the quantization's hex count and valid.
void coarsest(const Bar& bar) {
    std::uint64_t collapse_calls = 0, stages = 0;
    auto progress = [&](const hexcollapse::Progress& p) {
        ++stages;
        if (p.stage == hexcollapse::Stage::collapse && p.done > 0) ++collapse_calls;
    };
    hexcollapse::Pipeline p = hexcollapse::Pipeline::from_arrays(arrays(bar), progress);
    const hexcollapse::ComplexInfo c0 = p.info();
    expect(c0.blocks == 3 && c0.patches == 16 && c0.arcs == 28 && c0.nodes == 16,
           "the bar's complex is 3 blocks, 16 patches, 28 arcs, 16 nodes; got " + std::to_string(c0.blocks) + " " +
               std::to_string(c0.patches) + " " + std::to_string(c0.arcs) + " " + std::to_string(c0.nodes));
    p.quantize_coarsest();
    const hexcollapse::ComplexInfo q = p.info();
    expect(q.zero_blocks == 2, "coarsest: 2 zero blocks, got " + std::to_string(q.zero_blocks));
    expect(q.hexes == 1, "coarsest: 1 hex, got " + std::to_string(q.hexes));
    const hexcollapse::CollapseSummary s = p.collapse({}, progress);
    expect(s.after.blocks == 1 && s.after.zero_arcs == 0,
           "collapse: 1 block left without zero arcs, got " + std::to_string(s.after.blocks) + " blocks, " +
               std::to_string(s.after.zero_arcs) + " zero arcs");
    expect(s.operations() > 0 && collapse_calls == s.operations(),
           "collapse progress: one call per operator (" + std::to_string(s.operations()) + "), got " +
               std::to_string(collapse_calls));
    const hexcollapse::HexMesh h = p.mesh({}, progress);
    expect(h.n_hexes() == 1 && h.expected_hexes == 1, "coarsest: 1 hex, got " + std::to_string(h.n_hexes()));
    expect(h.valid(), "coarsest: a valid hex mesh (min SJ " + std::to_string(h.min_scaled_jacobian) + ")");
    expect(h.n_vertices() == 8 && h.hexes.size() == 8, "coarsest: 8 vertices");
    expect(stages >= 6, "progress: build, collapse, map, extract reported");
}

/// A quantization given per arc: 2 along x per block, 1 across. 3 blocks of 2 x 1 x 1 hexes = 6, and the
/// hex vertices span the bar.
void given(const Bar& bar) {
    hexcollapse::Pipeline p = hexcollapse::Pipeline::from_arrays(arrays(bar));
    const auto paths = p.arc_vertices();
    std::vector<std::int32_t> len(paths.size());
    for (std::size_t a = 0; a < paths.size(); ++a) {
        const double* u = &bar.positions[3 * paths[a].front()];
        const double* v = &bar.positions[3 * paths[a].back()];
        len[a] = std::abs(u[0] - v[0]) > 0.5 ? 2 : 1;
    }
    p.set_quantization(len);
    expect(p.info().hexes == 6 && p.info().zero_arcs == 0, "given: 6 hexes, no zeros");
    const hexcollapse::CollapseSummary s = p.collapse();
    expect(s.operations() == 0, "given: nothing to collapse");
    const hexcollapse::HexMesh h = p.mesh({1, 0, 4});
    expect(h.n_hexes() == 6 && h.valid(), "given: 6 valid hexes, got " + std::to_string(h.n_hexes()));
    double xmax = 0;
    for (std::size_t i = 0; i < h.positions.size(); i += 3) xmax = std::max(xmax, h.positions[i]);
    expect(std::abs(xmax - 3) < 1e-9, "given: the hexes reach x = 3");
    expect(std::abs(h.avg_scaled_jacobian - 1) < 1e-6, "given: unit cubes' scaled Jacobian 1");
    expect(h.sj_histogram[19] == 6, "given: all 6 hexes in the top scaled-Jacobian bin");

    // an invalid quantization (one x arc 3: opposite sides differ) is refused, naming the rule, and the
    // previous one stays
    std::vector<std::int32_t> bad = len;
    for (std::size_t a = 0; a < bad.size(); ++a)
        if (bad[a] == 2) {
            bad[a] = 3;
            break;
        }
    bool threw = false;
    try {
        p.set_quantization(bad);
    } catch (const hexcollapse::Error& e) {
        threw = e.kind() == hexcollapse::Error::Kind::quantization &&
                std::string(e.what()).find("quant.") != std::string::npos;
        if (!threw) std::fprintf(stderr, "unexpected error: %s\n", e.what());
    }
    expect(threw, "an invalid quantization throws Error(quantization) naming the rule");
    expect(p.quantization() == len, "the previous quantization stays after a refused one");
}

void bad_input(const Bar& bar) {
    std::vector<std::uint32_t> tets = bar.tets;
    tets[5] = 100000;
    hexcollapse::InputArrays in = arrays(bar);
    in.tets = tets;
    bool threw = false;
    try {
        (void)hexcollapse::Pipeline::from_arrays(in);
    } catch (const hexcollapse::Error& e) {
        threw = e.kind() == hexcollapse::Error::Kind::input;
    }
    expect(threw, "an out-of-range vertex index throws Error(input)");

    // steps out of order are Error(state); an unreadable file is Error(input) naming it
    hexcollapse::Pipeline p = hexcollapse::Pipeline::from_arrays(arrays(bar));
    threw = false;
    try {
        (void)p.mesh();
    } catch (const hexcollapse::Error& e) {
        threw = e.kind() == hexcollapse::Error::Kind::state;
    }
    expect(threw, "mesh() before a quantization throws Error(state)");
    threw = false;
    try {
        (void)hexcollapse::Pipeline::from_file("no/such/model.hexex");
    } catch (const hexcollapse::Error& e) {
        threw = e.kind() == hexcollapse::Error::Kind::input &&
                std::string(e.what()).find("no/such/model.hexex") != std::string::npos;
        if (!threw) std::fprintf(stderr, "unexpected error: %s\n", e.what());
    }
    expect(threw, "a missing file throws Error(input) naming the file");
}

}  // namespace

int main() {
    try {
        const Bar bar = make_bar(2);
        coarsest(bar);
        given(bar);
        bad_input(bar);
    } catch (const hexcollapse::Error& e) {
        std::fprintf(stderr, "FAILED: unexpected hexcollapse::Error: %s\n", e.what());
        return 1;
    }
    if (failures == 0) std::printf("hexcollapse %s consumer: all checks passed\n", hexcollapse::version().c_str());
    return failures == 0 ? 0 : 1;
}
