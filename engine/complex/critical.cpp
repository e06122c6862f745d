#include "complex/critical.hpp"

#include <vector>

namespace hexc {

namespace {

/// The axis normal to patch p: the one its two side directions do not use; -1 if the sides are unset.
int normal_axis(const Complex& cx, Patch p) {
    const auto& d = cx.patch_side_dir[p.v];
    if (d[0] == Dir::none || d[1] == Dir::none) return -1;
    return 3 - axis(d[0]) - axis(d[1]);
}

/// Whether two boundary patches with different normal axes meet at arc a (a crease of the domain).
bool is_crease(const Complex& cx, Arc a) {
    int first = -2;
    for (const Patch p : cx.arc_patches[a.v]) {
        if (!cx.is_boundary(p)) continue;
        const int n = normal_axis(cx, p);
        if (first == -2) first = n;
        else if (n != first) return true;
    }
    return false;
}

}  // namespace

void mark_critical(Complex& cx) {
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        if (cx.patch_flags[p] & (flag_boundary | flag_feature)) cx.patch_flags[p] |= flag_critical;
    std::vector<bool> singular_like(cx.n_arcs(), false);
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        singular_like[a] = (cx.arc_flags[a] & flag_singular) || is_crease(cx, Arc{a});
        if (singular_like[a] || (cx.arc_flags[a] & flag_feature)) cx.arc_flags[a] |= flag_critical;
    }
    for (std::uint32_t n = 0; n < cx.n_nodes(); ++n) {
        int singular = 0, feature = 0, plain_singular = 0;
        for (const HalfArc h : cx.node_halfarcs[n]) {
            const std::uint32_t a = h.arc().v;
            const bool f = cx.arc_flags[a] & flag_feature;
            singular += singular_like[a];
            feature += f;
            plain_singular += singular_like[a] && !f;
        }
        const bool branch = singular != 0 && singular != 2;
        const bool semi_feature_branch = feature == 2 && plain_singular > 0;
        if ((cx.node_flags[n] & flag_feature) || branch || semi_feature_branch) cx.node_flags[n] |= flag_critical;
    }
}

}  // namespace hexc
