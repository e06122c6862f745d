#pragma once
/// The step every real run takes after reading: build the complex from a read .hexex model.
#include <memory>

#include "build/build_complex.hpp"
#include "io/hexex.hpp"

namespace hexc::io {

/// The builder's input naming hm's walls and feature marks (spans into hm: it must outlive the input).
[[nodiscard]] inline BuildInput build_input(const HexexModel& hm) {
    BuildInput in;
    in.walls = hm.wall_hf;
    in.feature_verts = hm.feature_verts;
    in.feature_edges = hm.feature_edges;
    in.feature_faces = hm.feature_faces;
    return in;
}

/// build_complex on hm with its exact charts; hm's mesh and charts are moved in (the rest stays).
/// Throws BuildError as build_complex does.
[[nodiscard]] inline std::unique_ptr<Model> build_model(HexexModel& hm, const BuildOptions& opt = {}) {
    const BuildInput in = build_input(hm);
    return build_complex(std::move(hm.mesh), std::move(hm.exact_uvw), in, opt);
}

}  // namespace hexc::io
