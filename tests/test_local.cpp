#include <doctest/doctest.h>

#include <algorithm>

#include "core/local.hpp"
#include "core/predicates.hpp"

using namespace hexc;

TEST_CASE("local/faces are opposite their vertex and outward") {
    const Vec3 p[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const Vec3 centroid = (p[0] + p[1] + p[2] + p[3]) / 4;
    for (int lf = 0; lf < 4; ++lf) {
        const auto& f = local::face_vert[lf];
        for (const auto v : f) CHECK(v != lf);
        // outward: the centroid is on the negative side of the face's right-hand normal
        CHECK(orient3d(p[f[0]], p[f[1]], p[f[2]], centroid) < 0);
    }
}

TEST_CASE("local/edges, opposite edges and edge-face incidence agree") {
    for (int k = 0; k < 6; ++k) {
        const auto [a, b] = local::edge_vert[k];
        CHECK(a < b);
        CHECK(local::edge_of[a][b] == k);
        CHECK(local::edge_of[b][a] == k);
        const auto [c, d] = local::edge_vert[local::opposite_edge(k)];
        CHECK((c != a && c != b && d != a && d != b));
        for (const auto f : local::edge_face[k]) {
            CHECK(f != a);
            CHECK(f != b);
            const auto& fe = local::face_edge[f];
            CHECK(std::find(fe.begin(), fe.end(), k) != fe.end());
        }
    }
    for (int lf = 0; lf < 4; ++lf)
        for (const auto k : local::face_edge[lf]) {
            CHECK(local::edge_vert[k][0] != lf);
            CHECK(local::edge_vert[k][1] != lf);
        }
}

TEST_CASE("local/others_even gives a positively oriented relabeling") {
    const Vec3 p[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
            if (a == b) continue;
            const auto [c, d] = local::others_even[a][b];
            CHECK(orient3d(p[a], p[b], p[c], p[d]) > 0);
        }
}
