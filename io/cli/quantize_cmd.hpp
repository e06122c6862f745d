#pragma once
/// `hexcollapse quantize`: read → build → quantize (engine/quantize) → validate, or validate an imported
/// .hexq instead; prints the zero elements (blocks/patches/arcs of zero extent), the hex count and times,
/// and writes the quantization (.hexq) and a stats JSON on request, both atomically.
#include <memory>
#include <ostream>
#include <span>
#include <string>
#include <string_view>

#include "complex/model.hpp"
#include "io/hexmesh_pipeline.hpp"

namespace hexc::cli {

/// read_hexex + build_complex (io/hexmesh_pipeline.hpp); its errors exit 3 in run_cli.
using io::read_model;

/// A JSON string literal of s (quotes, backslashes and control characters escaped): the stats files.
[[nodiscard]] std::string json_string(const std::string& s);

/// Pre: args excludes "quantize". Returns an exit code of cli.hpp (1: the imported quantization is
/// invalid); throws UsageError for bad usage, std::exception for invalid input or a failed quantization.
int run_quantize_command(std::span<const std::string_view> args, std::ostream& out);
[[nodiscard]] std::string quantize_usage();

}  // namespace hexc::cli
