#include "cli/mesh_cmd.hpp"

#include <chrono>
#include <iostream>
#include <optional>
#include <sstream>

#include "cli/args.hpp"
#include "cli/cli.hpp"
#include "cli/collapse_cmd.hpp"
#include "cli/quantize_cmd.hpp"
#include "io/atomic_file.hpp"
#include "io/hexmesh_out.hpp"
#include "io/hexmesh_pipeline.hpp"
#include "io/text_out.hpp"

namespace hexc::cli {

namespace {

struct MeshOptions {
    std::string input, output, stats;
    QuantizationSource quant;
    collapse::CollapseOptions c;  ///< for quantizations with zero elements
    bool block_structured = false;
    QuantizeOptions layout{QuantizeOptions::Mode::hexes};  ///< hexes 0: N / 64 (io::layout_quantization)
    bool layout_given = false;
    unsigned threads = 0;
    std::int32_t scale = 1;
    std::uint32_t smooth = io::kPipelineSmoothRounds;
    bool quiet = false;
    bool progress = false;
    bool optimize_map = io::kPipelineOptimizeMap;
    bool explain_inverted = false;
    io::RemeshWhen remesh = io::RemeshWhen::never;  // opt-in until it pays (engine/DESIGN.md, Remeshing)
    remesh::RemeshOptions rm;
};

std::optional<MeshOptions> parse_mesh(std::span<const std::string_view> args, std::ostream& out) {
    MeshOptions opt;
    opt.c = io::pipeline_collapse_options();
    ArgReader r(args, "mesh");
    while (!r.done()) {
        const std::string_view name = r.next_option_or_positional();
        if (name == "-h" || name == "--help") {
            r.no_value(name);
            out << mesh_usage();
            return std::nullopt;
        }
        auto file = [&](std::string& into) {
            into = std::string(r.value(name));
            if (into.empty()) r.fail(str("option '", name, "' needs a file name"));
        };
        if (parse_quantization_option(r, name, opt.quant) || parse_collapse_option(r, name, opt.c) ||
            parse_remesh_option(r, name, opt.remesh, opt.rm)) {
        } else if (name == "--explain-inverted") {
            r.no_value(name);
            opt.explain_inverted = true;
        } else if (name == "--block-structured") {
            r.no_value(name);
            opt.block_structured = true;
        } else if (name == "--layout") {
            const std::string_view v = r.value(name);
            opt.layout_given = true;
            if (v == "coarsest") opt.layout.mode = QuantizeOptions::Mode::coarsest;
            else opt.layout.hexes = parse_int<std::uint64_t>(r, name, v, 1, 1'000'000'000);
        } else if (name == "-o" || name == "--output") {
            file(opt.output);
            const std::string ext = std::filesystem::path(opt.output).extension().string();
            if (ext != ".mesh" && ext != ".vtu" && ext != ".ovm")
                r.fail(str("invalid output '", opt.output, "': expected a .mesh, .vtu or .ovm file"));
        } else if (name == "--stats") {
            file(opt.stats);
        } else if (name == "--scale") {
            opt.scale = parse_int<std::int32_t>(r, name, r.value(name), 1, 1000);
        } else if (name == "--smooth") {
            opt.smooth = parse_int<std::uint32_t>(r, name, r.value(name), 0, 1000);
        } else if (name == "--threads") {
            opt.threads = parse_int<unsigned>(r, name, r.value(name), 1, 256);
        } else if (name == "--optimize-map" || name == "--no-optimize-map") {
            r.no_value(name);
            opt.optimize_map = name == "--optimize-map";
        } else if (name == "--quiet") {
            r.no_value(name);
            opt.quiet = true;
        } else if (name == "--progress") {
            r.no_value(name);
            opt.progress = true;
        } else if (!name.starts_with("-")) {
            if (!opt.input.empty()) r.fail(str("unexpected argument '", name, "' (one input file)"));
            opt.input = std::string(name);
        } else {
            r.fail(str("unknown option '", name, "'"));
        }
    }
    if (opt.input.empty()) r.fail("an input file is required: hexcollapse mesh MODEL.hexex --coarsest");
    if (!opt.quant.given) r.fail("a quantization is required: --coarsest, --hexes N or --quantization Q.hexq");
    if (opt.block_structured && (!opt.quant.hexq.empty() || opt.quant.q.mode != QuantizeOptions::Mode::hexes))
        r.fail("--block-structured needs --hexes N (the resolution of the re-quantization)");
    if (opt.layout_given && !opt.block_structured) r.fail("--layout needs --block-structured");
    return opt;
}

using io::PrepSeconds;

/// The block layout's quantization as the report and the stats name it: "coarsest" or "hexes M".
std::string layout_name(const MeshOptions& opt) {
    const QuantizeOptions q = io::layout_quantization(opt.layout, opt.quant.q);
    return q.mode == QuantizeOptions::Mode::coarsest ? std::string("coarsest") : str("hexes ", q.hexes);
}

std::string stats_json(const MeshOptions& opt, const io::HexRun& run, const PrepSeconds& prep,
                       const CollapseReport* rep) {
    std::ostringstream os;
    io::TextOut j(os);
    const auto& s = run.seconds;
    const auto& q = run.quality;
    const std::string quantization = !opt.quant.hexq.empty() ? opt.quant.hexq
                                     : opt.quant.q.mode == QuantizeOptions::Mode::coarsest
                                         ? std::string("coarsest")
                                         : str("hexes ", opt.quant.q.hexes);
    j << "{\n  \"input\": " << json_string(opt.input) << ",\n  \"quantization\": " << json_string(quantization)
      << ",\n  \"block_structured\": " << (opt.block_structured ? "true" : "false");
    if (opt.block_structured) j << ",\n  \"layout\": " << json_string(layout_name(opt));
    j << ",\n  \"scale\": " << opt.scale
      << ",\n  \"smooth\": " << opt.smooth << ",\n";
    if (rep) j << collapse_json_members(*rep) << "  \"collapse_error\": " << json_string(rep->result.error) << ",\n";
    if (prep.remeshed) j << remesh_json_member(*prep.remeshed);
    j << "  \"seconds\": {\"read\": " << s.read << ", \"build\": " << s.build << ", \"quantize\": " << prep.quantize
      << ", \"collapse\": " << prep.collapse << ", \"remesh\": " << prep.remesh << ", \"requantize\": " << prep.requantize << ", \"igm\": " << s.igm
      << ", \"extract\": " << s.extract << ", \"total\": " << s.total << "}";
    if (rep && !rep->result.ok) {  // no map: the collapse stopped
        j << "\n}\n";
        j.flush();
        return os.str();
    }
    if (run.distortion)
        j << ",\n  \"optimize_map\": {\"energy_before\": " << run.distortion->energy_before << ", \"energy_after\": "
          << run.distortion->energy_after << ", \"iterations\": " << run.distortion->iterations << ", \"variables\": "
          << run.distortion->variables << ", \"reverted\": " << (run.distortion->reverted ? "true" : "false")
          << ", \"seconds\": " << run.distortion->seconds << "}";
    j << ",\n  \"igm\": {\"blocks\": " << run.map.blocks.size() << ", \"bijective_blocks_tutte\": "
      << run.map.bijective_blocks_after_tutte() << ", \"bijective_blocks\": " << run.map.bijective_blocks()
      << ", \"splits\": " << run.map.splits << "},\n"
      << "  \"hex\": {\"hexes\": " << q.hexes << ", \"min_scaled_jacobian\": " << q.min_scaled_jacobian
      << ", \"avg_scaled_jacobian\": " << q.avg_scaled_jacobian << ", \"inverted\": " << q.inverted
      << ", \"bijective_blocks_percent\": " << run.map.bijective_blocks_percent()
      << ", \"conforming\": " << (run.conformity.ok() ? "true" : "false") << ", \"unlocated_points\": "
      << run.hexes.unlocated << ", \"sj_histogram\": [";
    for (int i = 0; i < hex::Quality::kSjBins; ++i) j << (i ? ", " : "") << q.sj_histogram[std::size_t(i)];
    j << "]}\n}\n";
    j.flush();
    return os.str();
}

}  // namespace

void print_hex_report(const io::HexRun& run, std::ostream& out) {
    const auto& q = run.quality;
    const Complex& cx = run.model->cx;
    out << "complex        |B| " << cx.n_blocks() << "  |P| " << cx.n_patches() << "  |A| " << cx.n_arcs()
        << "  |N| " << cx.n_nodes() << "\n"
        << "igm            bijective blocks after Tutte " << run.map.bijective_blocks_after_tutte() << "/"
        << run.map.blocks.size() << ", after untangling " << run.map.bijective_blocks() << "/"
        << run.map.blocks.size() << " (" << run.map.bijective_blocks_percent() << "%), splits "
        << run.map.splits << "\n";
    if (const auto& d = run.distortion)
        out << "optimize map   symmetric Dirichlet " << d->energy_before << " -> " << d->energy_after << "  ("
            << d->iterations << " L-BFGS iterations, " << d->variables << " free vertices"
            << (d->reverted ? ", reverted: a tet inverted" : "") << ", " << d->seconds << " s)\n";
    for (std::size_t b = 0; b < run.map.blocks.size(); ++b) {
        const igm::BlockMap& bm = run.map.blocks[b];
        if (!bm.bijective())
            out << "  block " << b << " not bijective: " << bm.inverted_final << " of " << bm.tets.size()
                << " tets inverted (after Tutte " << bm.inverted_tutte << "), " << bm.free_verts
                << " free vertices, " << bm.untangle_rounds << " untangling rounds\n";
    }
    out
        << "hexes          " << q.hexes << " (quantization: " << hex::expected_hexes(run.map) << "), vertices "
        << run.hexes.n_verts() << "\n"
        << "scaled Jacobian min " << q.min_scaled_jacobian << "  avg " << q.avg_scaled_jacobian << "  inverted "
        << q.inverted << "\n"
        << "conforming     " << (run.conformity.ok() ? "yes" : "NO") << " (interior quads "
        << run.conformity.interior_quads << ", boundary quads " << run.conformity.boundary_quads << ")\n";
}

/// mesh --explain-inverted: two lines per inverted hex (hex::explain_inverted).
void print_inverted(const io::HexRun& run, std::ostream& out) {
    static constexpr std::array<const char*, 4> kDim{"node", "arc", "patch", "block"};
    static constexpr std::array<const char*, 4> kFree{"fixed", "on-arc", "on-patch", "free"};
    for (const hex::InvertedHex& r : hex::explain_inverted(run.hexes, &run.map, &run.model->cx)) {
        std::array<int, 4> n{};
        for (const auto& c : r.corners) ++n[std::size_t(c.freedom)];
        out << "inverted hex   " << r.hex << " (block " << r.block.v << ")  scaled Jacobian " << r.scaled_jacobian
            << "  corners fixed " << n[0] << ", on arcs " << n[1] << ", on patches " << n[2] << ", free " << n[3];
        if (!r.searched)
            out << "  (a corner on a patch or free: not searched)\n";
        else
            out << "  best over the arcs' polyline points " << r.best << " (" << r.tried << " placements)"
                << (r.best > 0 ? ": a valid placement exists" : ": none valid") << "\n";
        out << "  corners     ";
        for (const auto& c : r.corners)
            out << " " << c.vertex << ":" << kDim[std::min<std::size_t>(c.dim, 3)] << ":"
                << kFree[std::size_t(c.freedom)] << ":" << c.jacobian;
        out << "\n";
    }
}

std::string mesh_usage() {
    return "Usage: hexcollapse mesh MODEL.hexex (--coarsest | --hexes N | --quantization Q.hexq)\n"
           "                        [--block-structured [--layout M|coarsest]] [--order O] [--seed S]\n"
           "                        [--check C]\n"
           "                        [-o OUT.{mesh,vtu,ovm}] [--stats S.json] [--scale K] [--smooth R]\n"
           "                        [--no-optimize-map] [--threads N] [--quiet] [--progress]\n"
           "                        [--explain-inverted]\n"
           "                        [--remesh | --no-remesh]\n"
           "                        [--remesh-target DEG] [--relax | --no-relax] [--no-node-merge]\n"
           "                        [--patch-merge] [--arc-merge]\n"
           "\n"
           "The whole pipeline: build the complex from the model's walls, quantize it (or import a quantization),\n"
           "collapse its zero elements when it has any (as hexcollapse collapse, paper Sec. 6.2), map every block\n"
           "onto its integer cuboid (arcs by length fraction, patches by 2D Tutte, blocks by 3D Tutte and\n"
           "foldover-free untangling), extract one hex per unit cell and report the hex count, scaled Jacobian\n"
           "(min, average), inverted hexes, conformity and the share of blocks whose map is bijective.\n"
           "\n"
           "Options:\n"
           "  --coarsest              quantize as coarse as the constraints allow (zero elements are collapsed)\n"
           "  --hexes N               quantize towards N hexes\n"
           "  -q, --quantization Q    import a .hexq file (one integer length per arc, arcs named by vertex paths)\n"
           "  --block-structured      with --hexes N (paper Sec. 8.5): collapse under a moderately coarse\n"
           "                          quantization (the block layout), then re-quantize the reduced complex\n"
           "                          with every arc >= 1 towards N hexes\n"
           "  --layout M|coarsest     the block layout's quantization: towards M hexes (default N/64, a layout\n"
           "                          hex about 4x4x4 hexes) or the coarsest (more collapses, more distortion)\n"
           "  --order, --seed, --check  the collapse's options (hexcollapse collapse --help; default check: end)\n"
           "  --relax, --no-relax     after the collapses, shorten arcs and shrink patches in the parametric\n"
           "                          metric by shifts (paper Sec. 6.2.2; default: on)\n"
           "  --node-merge, --no-node-merge  as hexcollapse collapse --help (default: on)\n"
           "  --patch-merge, --no-patch-merge  as hexcollapse collapse --help (default here: off)\n"
           "  --arc-merge, --no-arc-merge  as hexcollapse collapse --help (default here: off)\n"
           "  -o, --output OUT        write the hex mesh: Medit .mesh, VTK .vtu (block id, feature and boundary\n"
           "                          tags) or OpenVolumeMesh ASCII .ovm (atomically)\n"
           "  --stats S.json          write seconds per stage, the collapse's counts and the hex quality as JSON\n"
           "                          (atomically)\n"
           "  --scale K               multiply every arc length by K after the collapse (a uniformly finer\n"
           "                          quantization, K^3 times the hexes; default 1)\n"
           "  --smooth R              R rounds of hex vertex smoothing: interior vertices move freely, boundary and\n"
           "                          feature vertices slide on their own patch or arc, nodes along their crease\n"
           "                          or on their boundary patches (feature, singular, corner nodes stay); a move is\n"
           "                          kept only if its hexes get no more inverted ones and their worst scaled\n"
           "                          Jacobian does not drop (default 10, 0: none)\n"
           "  --remesh                remesh the tet mesh before the map (paper App. A.3, engine/remesh; off by\n"
           "                          default: cheaper than the collapse now, but it has not raised the share\n"
           "                          of bijective block maps)\n"
           "  --no-remesh             never remesh (the default)\n"
           "  --remesh-target DEG     remesh until every tet's smallest dihedral angle is >= DEG (default 5)\n"
           "  --optimize-map, --no-optimize-map  after the blockwise maps, lower their distortion (symmetric\n"
           "                          Dirichlet against the XYZ shape, every block-interior and patch-interior\n"
           "                          vertex free, nodes and arcs fixed, no tet flips; default: on)\n"
           "  --explain-inverted      for every inverted hex: its corners' freedom under --smooth's rules and,\n"
           "                          when only arc corners may move, the best scaled Jacobian over their\n"
           "                          arcs' polyline points (whether any smoothing could make it valid)\n"
           "  --threads N             threads mapping blocks (default: all cores; results do not depend on it)\n"
           "  --quiet                 print nothing on success\n"
           "  --progress              print each stage, and the operator counts after every collapse operator,\n"
           "                          to stderr\n"
           "  -h, --help              print this help and exit\n"
           "\n"
           "Exit status: 0 a valid hex mesh, 1 inverted hexes or a non-conforming mesh (files still written), or\n"
           "the collapse stopped (the element and the reason are printed; no mesh), 2 usage error, 3 invalid\n"
           "input, a failed quantization or an unwritable output.\n";
}

int run_mesh_command(std::span<const std::string_view> args, std::ostream& out) {
    const auto opt = parse_mesh(args, out);
    if (!opt) return exit_ok;
    const auto t_start = std::chrono::steady_clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(); };
    igm::IgmOptions io_opt;
    io_opt.threads = opt->threads;
    io::HexRun run;
    PrepSeconds prep;
    auto stage = [&](const char* what) {
        if (opt->progress) std::cerr << "progress " << what << " (" << elapsed() << " s)" << std::endl;
    };
    stage("read and build");
    run.model = read_model(opt->input, &run.seconds.read, &run.seconds.build);
    io::PrepareOptions popt;
    popt.quant = opt->quant;
    popt.collapse = opt->c;
    popt.block_structured = opt->block_structured;
    popt.layout = opt->layout;
    popt.scale = opt->scale;
    popt.remesh = opt->remesh;
    popt.remesh_opt = opt->rm;
    if (opt->progress)
        popt.collapse.on_operator = [&m = run.model->mesh](const collapse::CollapseStats& st) {
            std::cerr << "progress collapse: " << st.arc_collapses << " arc, " << st.patch_collapses << " patch, "
                      << st.block_collapses << " block collapses, " << st.patch_bisections + st.block_bisections
                      << " bisections; " << m.n_tets() << " tets\n";
        };
    stage("quantize and collapse");
    const std::optional<CollapseReport> rep = io::prepare_model(*run.model, opt->input, popt, prep);
    const CollapseReport* rp = rep ? &*rep : nullptr;
    if (rep && !rep->result.ok) {
        run.seconds.total = elapsed();
        if (!opt->stats.empty()) io::write_file_atomically(opt->stats, stats_json(*opt, run, prep, rp));
        out << "file           " << opt->input << "\n";
        print_collapse_report(*rep, out);
        out << "no hex mesh: the collapse stopped: " << rep->result.error << "\n";
        return exit_violation;
    }
    stage("map and extract");
    io::mesh_model(run, {.igm = io_opt, .optimize = opt->optimize_map, .smooth = opt->smooth});
    stage("done");
    run.seconds.total = elapsed();
    if (!opt->output.empty()) io::write_hex_mesh(opt->output, run.hexes);
    if (!opt->stats.empty()) io::write_file_atomically(opt->stats, stats_json(*opt, run, prep, rp));
    const bool ok = run.quality.inverted == 0 && run.conformity.ok();
    if (!opt->quiet || !ok) {
        const auto& s = run.seconds;
        out << "file           " << opt->input << "\n";
        if (opt->block_structured) out << "layout         " << layout_name(*opt) << "\n";
        if (rep) print_collapse_report(*rep, out);
        if (prep.remeshed) print_remesh_report(*prep.remeshed, out);
        print_hex_report(run, out);
        if (opt->explain_inverted) print_inverted(run, out);
        out << "seconds        read " << s.read << "  build " << s.build << "  quantize " << prep.quantize
            << "  collapse " << prep.collapse << (prep.remeshed ? str("  remesh ", prep.remesh) : std::string())
            << (opt->block_structured ? str("  requantize ", prep.requantize) : "")
            << "  igm " << s.igm << "  extract " << s.extract << "  total " << s.total << "\n";
        if (!opt->output.empty()) out << "wrote          " << opt->output << "\n";
        out << (ok ? "valid" : "invalid") << "\n";
    }
    return ok ? exit_ok : exit_violation;
}

}  // namespace hexc::cli
