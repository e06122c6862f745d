#include "cli/mesh_cmd.hpp"

#include <chrono>
#include <optional>
#include <sstream>

#include "cli/args.hpp"
#include "cli/cli.hpp"
#include "io/atomic_file.hpp"
#include "io/hexmesh_out.hpp"
#include "io/hexmesh_pipeline.hpp"
#include "io/text_out.hpp"

namespace hexc::cli {

namespace {

struct MeshOptions {
    std::string input, quantization, output, stats;
    unsigned threads = 0;
    std::int32_t scale = 1;
    std::uint32_t smooth = 0;
    bool quiet = false;
};

std::optional<MeshOptions> parse_mesh(std::span<const std::string_view> args, std::ostream& out) {
    MeshOptions opt;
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
        if (name == "--quantization" || name == "-q") {
            file(opt.quantization);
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
        } else if (name == "--quiet") {
            r.no_value(name);
            opt.quiet = true;
        } else if (!name.starts_with("-")) {
            if (!opt.input.empty()) r.fail(str("unexpected argument '", name, "' (one input file)"));
            opt.input = std::string(name);
        } else {
            r.fail(str("unknown option '", name, "'"));
        }
    }
    if (opt.input.empty()) r.fail("an input file is required: hexcollapse mesh MODEL.hexex --quantization Q.hexq");
    if (opt.quantization.empty()) r.fail("a quantization is required: --quantization Q.hexq");
    return opt;
}

/// s as the body of a JSON string.
std::string json_escape(std::string_view s) {
    std::string out;
    for (const char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            out += str("\\u00", "0123456789abcdef"[(c >> 4) & 15], "0123456789abcdef"[c & 15]);
        } else {
            out += c;
        }
    }
    return out;
}

std::string stats_json(const MeshOptions& opt, const io::HexRun& run) {
    std::ostringstream os;
    io::TextOut j(os);
    const auto& s = run.seconds;
    const auto& q = run.quality;
    j << "{\n  \"input\": \"" << json_escape(opt.input) << "\",\n  \"quantization\": \"" << json_escape(opt.quantization) << "\",\n  \"scale\": " << opt.scale << ",\n  \"smooth\": " << opt.smooth << ",\n"
      << "  \"seconds\": {\"read\": " << s.read << ", \"build\": " << s.build << ", \"igm\": " << s.igm
      << ", \"extract\": " << s.extract << ", \"total\": " << s.total << "},\n"
      << "  \"igm\": {\"blocks\": " << run.map.blocks.size() << ", \"bijective_blocks_tutte\": "
      << run.map.bijective_blocks_after_tutte() << ", \"bijective_blocks\": " << run.map.bijective_blocks()
      << ", \"splits\": " << run.map.splits << "},\n"
      << "  \"hex\": {\"hexes\": " << q.hexes << ", \"min_scaled_jacobian\": " << q.min_scaled_jacobian
      << ", \"avg_scaled_jacobian\": " << q.avg_scaled_jacobian << ", \"inverted\": " << q.inverted
      << ", \"bijective_blocks_percent\": " << run.map.bijective_blocks_percent()
      << ", \"conforming\": " << (run.conformity.ok() ? "true" : "false") << ", \"unlocated_points\": "
      << run.hexes.unlocated << "}\n}\n";
    j.flush();
    return os.str();
}

}  // namespace

std::string mesh_usage() {
    return "Usage: hexcollapse mesh MODEL.hexex --quantization Q.hexq [-o OUT.{mesh,vtu,ovm}] [--stats S.json]\n"
           "                        [--scale K] [--smooth R] [--threads N] [--quiet]\n"
           "\n"
           "Build the complex from the model's walls, apply the quantization, map every block onto its integer\n"
           "cuboid (arcs by length fraction, patches by 2D Tutte, blocks by 3D Tutte and foldover-free\n"
           "untangling), extract one hex per unit cell and report the hex count, scaled Jacobian (min, average),\n"
           "inverted hexes and the share of blocks whose map is bijective. The quantization must have no zero\n"
           "elements (collapse is not available yet).\n"
           "\n"
           "Options:\n"
           "  -q, --quantization Q    a .hexq file (one integer length per arc, arcs named by vertex paths)\n"
           "  -o, --output OUT        write the hex mesh: Medit .mesh, VTK .vtu (block id, feature and boundary\n"
           "                          tags) or OpenVolumeMesh ASCII .ovm (atomically)\n"
           "  --stats S.json          write seconds per stage and the hex quality as JSON (atomically)\n"
           "  --scale K               multiply every arc length by K (a uniformly finer quantization, K^3 times\n"
           "                          the hexes; default 1)\n"
           "  --smooth R              R rounds of smoothing of the block-interior hex vertices (boundary and\n"
           "                          features stay; a move is kept only if its hexes' worst scaled Jacobian\n"
           "                          does not drop; default 0)\n"
           "  --threads N             threads mapping blocks (default: all cores; results do not depend on it)\n"
           "  --quiet                 print nothing on success\n"
           "  -h, --help              print this help and exit\n"
           "\n"
           "Exit status: 0 a valid hex mesh, 1 inverted hexes or a non-conforming mesh (files still written),\n"
           "2 usage error, 3 invalid input (also: zero elements present) or an unwritable output.\n";
}

int run_mesh_command(std::span<const std::string_view> args, std::ostream& out) {
    const auto opt = parse_mesh(args, out);
    if (!opt) return exit_ok;
    igm::IgmOptions io_opt;
    io_opt.threads = opt->threads;
    io::HexRun run = io::run_hex_pipeline(opt->input, opt->quantization, opt->scale, io_opt, opt->smooth);
    if (!opt->output.empty()) io::write_hex_mesh(opt->output, run.hexes);
    if (!opt->stats.empty()) io::write_file_atomically(opt->stats, stats_json(*opt, run));
    const bool ok = run.quality.inverted == 0 && run.conformity.ok();
    if (!opt->quiet || !ok) {
        const auto& s = run.seconds;
        const auto& q = run.quality;
        const Complex& cx = run.model->cx;
        out << "file           " << opt->input << "\n"
            << "complex        |B| " << cx.n_blocks() << "  |P| " << cx.n_patches() << "  |A| " << cx.n_arcs()
            << "  |N| " << cx.n_nodes() << "\n"
            << "igm            bijective blocks after Tutte " << run.map.bijective_blocks_after_tutte() << "/"
            << run.map.blocks.size() << ", after untangling " << run.map.bijective_blocks() << "/"
            << run.map.blocks.size() << " (" << run.map.bijective_blocks_percent() << "%), splits "
            << run.map.splits << "\n";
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
            << run.conformity.interior_quads << ", boundary quads " << run.conformity.boundary_quads << ")\n"
            << "seconds        read " << s.read << "  build " << s.build << "  igm " << s.igm << "  extract "
            << s.extract << "  total " << s.total << "\n";
        if (!opt->output.empty()) out << "wrote          " << opt->output << "\n";
        out << (ok ? "valid" : "invalid") << "\n";
    }
    return ok ? exit_ok : exit_violation;
}

}  // namespace hexc::cli
