#include <doctest/doctest.h>

#include "complex/complex.hpp"

using namespace hexc;

namespace {

/// One quad patch with a T-node on its bottom side: arcs a0 a1 (bottom, n0 -> t -> n1), a2 (right),
/// a3 (top, reversed), a4 (left, reversed). Sides start at a0, a2, a3, a4.
Complex t_patch() {
    Complex c;
    const Node n0 = c.add_node(), t = c.add_node(), n1 = c.add_node(), n2 = c.add_node(), n3 = c.add_node();
    const Arc a0 = c.add_arc(n0, t), a1 = c.add_arc(t, n1), a2 = c.add_arc(n1, n2), a3 = c.add_arc(n3, n2),
              a4 = c.add_arc(n0, n3);
    const Block b = c.add_block();
    const Patch p = c.add_patch({HalfArc(a0, false), HalfArc(a1, false), HalfArc(a2, false), HalfArc(a3, true),
                                 HalfArc(a4, true)},
                                b, Block{});
    c.patch_side_begin[p.v] = {0, 2, 3, 4};
    c.patch_side_dir[p.v] = {Dir::pu, Dir::pv, Dir::mu, Dir::mv};
    c.block_patches[b.v].push_back(HalfPatch(p, 0));
    const std::int32_t len[] = {2, 1, 4, 3, 4};
    for (int i = 0; i < 5; ++i) c.arc_length[i] = len[i];
    return c;
}

}  // namespace

TEST_CASE("complex/halfarcs and halfpatches are involutions with consistent ends") {
    const Complex c = t_patch();
    for (std::uint32_t a = 0; a < c.n_arcs(); ++a) {
        const HalfArc h(Arc{a}, false);
        CHECK(h.opp().opp() == h);
        CHECK(c.halfarc_from(h) == c.halfarc_to(h.opp()));
    }
    const HalfPatch hp(Patch{0}, 0);
    CHECK(hp.opp().opp() == hp);
    CHECK(c.halfpatch_block(hp) == Block{0});
    CHECK_FALSE(c.halfpatch_block(hp.opp()).valid());
    CHECK(c.is_boundary(Patch{0}));
    // both cycles close: each halfarc ends where the next starts
    for (const HalfPatch h : {hp, hp.opp()}) {
        const auto cyc = c.halfpatch_arcs(h);
        for (std::size_t i = 0; i < cyc.size(); ++i) CHECK(c.halfarc_to(cyc[i]) == c.halfarc_from(cyc[(i + 1) % cyc.size()]));
    }
    CHECK(c.halfpatch_arcs(hp.opp()).front() == HalfArc(Arc{4}, false));
}

TEST_CASE("complex/patch sides and their quantized lengths") {
    Complex c = t_patch();
    CHECK(c.patch_side(Patch{0}, 0).size() == 2);  // the T-node splits the bottom side
    CHECK(c.patch_side(Patch{0}, 1).size() == 1);
    CHECK(c.patch_side(Patch{0}, 3).front() == HalfArc(Arc{4}, true));
    CHECK(c.patch_side_length(Patch{0}, 0) == 3);
    CHECK(c.patch_side_length(Patch{0}, 2) == 3);  // opposite sides agree: a valid quantization
    CHECK(c.patch_side_length(Patch{0}, 1) == c.patch_side_length(Patch{0}, 3));
    c.arc_length[1] = Complex::kUnset;
    CHECK(c.patch_side_length(Patch{0}, 0) == Complex::kUnset);
    CHECK(axis(Dir::mv) == 1);
    CHECK(negative(Dir::mv));
    CHECK(flip(Dir::mv) == Dir::pv);
    CHECK(make_dir(2, true) == Dir::mw);
    CHECK(std::string(to_string(Dir::pw)) == "+W");
}
