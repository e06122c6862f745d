#include "synth/tetgen_shapes.hpp"

#include <tetgen.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "core/str.hpp"
#include "mesh/spatial_sort.hpp"

namespace hexc::synth {

namespace {

struct Surface {
    std::vector<Vec3> pts;
    std::vector<std::vector<int>> polys;  // one polygon per facet
    double volume = 0;
};

Surface box_surface() {
    Surface s;
    for (int i = 0; i < 8; ++i) s.pts.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
    s.polys = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    s.volume = 1.0;
    return s;
}

Surface ball_surface(int subdivisions) {
    Surface s;
    const double g = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<Vec3> p = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                           {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
    for (auto& x : p) x.normalize();
    std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
                                         {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                         {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
                                         {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    for (int it = 0; it < subdivisions; ++it) {
        std::map<std::pair<int, int>, int> mid;
        auto midpoint = [&](int a, int b) {
            const auto key = std::minmax(a, b);
            const auto found = mid.find(key);
            if (found != mid.end()) return found->second;
            p.push_back((p[a] + p[b]).normalized());
            return mid[key] = static_cast<int>(p.size()) - 1;
        };
        std::vector<std::array<int, 3>> g2;
        for (const auto& t : f) {
            const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
            g2.push_back({t[0], ab, ca});
            g2.push_back({t[1], bc, ab});
            g2.push_back({t[2], ca, bc});
            g2.push_back({ab, bc, ca});
        }
        f = std::move(g2);
    }
    s.pts = p;
    for (const auto& t : f) s.polys.push_back({t[0], t[1], t[2]});
    double vol = 0;
    for (const auto& t : f) vol += p[t[0]].dot(p[t[1]].cross(p[t[2]])) / 6.0;
    s.volume = std::abs(vol);
    return s;
}

}  // namespace

const char* to_string(Shape s) { return s == Shape::box ? "box" : "ball"; }

TetMesh tetgen_shape(const ShapeOptions& opt) {
    // Ball: about T^(2/3) surface triangles, so the surface does not dictate the tet count.
    int subdivisions = 0;
    while (subdivisions < 7 && 20.0 * std::pow(4.0, subdivisions + 1) <= 0.8 * std::pow(opt.target_tets, 2.0 / 3.0))
        ++subdivisions;
    const Surface s = opt.shape == Shape::box ? box_surface() : ball_surface(subdivisions);
    tetgenio in, out;
    in.firstnumber = 0;
    in.numberofpoints = static_cast<int>(s.pts.size());
    in.pointlist = new REAL[3 * s.pts.size()];
    for (std::size_t i = 0; i < s.pts.size(); ++i)
        for (int k = 0; k < 3; ++k) in.pointlist[3 * i + k] = s.pts[i][k];
    in.numberoffacets = static_cast<int>(s.polys.size());
    in.facetlist = new tetgenio::facet[s.polys.size()];
    in.facetmarkerlist = nullptr;
    for (std::size_t i = 0; i < s.polys.size(); ++i) {
        tetgenio::facet& f = in.facetlist[i];
        tetgenio::init(&f);
        f.numberofpolygons = 1;
        f.polygonlist = new tetgenio::polygon[1];
        tetgenio::init(&f.polygonlist[0]);
        f.polygonlist[0].numberofvertices = static_cast<int>(s.polys[i].size());
        f.polygonlist[0].vertexlist = new int[s.polys[i].size()];
        for (std::size_t j = 0; j < s.polys[i].size(); ++j) f.polygonlist[0].vertexlist[j] = s.polys[i][j];
    }
    // TetGen -q meshes average about half the -a bound per tet: measured 1e5 -> 0.99e5 (box), 1.06e5 (ball).
    const double max_vol = 2.1 * s.volume / std::max<std::uint32_t>(opt.target_tets, 1);
    std::string sw = str("pq", opt.radius_edge, "a", max_vol, "Q");
    std::vector<char> sw_c(sw.begin(), sw.end());
    sw_c.push_back('\0');
    try {
        tetrahedralize(sw_c.data(), &in, &out);
    } catch (...) {
        throw std::runtime_error(str("TetGen failed on shape ", to_string(opt.shape), " with switches ", sw));
    }
    std::vector<Vec3> pos(static_cast<std::size_t>(out.numberofpoints));
    for (int i = 0; i < out.numberofpoints; ++i)
        pos[i] = Vec3(out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]);
    std::vector<std::array<std::uint32_t, 4>> tets(static_cast<std::size_t>(out.numberoftetrahedra));
    for (int i = 0; i < out.numberoftetrahedra; ++i)
        for (int k = 0; k < 4; ++k) tets[i][k] = static_cast<std::uint32_t>(out.tetrahedronlist[4 * i + k]);
    // TetGen's orientation convention is the opposite of ours for some versions: let the builder fix it.
    TetMesh m = TetMesh::from_arrays(pos, tets, {}, OrientationPolicy::fix);
    if (opt.spatial_sort) (void)spatial_sort(m);
    return m;
}

}  // namespace hexc::synth
