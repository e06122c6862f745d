#pragma once
/// check_quantization: the validator of a quantization, independent of the quantizer that made it (it is
/// run on every result of quantize() and on every imported .hexq). Rules, in order:
///   check_tmesh's rules with require_quantization (the T-mesh itself, then quant.unset, quant.negative,
///   quant.patch — opposite patch sides have equal sums — and quant.block — blocks are cuboids); when any
///   fires, the later rules do not run;
///   quant.link        every critical link has total length >= 1 (entities.hpp);
///   quant.region      not every arc of a critical region has length 0 (the region would be a point);
///   quant.separation  no two distinct critical entities meet where the complex does not join them
///                     (separation.hpp); the detail names both entities and the point, e.g.
///                     "region of patch 3 and link of arc 7 meet at block 2 (0, 1, 0)".
#include <span>
#include <vector>

#include "check/check_topology.hpp"
#include "complex/complex.hpp"
#include "quantize/entities.hpp"

namespace hexc {

struct QuantizationCheckOptions {
    bool all = false;  ///< collect every violation instead of stopping at the first
};

/// Pre: cx is built (flags and critical marks set). Cost: check_tmesh + O(P log P) for P integer patch
/// points (check_separation).
[[nodiscard]] std::vector<Violation> check_quantization(const Complex& cx, QuantizationCheckOptions opt = {});

/// The same with the entities already computed (the quantizer reuses them).
[[nodiscard]] std::vector<Violation> check_quantization(const Complex& cx, const CriticalEntities& ce,
                                                        QuantizationCheckOptions opt = {});

/// The rules beyond check_tmesh's, in order.
[[nodiscard]] std::span<const char* const> quantization_rules();

/// Zero elements of a quantization (issue 7): an arc of length 0; a patch one of whose two directions
/// sums to 0; a block one of whose axes sums to 0. Hex count: Σ over blocks of the product of its axes.
/// Pre: every length set.
struct ZeroCounts {
    std::uint32_t blocks = 0, patches = 0, arcs = 0;
    std::uint64_t hexes = 0;
};
[[nodiscard]] ZeroCounts zero_counts(const Complex& cx);

/// Σ over blocks of the product of the block's three axis sums.
[[nodiscard]] std::uint64_t hex_count(const Complex& cx);

}  // namespace hexc
