#include "complex/critical.hpp"

#include <vector>

namespace hexc {

namespace {

/// a x b for signed axes; none when parallel or unset.
Dir cross(Dir a, Dir b) {
    if (static_cast<int>(a) >= 6 || static_cast<int>(b) >= 6 || axis(a) == axis(b)) return Dir::none;
    const int c = 3 - axis(a) - axis(b);
    const bool cyclic = (axis(b) - axis(a) + 3) % 3 == 1;  // (a, b, c) is a rotation of (U, V, W)
    return make_dir(c, negative(a) != negative(b) ? cyclic : !cyclic);
}

/// Outward normal of patch p out of its block 0, in that block's frame; none if the sides are unset.
Dir normal_out_of_block0(const Complex& cx, Patch p) {
    return cross(cx.patch_side_dir[p.v][0], cx.patch_side_dir[p.v][1]);
}

/// Whether two boundary patches with different outward normals meet at arc a (a crease of the domain).
/// The normals are compared in one frame, that of the first boundary patch's block; the other blocks
/// around the arc are reached through the interior patches at the arc, composing their rotations (around
/// a boundary arc the blocks form an open chain, so every path gives the same rotation).
/// Cost: O(k²) for k patches at the arc.
bool is_crease(const Complex& cx, Arc a) {
    const auto& ps = cx.arc_patches[a.v];
    std::vector<std::pair<Block, RotId>> to_ref;  // block -> rotation from its frame into the reference frame
    auto find = [&](Block b) -> const RotId* {
        for (const auto& x : to_ref)
            if (x.first == b) return &x.second;
        return nullptr;
    };
    for (const Patch p : ps)
        if (cx.is_boundary(p)) {
            to_ref.emplace_back(cx.patch_block[p.v][0], kRotIdentity);
            break;
        }
    if (to_ref.empty()) return false;
    for (bool grown = true; grown;) {
        grown = false;
        for (const Patch p : ps) {
            if (cx.is_boundary(p)) continue;
            const Block b0 = cx.patch_block[p.v][0], b1 = cx.patch_block[p.v][1];
            const RotId r = cx.patch_rotation[p.v];  // b0's frame -> b1's
            const RotId *m0 = find(b0), *m1 = find(b1);
            if (m0 && !m1) to_ref.emplace_back(b1, rot_chain(rot_inverse(r), *m0)), grown = true;
            else if (m1 && !m0) to_ref.emplace_back(b0, rot_chain(r, *m1)), grown = true;
        }
    }
    Dir first = Dir::none;
    for (const Patch p : ps) {
        if (!cx.is_boundary(p)) continue;
        const RotId* m = find(cx.patch_block[p.v][0]);
        if (!m) continue;
        const Dir n = rotate(*m, normal_out_of_block0(cx, p));
        if (first == Dir::none) first = n;
        else if (n != first) return true;
    }
    return false;
}

}  // namespace

void mark_critical(Complex& cx) {
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        if (cx.patch_flags[p] & (flag_boundary | flag_feature)) cx.patch_flags[p] |= flag_critical;
    std::vector<bool> singular_like(cx.n_arcs(), false), on_feature(cx.n_arcs(), false);
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        singular_like[a] = (cx.arc_flags[a] & flag_singular) || is_crease(cx, Arc{a});
        if (singular_like[a] || (cx.arc_flags[a] & flag_feature)) cx.arc_flags[a] |= flag_critical;
        for (const Patch p : cx.arc_patches[a]) on_feature[a] = on_feature[a] || (cx.patch_flags[p.v] & flag_feature);
    }
    for (std::uint32_t n = 0; n < cx.n_nodes(); ++n) {
        int singular = 0, feature = 0, plain_singular = 0, bare_singular = 0;
        bool touches_feature = false;
        for (const HalfArc h : cx.node_halfarcs[n]) {
            const std::uint32_t a = h.arc().v;
            const bool f = cx.arc_flags[a] & flag_feature;
            singular += singular_like[a];
            feature += f;
            plain_singular += singular_like[a] && !f;
            bare_singular += singular_like[a] && !on_feature[a];
            touches_feature = touches_feature || on_feature[a];
        }
        const bool branch = singular != 0 && singular != 2;
        // SEMI_FEATURE_SINGULAR_BRANCH (REFERENCE-NOTES §2.7): a singular curve leaving a feature curve, or
        // leaving a feature surface (two singular arcs, one on no feature patch, at a node on one).
        const bool semi_feature_branch =
            (feature == 2 && plain_singular > 0) || (feature == 0 && singular == 2 && bare_singular > 0 && touches_feature);
        if ((cx.node_flags[n] & flag_feature) || branch || semi_feature_branch) cx.node_flags[n] |= flag_critical;
    }
}

}  // namespace hexc
