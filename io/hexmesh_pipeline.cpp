#include "io/hexmesh_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <stdexcept>

#include "build/build_complex.hpp"
#include "core/str.hpp"
#include "io/build_model.hpp"
#include "io/hexex.hpp"
#include "io/hexq.hpp"
#include "io/vtu_complex.hpp"

namespace hexc::io {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

std::unique_ptr<Model> read_model(const std::string& path, double* read_s, double* build_s) {
    auto t0 = Clock::now();
    HexexModel hm = read_hexex(path);
    if (read_s) *read_s = since(t0);
    t0 = Clock::now();
    auto md = build_model(hm);
    if (build_s) *build_s = since(t0);
    return md;
}

double quantize_or_import(Model& m, const QuantizationSource& src) {
    const auto t0 = Clock::now();
    if (!src.hexq.empty()) read_hexq(src.hexq, m.mesh, m.emb, m.cx);
    else (void)quantize(m.cx, src.q);
    const double seconds = since(t0);
    const auto qv = check_quantization(m.cx);
    if (!qv.empty()) throw std::runtime_error(str("the quantization is invalid: ", qv.front().rule, ": ", qv.front().detail));
    return seconds;
}

Counts live_counts(const Complex& cx) {
    Counts c;
    for (std::uint32_t i = 0; i < cx.n_blocks(); ++i) c.blocks += cx.alive(Block{i});
    for (std::uint32_t i = 0; i < cx.n_patches(); ++i) c.patches += cx.alive(Patch{i});
    for (std::uint32_t i = 0; i < cx.n_arcs(); ++i) c.arcs += cx.alive(Arc{i});
    for (std::uint32_t i = 0; i < cx.n_nodes(); ++i) c.nodes += cx.alive(Node{i});
    return c;
}

CollapseReport model_report(const Model& m, const std::string& input) {
    CollapseReport rep;
    rep.input = input;
    for (std::uint32_t ti = 0; ti < m.mesh.tet_capacity(); ++ti)
        if (m.mesh.alive(Tet{ti}))
            for (int lf = 0; lf < 4; ++lf) {
                const HalfPatch hp = m.emb.halfpatch_of(hf(Tet{ti}, lf));
                rep.walls += hp.valid() && hp.side() == 0;
            }
    rep.verts = m.mesh.n_verts();
    rep.tets = rep.tets_after = m.mesh.n_tets();
    rep.before = rep.after = live_counts(m.cx);
    rep.zero = zero_counts(m.cx);
    rep.zero_left = std::uint64_t{rep.zero.blocks} + rep.zero.patches + rep.zero.arcs;
    return rep;
}

CollapseReport collapse_model(Model& m, const std::string& input, const collapse::CollapseOptions& copt, bool dry_run,
                              const std::string& before_vtu) {
    CollapseReport rep = model_report(m, input);
    rep.dry_run = dry_run;
    rep.check = copt.check;
    if (!before_vtu.empty()) write_complex_vtu(before_vtu, m.mesh, m.cx, m.emb);
    const auto t0 = Clock::now();
    rep.result = collapse::collapse_zeros(m.cx, dry_run ? nullptr : &m.mesh, dry_run ? nullptr : &m.emb, copt, rep.st);
    rep.seconds_collapse = since(t0);
    rep.after = live_counts(m.cx);
    const ZeroCounts z1 = zero_counts(m.cx);
    rep.zero_left = std::uint64_t{z1.blocks} + z1.patches + z1.arcs;
    rep.tets_after = m.mesh.n_tets();
    return rep;
}

std::uint64_t default_layout_hexes(std::uint64_t hexes) { return std::max<std::uint64_t>(1, hexes / 64); }

QuantizeOptions layout_quantization(const QuantizeOptions& layout, const QuantizeOptions& target) {
    QuantizeOptions q = layout;
    if (q.mode == QuantizeOptions::Mode::hexes && q.hexes == 0) q.hexes = default_layout_hexes(target.hexes);
    return q;
}

std::optional<CollapseReport> prepare_model(Model& m, const std::string& input, const PrepareOptions& opt,
                                            PrepSeconds& prep) {
    QuantizationSource first = opt.quant;
    if (opt.block_structured) {  // collapse under the layout's quantization (Sec. 8.5)
        first.q = layout_quantization(opt.layout, opt.quant.q);
    }
    prep.quantize = quantize_or_import(m, first);
    std::optional<CollapseReport> rep;
    if (zero_counts(m.cx).arcs > 0) {
        rep = collapse_model(m, input, opt.collapse, false, "");
        prep.collapse = rep->seconds_collapse;
        if (!rep->result.ok) return rep;
    }
    if (opt.remesh == RemeshWhen::always || (opt.remesh == RemeshWhen::after_collapse && rep)) {
        prep.remeshed = remesh::remesh(m.mesh, m.emb, opt.remesh_opt);
        prep.remesh = prep.remeshed->seconds;
    }
    if (opt.block_structured) {
        QuantizationSource fine;
        fine.q = opt.quant.q;
        fine.q.min_arc_length = 1;
        prep.requantize = quantize_or_import(m, fine);
    }
    scale_lengths(m.cx, opt.scale, input);
    return rep;
}

void scale_lengths(Complex& cx, std::int32_t scale, const std::string& source) {
    if (scale < 1) throw std::invalid_argument(str("scale_lengths: scale ", scale, " < 1"));
    for (std::int32_t& l : cx.arc_length) {
        if (std::int64_t(l) * scale > INT32_MAX)
            throw std::runtime_error(str(source, ": length ", l, " times ", scale, " overflows"));
        l *= scale;
    }
}

std::unique_ptr<Model> read_quantized_model(const std::filesystem::path& hexex, const std::filesystem::path& hexq,
                                            std::int32_t scale, double* read_seconds, double* build_seconds) {
    if (scale < 1) throw std::invalid_argument(str("read_quantized_model: scale ", scale, " < 1"));
    auto t0 = Clock::now();
    HexexModel hm = read_hexex(hexex);
    if (read_seconds) *read_seconds = since(t0);
    t0 = Clock::now();
    std::unique_ptr<Model> md = io::build_model(hm);
    read_hexq(hexq, md->mesh, md->emb, md->cx);
    scale_lengths(md->cx, scale, hexq.string());
    if (build_seconds) *build_seconds = since(t0);
    if (const std::uint32_t z = igm::zero_arcs(md->cx); z > 0)
        throw std::runtime_error(str(hexq.string(), ": ", z, " arcs of length 0: zero elements present: collapse is "
                                     "needed first (hexcollapse mesh runs it)"));
    return md;
}

void mesh_model(HexRun& run, const MeshStages& stages) {
    const Model& md = *run.model;
    auto t0 = Clock::now();
    run.map = igm::compute_igm(md.mesh, md.emb, md.cx, stages.igm);
    if (stages.optimize) run.distortion = igm::optimize_distortion(run.map);
    run.seconds.igm = since(t0);
    if (stages.after_map) stages.after_map(run.map);
    t0 = Clock::now();
    run.hexes = hex::extract_hexes(run.map, md.cx);
    if (stages.smooth > 0) (void)hex::smooth_hexes(run.hexes, stages.smooth, &run.map, &md.cx);
    run.seconds.extract = since(t0);
    run.quality = hex::hex_quality(run.hexes);
    run.conformity = hex::check_conforming(run.hexes, md.cx);
}

HexRun run_hex_pipeline(const std::filesystem::path& hexex, const std::filesystem::path& hexq, std::int32_t scale,
                        const igm::IgmOptions& opt, std::uint32_t smooth) {
    const auto t0 = Clock::now();
    HexRun run;
    run.model = read_quantized_model(hexex, hexq, scale, &run.seconds.read, &run.seconds.build);
    mesh_model(run, {.igm = opt, .smooth = smooth});
    run.seconds.total = since(t0);
    return run;
}

}  // namespace hexc::io
