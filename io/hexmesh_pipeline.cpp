#include "io/hexmesh_pipeline.hpp"

#include <chrono>
#include <climits>
#include <stdexcept>

#include "build/build_complex.hpp"
#include "core/str.hpp"
#include "io/build_model.hpp"
#include "io/hexex.hpp"
#include "io/hexq.hpp"

namespace hexc::io {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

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

void mesh_model(HexRun& run, const igm::IgmOptions& opt, std::uint32_t smooth) {
    const Model& md = *run.model;
    auto t0 = Clock::now();
    run.map = igm::compute_igm(md.mesh, md.emb, md.cx, opt);
    run.seconds.igm = since(t0);
    t0 = Clock::now();
    run.hexes = hex::extract_hexes(run.map, md.cx);
    if (smooth > 0) (void)hex::smooth_interior(run.hexes, smooth);
    run.seconds.extract = since(t0);
    run.quality = hex::hex_quality(run.hexes);
    run.conformity = hex::check_conforming(run.hexes, md.cx);
}

HexRun run_hex_pipeline(const std::filesystem::path& hexex, const std::filesystem::path& hexq, std::int32_t scale,
                        const igm::IgmOptions& opt, std::uint32_t smooth) {
    const auto t0 = Clock::now();
    HexRun run;
    run.model = read_quantized_model(hexex, hexq, scale, &run.seconds.read, &run.seconds.build);
    mesh_model(run, opt, smooth);
    run.seconds.total = since(t0);
    return run;
}

}  // namespace hexc::io
