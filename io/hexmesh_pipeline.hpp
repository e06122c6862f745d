#pragma once
/// The hex meshing pipeline for quantizations without zero elements (or a complex whose zero elements
/// were collapsed: `hexcollapse mesh` collapses first and then calls mesh_model), timed by stage: read the .hexex,
/// build the complex from its walls, apply the .hexq, map blockwise (engine/igm), extract the hex mesh
/// (engine/hex). Shared by `hexcollapse mesh`, bench_igm and the tests.
#include <filesystem>
#include <memory>
#include <string>

#include "complex/model.hpp"
#include "hex/hex_mesh.hpp"
#include "igm/igm.hpp"

namespace hexc::io {

struct HexRun {
    std::unique_ptr<Model> model;
    igm::IntegerGridMap map;
    hex::HexMesh hexes;
    hex::Quality quality;
    hex::Conformity conformity;
    struct Seconds {
        double read = 0, build = 0, igm = 0, extract = 0, total = 0;
    } seconds;
};

/// Reads and builds the model with its quantization applied. Throws io::ParseError / BuildError for bad
/// input and std::runtime_error "FILE: zero elements present: collapse is needed first ..." when an arc
/// has length 0 (io/cli/mesh_cmd collapses them before mapping).
/// `scale` multiplies every arc length (a uniformly refined quantization: still valid, scale^3 times the
/// hexes). Pre: scale >= 1.
[[nodiscard]] std::unique_ptr<Model> read_quantized_model(const std::filesystem::path& hexex,
                                                          const std::filesystem::path& hexq, std::int32_t scale = 1,
                                                          double* read_seconds = nullptr,
                                                          double* build_seconds = nullptr);

/// Multiplies every arc length of cx by `scale` (a uniformly refined quantization: still valid, scale^3
/// times the hexes). Pre: scale >= 1 (std::invalid_argument otherwise). Throws std::runtime_error naming
/// `source` when a length would overflow.
void scale_lengths(Complex& cx, std::int32_t scale, const std::string& source);

/// The whole pipeline; quality and conformity are measured on the result.
[[nodiscard]] HexRun run_hex_pipeline(const std::filesystem::path& hexex, const std::filesystem::path& hexq,
                                      std::int32_t scale = 1, const igm::IgmOptions& opt = {},
                                      std::uint32_t smooth = 0);

/// The map, extraction (then `smooth` rounds of hex::smooth_interior) and measurements on a model already
/// quantized (generated inputs).
void mesh_model(HexRun& run, const igm::IgmOptions& opt = {}, std::uint32_t smooth = 0);

}  // namespace hexc::io
