#include "quantize/check_quantization.hpp"

#include <algorithm>

#include "check/check_tmesh.hpp"
#include "core/str.hpp"
#include "quantize/separation.hpp"

namespace hexc {

namespace {

constexpr const char* kRules[] = {"quant.link", "quant.region", "quant.separation"};

std::int64_t axis_sum(const Complex& cx, Block b, int axis) {
    std::int64_t s = 0;
    for (const HalfArc h : cx.block_frame[b.v].edge_arcs[block_edge_index(axis, false, false)]) s += cx.arc_length[h.arc().v];
    return s;
}

}  // namespace

std::span<const char* const> quantization_rules() {
    return kRules;
}

std::vector<Violation> check_quantization(const Complex& cx, QuantizationCheckOptions opt) {
    return check_quantization(cx, critical_entities(cx), opt);
}

std::vector<Violation> check_quantization(const Complex& cx, const CriticalEntities& ce, QuantizationCheckOptions opt) {
    std::vector<Violation> out = check_tmesh(cx, {.all = opt.all, .require_quantization = true});
    if (!out.empty()) return out;
    for (std::uint32_t e = 0; e < ce.size(); ++e) {
        if (ce.kind[e] != CriticalEntities::Kind::link) continue;
        std::int64_t len = 0;
        for (const Arc a : ce.link_arcs[e]) len += cx.arc_length[a.v];
        if (len < 1) {
            out.push_back({"quant.link", str(ce.name(e), " (", ce.link_arcs[e].size(), " arcs) has length 0")});
            if (!opt.all) return out;
        }
    }
    for (std::uint32_t e = 0; e < ce.size(); ++e) {
        if (ce.kind[e] != CriticalEntities::Kind::region) continue;
        const auto arcs = region_arcs(cx, ce, e);
        if (std::all_of(arcs.begin(), arcs.end(), [&](Arc a) { return cx.arc_length[a.v] == 0; })) {
            out.push_back({"quant.region", str(ce.name(e), ": all ", arcs.size(), " arcs have length 0")});
            if (!opt.all) return out;
        }
    }
    const SeparationResult sep = check_separation(cx, ce, opt.all ? SIZE_MAX : 1);
    if (!sep.invalid.empty()) {
        out.push_back({"quant.block", sep.invalid});
        return out;
    }
    if (!sep.skipped.empty()) {
        out.push_back({"quant.separation", sep.skipped});
        return out;
    }
    for (const SeparationViolation& v : sep.violations)
        out.push_back({"quant.separation", str(ce.name(v.e), " and ", ce.name(v.f), " meet at block ", v.block.v, " (",
                                               v.at[0], ", ", v.at[1], ", ", v.at[2], ")")});
    return out;
}

std::uint64_t hex_count(const Complex& cx) {
    std::uint64_t n = 0;
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) {
        if (!cx.alive(Block{b})) continue;
        std::uint64_t v = 1;
        for (int a = 0; a < 3; ++a) v *= static_cast<std::uint64_t>(axis_sum(cx, Block{b}, a));
        n += v;
    }
    return n;
}

ZeroCounts zero_counts(const Complex& cx) {
    ZeroCounts z;
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) z.arcs += cx.alive(Arc{a}) && cx.arc_length[a] == 0;
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        z.patches += cx.alive(Patch{p}) && (cx.patch_side_length(Patch{p}, 0) == 0 || cx.patch_side_length(Patch{p}, 1) == 0);
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b)
        z.blocks += cx.alive(Block{b}) && (axis_sum(cx, Block{b}, 0) == 0 || axis_sum(cx, Block{b}, 1) == 0 || axis_sum(cx, Block{b}, 2) == 0);
    z.hexes = hex_count(cx);
    return z;
}

}  // namespace hexc
