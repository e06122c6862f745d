#pragma once
/// Model: a tet mesh, the complex embedded in it, and the embedding, owned together. The embedding holds
/// a pointer to the complex and the mesh a pointer to its listener, so a Model never moves: it lives
/// behind a unique_ptr (make_model).
#include <memory>
#include <vector>

#include "complex/complex.hpp"
#include "complex/embedding.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc {

struct Model {
    TetMesh mesh;
    Complex cx;
    Embedding emb;

    /// Mesh-level feature marks as read from or written to .hexex (REFERENCE-NOTES §1.1). The complex's
    /// own flags (flag_feature) are the semantic marks; these lists are their images.
    std::vector<Vert> feature_verts;
    std::vector<Edge> feature_edges;
    std::vector<HalfFace> feature_faces;

    explicit Model(TetMesh m) : mesh(std::move(m)), emb(mesh, cx) {}
    Model(const Model&) = delete;
    Model& operator=(const Model&) = delete;
    Model(Model&&) = delete;
    Model& operator=(Model&&) = delete;
};

[[nodiscard]] inline std::unique_ptr<Model> make_model(TetMesh m) { return std::make_unique<Model>(std::move(m)); }

}  // namespace hexc
