#include "io/api/hexcollapse.hpp"

#include <algorithm>
#include <new>
#include <tuple>

#include "build/build_complex.hpp"
#include "check/checking_listener.hpp"
#include "core/str.hpp"
#include "io/hexex.hpp"
#include "io/hexmesh_pipeline.hpp"
#include "mesh/tet_mesh.hpp"
#include "quantize/check_quantization.hpp"
#include "quantize/quantize.hpp"

#ifndef HEXC_VERSION
#define HEXC_VERSION "unknown"
#endif

namespace hexcollapse {

namespace {

using hexc::str;
using Kind = Error::Kind;

/// Runs f, turning every engine and io exception into an Error: the API's one error type. `kind` is the
/// step's own kind for errors that do not name theirs (std::runtime_error from the step).
template <class F>
auto translate(Kind kind, F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const hexc::io::ParseError& e) {
        throw Error(Kind::input, e.what());
    } catch (const hexc::BuildError& e) {
        throw Error(Kind::input, e.what());
    } catch (const hexc::MeshError& e) {
        throw Error(Kind::input, e.what());
    } catch (const hexc::QuantizeError& e) {
        throw Error(Kind::quantization, e.what());
    } catch (const hexc::InvariantViolation& e) {
        throw Error(kind, str("invariant violated: ", e.what()));
    } catch (const std::invalid_argument& e) {
        throw Error(Kind::state, e.what());
    } catch (const std::exception& e) {
        throw Error(kind, e.what());
    }
}

void report(const ProgressFn& fn, Stage s, std::uint64_t done, std::uint64_t total, std::uint32_t tets) {
    if (fn) fn(Progress{s, done, total, tets});
}

/// Pre-checks of from_arrays that the mesh builder does not make (it checks the tets themselves).
void check_arrays(const InputArrays& in) {
    if (in.positions.size() % 3 != 0)
        throw Error(Kind::input, str("positions: ", in.positions.size(), " values, not 3 per vertex"));
    if (in.tets.size() % 4 != 0 || in.tets.empty())
        throw Error(Kind::input, str("tets: ", in.tets.size(), " indices, not 4 per tet (and at least one tet)"));
    if (!in.uvw.empty() && in.uvw.size() != 3 * in.tets.size())
        throw Error(Kind::input, str("uvw: ", in.uvw.size(), " values for ", in.tets.size() / 4,
                                     " tets: expected 12 per tet (3 per corner) or none"));
    const std::size_t nv = in.positions.size() / 3;
    auto indices = [&](std::span<const std::uint32_t> ix, std::size_t per, const char* what) {
        if (ix.size() % per != 0) throw Error(Kind::input, str(what, ": ", ix.size(), " indices, not ", per, " per element"));
        for (std::size_t i = 0; i < ix.size(); ++i)
            if (ix[i] >= nv)
                throw Error(Kind::input, str(what, " ", i / per, ": vertex ", ix[i], " out of range (", nv, " vertices)"));
    };
    indices(in.wall_faces, 3, "wall face");
    indices(in.feature_edges, 2, "feature edge");
    indices(in.feature_vertices, 1, "feature vertex");
    indices(in.feature_faces, 3, "feature face");
}

hexc::collapse::CollapseOptions collapse_options(const CollapseSettings& s) {
    hexc::collapse::CollapseOptions o;
    o.order = s.order == Order::random        ? hexc::collapse::Order::random
              : s.order == Order::coordinated ? hexc::collapse::Order::coordinated
                                              : hexc::collapse::Order::smallest;
    o.seed = s.seed;
    o.check = s.check == Check::every ? hexc::collapse::CheckMode::every
              : s.check == Check::off ? hexc::collapse::CheckMode::off
                                      : hexc::collapse::CheckMode::end;
    o.relax = s.relax;
    o.patch_merge = s.patch_merge;
    o.arc_merge = s.arc_merge;
    return o;
}

}  // namespace

std::string version() { return HEXC_VERSION; }

const char* to_string(Stage s) {
    switch (s) {
        case Stage::build: return "build";
        case Stage::quantize: return "quantize";
        case Stage::collapse: return "collapse";
        case Stage::map: return "map";
        case Stage::extract: return "extract";
    }
    return "?";
}

struct Pipeline::Impl {
    hexc::io::HexRun run;        ///< the model (run.model) and the last map's scratch
    std::string source;          ///< "arrays" or the file: prefixes messages of the io layer
    bool quantized = false;
    bool collapse_stopped = false;

    hexc::Model& model() const { return *run.model; }

    /// Applies set_lengths, validates, and restores the previous lengths when either throws.
    template <class F>
    void requantize(F&& set_lengths) {
        hexc::Complex& cx = model().cx;
        const std::vector<std::int32_t> before = cx.arc_length;
        try {
            set_lengths();
            if (const auto qv = hexc::check_quantization(cx); !qv.empty())
                throw Error(Kind::quantization,
                            str("the quantization is invalid: ", qv.front().rule, ": ", qv.front().detail));
        } catch (...) {
            cx.arc_length = before;
            throw;
        }
        quantized = true;
    }
};

Pipeline::Pipeline(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Pipeline::Pipeline(Pipeline&&) noexcept = default;
Pipeline& Pipeline::operator=(Pipeline&&) noexcept = default;
Pipeline::~Pipeline() = default;

Pipeline Pipeline::from_arrays(const InputArrays& in, const ProgressFn& progress) {
    check_arrays(in);
    return translate(Kind::input, [&] {
        using hexc::Vec3;
        report(progress, Stage::build, 0, 1, 0);
        const std::size_t nv = in.positions.size() / 3, nt = in.tets.size() / 4;
        std::vector<Vec3> pos(nv);
        for (std::size_t v = 0; v < nv; ++v) pos[v] = Vec3(in.positions[3 * v], in.positions[3 * v + 1], in.positions[3 * v + 2]);
        std::vector<std::array<std::uint32_t, 4>> tets(nt);
        for (std::size_t t = 0; t < nt; ++t)
            for (int i = 0; i < 4; ++i) tets[t][i] = in.tets[4 * t + i];
        std::vector<Vec3> uvw(in.uvw.size() / 3);
        for (std::size_t c = 0; c < uvw.size(); ++c) uvw[c] = Vec3(in.uvw[3 * c], in.uvw[3 * c + 1], in.uvw[3 * c + 2]);
        hexc::TetMesh mesh = hexc::TetMesh::from_arrays(pos, tets, uvw, hexc::OrientationPolicy::reject);

        auto vert = [](std::uint32_t i) { return hexc::Vert{i}; };
        std::vector<std::array<hexc::Vert, 3>> walls(in.wall_faces.size() / 3);
        for (std::size_t w = 0; w < walls.size(); ++w)
            walls[w] = {vert(in.wall_faces[3 * w]), vert(in.wall_faces[3 * w + 1]), vert(in.wall_faces[3 * w + 2])};
        std::vector<hexc::Vert> fverts;
        for (const std::uint32_t v : in.feature_vertices) fverts.push_back(vert(v));
        std::vector<hexc::Edge> fedges;
        for (std::size_t i = 0; i + 1 < in.feature_edges.size(); i += 2) {
            const hexc::Edge e = mesh.find_edge(vert(in.feature_edges[i]), vert(in.feature_edges[i + 1]));
            if (!e.valid())
                throw Error(Kind::input, str("feature edge ", i / 2, " (vertices ", in.feature_edges[i], " ",
                                             in.feature_edges[i + 1], "): no such edge in the mesh"));
            fedges.push_back(e);
        }
        std::vector<hexc::HalfFace> ffaces;
        for (std::size_t i = 0; i + 2 < in.feature_faces.size(); i += 3) {
            const hexc::HalfFace h = hexc::find_face(mesh, vert(in.feature_faces[i]), vert(in.feature_faces[i + 1]),
                                                     vert(in.feature_faces[i + 2]));
            if (!h.valid())
                throw Error(Kind::input, str("feature face ", i / 3, " (vertices ", in.feature_faces[i], " ",
                                             in.feature_faces[i + 1], " ", in.feature_faces[i + 2],
                                             "): no such face in the mesh"));
            ffaces.push_back(h);
        }
        hexc::BuildInput bin;
        bin.wall_triangles = walls;
        bin.feature_verts = fverts;
        bin.feature_edges = fedges;
        bin.feature_faces = ffaces;
        auto impl = std::make_unique<Impl>();
        impl->source = "arrays";
        impl->run.model = hexc::build_complex(std::move(mesh), bin);
        report(progress, Stage::build, 1, 1, impl->model().mesh.n_tets());
        return Pipeline(std::move(impl));
    });
}

Pipeline Pipeline::from_file(const std::string& hexex_path, const ProgressFn& progress) {
    return translate(Kind::input, [&] {
        report(progress, Stage::build, 0, 1, 0);
        auto impl = std::make_unique<Impl>();
        impl->source = hexex_path;
        impl->run.model = hexc::io::read_model(hexex_path, &impl->run.seconds.read, &impl->run.seconds.build);
        report(progress, Stage::build, 1, 1, impl->model().mesh.n_tets());
        return Pipeline(std::move(impl));
    });
}

ComplexInfo Pipeline::info() const {
    const hexc::Model& m = impl_->model();
    ComplexInfo c;
    c.vertices = m.mesh.n_verts();
    c.tets = m.mesh.n_tets();
    const hexc::io::Counts n = hexc::io::live_counts(m.cx);
    c.blocks = n.blocks;
    c.patches = n.patches;
    c.arcs = n.arcs;
    c.nodes = n.nodes;
    if (impl_->quantized) {
        const hexc::ZeroCounts z = hexc::zero_counts(m.cx);
        c.zero_blocks = z.blocks;
        c.zero_patches = z.patches;
        c.zero_arcs = z.arcs;
        c.hexes = z.hexes;
    }
    return c;
}

std::vector<std::vector<std::uint32_t>> Pipeline::arc_vertices() const {
    const hexc::Model& m = impl_->model();
    std::vector<std::vector<std::uint32_t>> out(m.cx.n_arcs());
    std::vector<hexc::Edge> edges;
    std::vector<hexc::Vert> verts;
    for (std::uint32_t a = 0; a < m.cx.n_arcs(); ++a) {
        if (!m.cx.alive(hexc::Arc{a})) continue;
        if (!m.emb.arc_path(m.mesh, hexc::Arc{a}, edges, verts))
            throw Error(Kind::state, str("arc ", a, ": its image is not a path (invalid embedding)"));
        for (const hexc::Vert v : verts) out[a].push_back(v.v);
    }
    return out;
}

void Pipeline::quantize_coarsest() {
    translate(Kind::quantization, [&] {
        impl_->requantize([&] { (void)hexc::quantize(impl_->model().cx, hexc::QuantizeOptions{}); });
    });
}

void Pipeline::quantize_hexes(std::uint64_t hexes, std::int32_t min_arc_length) {
    if (hexes < 1) throw Error(Kind::state, "quantize_hexes: the target must be at least 1 hex");
    if (min_arc_length < 0 || min_arc_length > 1)
        throw Error(Kind::state, str("quantize_hexes: min_arc_length ", min_arc_length, " (0 or 1)"));
    translate(Kind::quantization, [&] {
        hexc::QuantizeOptions q;
        q.mode = hexc::QuantizeOptions::Mode::hexes;
        q.hexes = hexes;
        q.min_arc_length = min_arc_length;
        impl_->requantize([&] { (void)hexc::quantize(impl_->model().cx, q); });
    });
}

void Pipeline::set_quantization(std::span<const std::int32_t> arc_lengths) {
    hexc::Complex& cx = impl_->model().cx;
    if (arc_lengths.size() != cx.n_arcs())
        throw Error(Kind::state, str("set_quantization: ", arc_lengths.size(), " lengths for ", cx.n_arcs(), " arcs"));
    for (std::size_t a = 0; a < arc_lengths.size(); ++a)
        if (arc_lengths[a] < 0) throw Error(Kind::quantization, str("arc ", a, ": negative length ", arc_lengths[a]));
    translate(Kind::quantization, [&] {
        impl_->requantize([&] { cx.arc_length.assign(arc_lengths.begin(), arc_lengths.end()); });
    });
}

void Pipeline::load_quantization(const std::string& hexq_path) {
    translate(Kind::quantization, [&] {
        hexc::io::QuantizationSource src;
        src.hexq = hexq_path;
        impl_->requantize([&] { (void)hexc::io::quantize_or_import(impl_->model(), src); });
    });
}

std::vector<std::int32_t> Pipeline::quantization() const {
    return impl_->quantized ? impl_->model().cx.arc_length : std::vector<std::int32_t>{};
}

CollapseSummary Pipeline::collapse(const CollapseSettings& settings, const ProgressFn& progress) {
    if (!impl_->quantized) throw Error(Kind::state, "collapse: no quantization yet (quantize first)");
    return translate(Kind::collapse, [&] {
        hexc::Model& m = impl_->model();
        CollapseSummary s;
        s.tets_before = s.tets_after = m.mesh.n_tets();
        if (hexc::zero_counts(m.cx).arcs == 0) {
            s.after = info();
            return s;
        }
        hexc::collapse::CollapseOptions o = collapse_options(settings);
        if (progress)
            o.on_operator = [&](const hexc::collapse::CollapseStats& st) {
                report(progress, Stage::collapse,
                       st.arc_collapses + st.patch_collapses + st.block_collapses + st.patch_bisections +
                           st.block_bisections,
                       0, m.mesh.n_tets());
            };
        report(progress, Stage::collapse, 0, 0, m.mesh.n_tets());
        const hexc::io::CollapseReport rep = hexc::io::collapse_model(m, impl_->source, o, false, "");
        if (!rep.result.ok) {
            impl_->collapse_stopped = true;
            throw Error(Kind::collapse, rep.result.error);
        }
        const hexc::collapse::CollapseStats& st = rep.st;
        s.arc_collapses = st.arc_collapses;
        s.patch_collapses = st.patch_collapses;
        s.block_collapses = st.block_collapses;
        s.patch_bisections = st.patch_bisections;
        s.block_bisections = st.block_bisections;
        s.edge_splits = st.shift.edge_splits;
        s.face_splits = st.shift.face_splits;
        s.tet_splits = st.shift.tet_splits;
        s.edge_collapses = st.shift.collapses;
        s.node_merges = st.shift.node_merges;
        s.patch_merges = st.shift.patch_merges;
        s.tets_after = rep.tets_after;
        s.seconds = rep.seconds_collapse;
        s.relax_arc_shifts = st.relax.arc_shifts;
        s.relax_patch_shifts = st.relax.patch_shifts;
        if (settings.remesh) {
            hexc::remesh::RemeshOptions ro;
            ro.target_min_dihedral = settings.remesh_target_degrees;
            const hexc::remesh::RemeshStats rs = hexc::remesh::remesh(m.mesh, m.emb, ro);
            s.min_dihedral_before = rs.before.min_dihedral;
            s.min_dihedral_after = rs.after.min_dihedral;
            s.remesh_seconds = rs.seconds;
            s.remesh_operations = rs.ops();
            s.tets_after = m.mesh.n_tets();
        }
        s.after = info();
        return s;
    });
}

HexMesh Pipeline::mesh(const MapSettings& settings, const ProgressFn& progress) const {
    if (!impl_->quantized) throw Error(Kind::state, "mesh: no quantization yet (quantize first)");
    if (impl_->collapse_stopped) throw Error(Kind::state, "mesh: the collapse stopped: nothing to map");
    if (const std::uint32_t z = hexc::zero_counts(impl_->model().cx).arcs; z > 0)
        throw Error(Kind::state, str("mesh: ", z, " arcs of length 0: call collapse() first"));
    return translate(Kind::map, [&] {
        hexc::io::HexRun& run = impl_->run;
        const std::uint32_t nb = impl_->model().cx.n_blocks(), tets = impl_->model().mesh.n_tets();
        hexc::igm::IgmOptions o;
        o.threads = settings.threads;
        o.max_refinements = settings.max_refinements;
        report(progress, Stage::map, 0, nb, tets);
        hexc::io::mesh_model(run, {.igm = o,
                                   .optimize = settings.optimize_map,
                                   .smooth = settings.smooth,
                                   .after_map = [&](const hexc::igm::IntegerGridMap&) {
                                       report(progress, Stage::map, nb, nb, tets);
                                       report(progress, Stage::extract, 0, 1, tets);
                                   }});
        HexMesh h;
        const hexc::hex::HexMesh& x = run.hexes;
        h.positions.reserve(3 * x.pos.size());
        for (const hexc::Vec3& p : x.pos) h.positions.insert(h.positions.end(), {p[0], p[1], p[2]});
        h.hexes.reserve(8 * x.hexes.size());
        for (const auto& c : x.hexes) h.hexes.insert(h.hexes.end(), c.begin(), c.end());
        for (const hexc::Block b : x.hex_block) h.hex_block.push_back(b.v);
        h.inverted = run.quality.inverted;
        h.min_scaled_jacobian = run.quality.min_scaled_jacobian;
        h.avg_scaled_jacobian = run.quality.avg_scaled_jacobian;
        static_assert(hexc::hex::Quality::kSjBins == std::tuple_size_v<decltype(h.sj_histogram)>);
        std::copy(run.quality.sj_histogram.begin(), run.quality.sj_histogram.end(), h.sj_histogram.begin());
        h.conforming = run.conformity.ok();
        h.blocks = static_cast<std::uint32_t>(run.map.blocks.size());
        h.bijective_blocks = run.map.bijective_blocks();
        h.expected_hexes = hexc::hex::expected_hexes(run.map);
        h.seconds_map = run.seconds.igm;
        h.seconds_extract = run.seconds.extract;
        run.map = {};  // the map and the hexes were copied out: do not keep them alive with the model
        run.hexes = {};
        report(progress, Stage::extract, 1, 1, tets);
        return h;
    });
}

}  // namespace hexcollapse
