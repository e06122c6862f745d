#include <doctest/doctest.h>

#include <functional>

#include "check/check_topology.hpp"
#include "fixtures.hpp"
#include "mesh/ops.hpp"

using namespace hexc;

namespace {

/// Applies `mutate` to a fresh valid mesh (refined once so free lists are non-empty) and returns the
/// rule of the first violation.
std::string rule_after(const std::function<void(TetMesh&)>& mutate) {
    TetMesh m = fixtures::tetgen_ball(800);
    const auto r = split_tet(m, Tet{5}, Eigen::Vector4d(0.25, 0.25, 0.25, 0.25));
    REQUIRE(r.ok());
    REQUIRE(remove_vertex(m, r.v).ok());  // leaves dead ids on every free list
    REQUIRE(first_violation(check_topology(m)) == "");
    mutate(m);
    const auto v = check_topology(m);
    return v.empty() ? std::string("valid") : v.front().rule;
}

/// An interior tet whose four neighbours all have larger ids. check_topology reports in id order, so a
/// mutation of this tet's own row is reported by the rule of that row, not first as an adjacency mismatch
/// seen from a neighbour (which id order alone decided; the ball is spatially sorted).
Tet interior_tet(const TetMesh& m) {
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        if (!m.alive(Tet{t})) continue;
        bool first = true;
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace o = m.opp(hf(Tet{t}, lf));
            first = first && o.valid() && tet_of(o).v > t;
        }
        if (first) return Tet{t};
    }
    return Tet{};
}

}  // namespace

TEST_CASE("check_topology/every rule fires on its mutation") {
    CHECK(rule_after([](TetMesh&) {}) == "valid");
    CHECK(rule_after([](TetMesh& m) { m.tet_edge.push_back(Edge{}); }) == "store.size");
    CHECK(rule_after([](TetMesh& m) { m.free_tet(interior_tet(m)); }) != "valid");  // dangling adjacency
    CHECK(rule_after([](TetMesh& m) {
              const Tet t = interior_tet(m);
              m.tet_vert[4 * t.v + 1] = m.tet_vert[4 * t.v];
          }) == "tet.vert");
    CHECK(rule_after([](TetMesh& m) {
              const Tet t = interior_tet(m);
              std::swap(m.tet_edge[6 * t.v], m.tet_edge[6 * t.v + 5]);
          }) == "tet.edge");
    CHECK(rule_after([](TetMesh& m) {
              const Tet t = interior_tet(m);
              const HalfFace o = m.tet_adj[4 * t.v];
              m.tet_adj[o.v] = HalfFace{};  // one-sided
          }) == "adj.involution");
    CHECK(rule_after([](TetMesh& m) {
              // glue two faces that are not the same triangle
              const Tet t = interior_tet(m);
              const HalfFace o0 = m.tet_adj[4 * t.v], o1 = m.tet_adj[4 * t.v + 1];
              m.tet_adj[4 * t.v] = o1;
              m.tet_adj[4 * t.v + 1] = o0;
              m.tet_adj[o0.v] = hf(t, 1);
              m.tet_adj[o1.v] = hf(t, 0);
          }) == "adj.triple");
    CHECK(rule_after([](TetMesh& m) {
              // unglue an interior face on both sides: a hole, both sides "boundary"
              const Tet t = interior_tet(m);
              const HalfFace o = m.tet_adj[4 * t.v];
              m.tet_adj[o.v] = HalfFace{};
              m.tet_adj[4 * t.v] = HalfFace{};
          }) == "adj.manifold");
    CHECK(rule_after([](TetMesh& m) {
              // a second edge with the same endpoints as edge 0, used by one tet
              const Edge e0 = m.edge(interior_tet(m), 0);
              const Edge dup = m.alloc_edge(m.edge_v(e0, 0), m.edge_v(e0, 1));
              m.edge_hf[dup.v] = m.edge_hf[e0.v];
              m.tet_edge[6 * interior_tet(m).v] = dup;
          }) == "edge.duplicate");
    CHECK(rule_after([](TetMesh& m) {
              const Tet t = interior_tet(m);
              m.edge_hf[m.edge(t, 0).v] = hf(t, local::edge_face[5][0]);  // a face not containing edge 0
              // edge 0 is (0,1); faces containing it are 2 and 3; edge 5's faces are 0 and 1
          }) == "edge.anchor");
    CHECK(rule_after([](TetMesh& m) {
              const Tet t = interior_tet(m);
              m.vert_hf[m.vert(t, 0).v] = hf(t, 0);  // face 0 is opposite vertex 0
          }) == "vert.anchor");
    CHECK(rule_after([](TetMesh& m) {
              const Tet t = interior_tet(m);
              m.vert_pos[m.vert(t, 0).v] += 10.0 * Vec3(1, 1, 1);  // flips some tet of its star
          }) == "tet.volume");
    CHECK(rule_after([](TetMesh& m) { m.tet_free = Tet{}; }) == "free.list");
    CHECK(rule_after([](TetMesh& m) { m.edge_free = Edge{}; }) == "free.list");
    CHECK(rule_after([](TetMesh& m) { m.vert_free = Vert{}; }) == "free.list");
    CHECK(rule_after([](TetMesh& m) { m.vert_free = m.vert(interior_tet(m), 0); }) == "free.list");
    CHECK(rule_after([](TetMesh& m) {
              (void)m.alloc_edge(m.vert(interior_tet(m), 0), m.vert(interior_tet(m), 2));
          }) != "valid");  // an edge used by no tet (and possibly duplicate)
    CHECK(rule_after([](TetMesh& m) { (void)m.alloc_vert(Vec3(9, 9, 9)); }) == "vert.used");
}

TEST_CASE("check_topology/all violations on request, each naming elements") {
    TetMesh m = fixtures::tetgen_ball(800);
    const Tet t = interior_tet(m);
    m.tet_adj[m.tet_adj[4 * t.v].v] = HalfFace{};
    m.vert_pos[m.vert(t, 1).v] += 10.0 * Vec3(1, 1, 1);
    const auto first = check_topology(m);
    const auto all = check_topology(m, {.all = true});
    CHECK(first.size() == 1);
    CHECK(all.size() > 2);
    CHECK(first_violation(all).find("tet ") != std::string::npos);
}

#include "check/checking_listener.hpp"

TEST_CASE("checking_listener/runs after every operation and names the operation that broke a rule") {
    TetMesh m = fixtures::tetgen_ball(800);
    CheckingListener checker;
    m.listener = &checker;
    const auto r = split_tet(m, Tet{3}, Eigen::Vector4d(0.25, 0.25, 0.25, 0.25));
    REQUIRE(r.ok());
    REQUIRE(remove_vertex(m, r.v).ok());
    CHECK(checker.checks_run() == 2);
    // Corrupt the store behind the operations' back: the next operation's check reports it.
    m.vert_hf[m.vert(Tet{0}, 0).v] = hf(Tet{0}, 0);
    CHECK_THROWS_WITH_AS((void)split_edge(m, m.edge(Tet{7}, 0), 0.5), doctest::Contains("after split_edge"),
                         InvariantViolation);
}
