#pragma once
/// `hexcollapse generate` and `hexcollapse info`: synthetic T-mesh inputs, and what a model file holds.
///
///   generate  engine/synth/tmesh_gen → .hexex (tet mesh + identity charts + walls + features) and a .hexq
///             next to it (a random valid quantization with zeros)
///   info      .hexex → engine/build → counts, T-junctions, zero elements under --quantization, and the
///             checkers' verdict (check_topology, check_embedding, check_tmesh)
#include <cstdint>
#include <ostream>
#include <span>
#include <string>
#include <string_view>

#include "complex/complex.hpp"

namespace hexc::cli {

/// Counts `info` prints about a complex: T-junction elements from the block frames, zero elements from
/// the quantization (when set).
struct ComplexSummary {
    std::uint32_t t_nodes = 0;       ///< distinct nodes strictly inside a block edge or a block side
    std::uint32_t t_nodes_edge = 0;  ///< of those, inside some block edge
    std::uint32_t t_arcs = 0;        ///< distinct arcs inside a block side (T-junction arcs)
    std::uint32_t zero_arcs = 0, zero_patches = 0, zero_blocks = 0;
    bool quantized = false;
};
[[nodiscard]] ComplexSummary summarize(const Complex& cx);

/// Pre: args excludes "generate"/"info". Return exit codes of cli.hpp; throw UsageError for bad usage.
int run_generate_command(std::span<const std::string_view> args, std::ostream& out);
int run_info_command(std::span<const std::string_view> args, std::ostream& out);
[[nodiscard]] std::string generate_usage();
[[nodiscard]] std::string info_usage();

}  // namespace hexc::cli
