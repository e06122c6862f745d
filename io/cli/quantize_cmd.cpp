#include "cli/quantize_cmd.hpp"

#include <chrono>
#include <optional>
#include <sstream>

#include "build/build_complex.hpp"
#include "check/check_topology.hpp"
#include "cli/args.hpp"
#include "cli/cli.hpp"
#include "io/atomic_file.hpp"
#include "io/build_model.hpp"
#include "io/hexex.hpp"
#include "io/hexq.hpp"
#include "quantize/check_quantization.hpp"
#include "quantize/ilp.hpp"
#include "quantize/quantize.hpp"

namespace hexc::cli {

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct QuantizeCmdOptions {
    std::string input, output, stats, import;
    QuantizeOptions q;
    bool mode_given = false;
};

std::optional<QuantizeCmdOptions> parse_quantize(std::span<const std::string_view> args, std::ostream& out) {
    QuantizeCmdOptions opt;
    ArgReader r(args, "quantize");
    auto set_mode = [&](QuantizeOptions::Mode m) {
        if (opt.mode_given) r.fail("give exactly one of --coarsest, --hexes N, --import Q.hexq");
        opt.mode_given = true;
        opt.q.mode = m;
    };
    while (!r.done()) {
        const std::string_view name = r.next_option_or_positional();
        if (name == "-h" || name == "--help") {
            r.no_value(name);
            out << quantize_usage();
            return std::nullopt;
        }
        if (name == "--coarsest") {
            r.no_value(name);
            set_mode(QuantizeOptions::Mode::coarsest);
        } else if (name == "--hexes") {
            set_mode(QuantizeOptions::Mode::hexes);
            opt.q.hexes = parse_int<std::uint64_t>(r, name, r.value(name), 1, 1'000'000'000);
        } else if (name == "--import") {
            set_mode(QuantizeOptions::Mode::coarsest);
            opt.import = std::string(r.value(name));
            if (opt.import.empty()) r.fail(str("option '", name, "' needs a file name"));
        } else if (name == "-o" || name == "--output" || name == "--stats") {
            std::string& dst = name == "--stats" ? opt.stats : opt.output;
            dst = std::string(r.value(name));
            if (dst.empty()) r.fail(str("option '", name, "' needs a file name"));
        } else if (!name.starts_with("-")) {
            if (!opt.input.empty()) r.fail(str("unexpected argument '", name, "' (one input file)"));
            opt.input = std::string(name);
        } else {
            r.fail(str("unknown option '", name, "'"));
        }
    }
    if (opt.input.empty()) r.fail("an input file is required: hexcollapse quantize MODEL.hexex --coarsest");
    if (!opt.mode_given) r.fail("give one of --coarsest, --hexes N, --import Q.hexq");
    return opt;
}


struct Times {
    double read = 0, build = 0, quantize = 0, check = 0;
};

std::string stats_json(const QuantizeCmdOptions& opt, const Model& md, const CriticalEntities& ce, const ZeroCounts& z,
                       const QuantizeStats& qs, const Times& t, bool valid) {
    std::uint32_t regions = 0, links = 0, nodes = 0;
    for (const auto k : ce.kind)
        (k == CriticalEntities::Kind::region ? regions : k == CriticalEntities::Kind::link ? links : nodes)++;
    const char* mode = !opt.import.empty() ? "import" : opt.q.mode == QuantizeOptions::Mode::coarsest ? "coarsest" : "hexes";
    std::ostringstream os;
    os << "{\n  \"input\": " << json_string(opt.input) << ",\n  \"mode\": \"" << mode << "\",\n  \"solver\": \""
       << ilp_solver_name() << "\",\n";
    if (!opt.import.empty()) os << "  \"import\": " << json_string(opt.import) << ",\n";
    if (opt.q.mode == QuantizeOptions::Mode::hexes) os << "  \"target_hexes\": " << opt.q.hexes << ",\n  \"scale\": " << qs.scale << ",\n";
    os << "  \"complex\": {\"blocks\": " << md.cx.n_blocks() << ", \"patches\": " << md.cx.n_patches() << ", \"arcs\": "
       << md.cx.n_arcs() << ", \"nodes\": " << md.cx.n_nodes() << "},\n"
       << "  \"critical\": {\"regions\": " << regions << ", \"links\": " << links << ", \"nodes\": " << nodes << "},\n"
       << "  \"zero\": {\"blocks\": " << z.blocks << ", \"patches\": " << z.patches << ", \"arcs\": " << z.arcs << "},\n"
       << "  \"hexes\": " << z.hexes << ",\n  \"valid\": " << (valid ? "true" : "false") << ",\n"
       << "  \"rounds\": " << qs.rounds << ",\n  \"cuts\": " << qs.cuts << ",\n  \"fallback_cuts\": " << qs.fallback_cuts << ",\n"
       << "  \"seconds\": {\"read\": " << t.read << ", \"build\": " << t.build << ", \"quantize\": " << t.quantize
       << ", \"check\": " << t.check << "}\n}\n";
    return os.str();
}

int run_quantize(const QuantizeCmdOptions& opt, std::ostream& out) {
    Times t;
    const std::unique_ptr<Model> md = read_model(opt.input, &t.read, &t.build);
    const CriticalEntities ce = critical_entities(md->cx);
    QuantizeStats qs;
    double t0 = now();
    if (!opt.import.empty()) {
        io::read_hexq(opt.import, md->mesh, md->emb, md->cx);
    } else {
        qs = quantize(md->cx, opt.q);
    }
    t.quantize = now() - t0;
    t0 = now();
    const std::vector<Violation> v = check_quantization(md->cx, ce);
    t.check = now() - t0;
    const bool valid = v.empty();
    const ZeroCounts z = v.empty() || v[0].rule.starts_with("quant.") ? zero_counts(md->cx) : ZeroCounts{};
    out << "file           " << opt.input << "\n"
        << "complex        |B| " << md->cx.n_blocks() << "  |P| " << md->cx.n_patches() << "  |A| " << md->cx.n_arcs()
        << "  |N| " << md->cx.n_nodes() << "  (critical entities " << ce.size() << ")\n";
    if (!opt.import.empty()) out << "quantization   imported " << opt.import << "\n";
    else if (opt.q.mode == QuantizeOptions::Mode::coarsest)
        out << "quantization   coarsest (" << qs.rounds << " integer programs, " << qs.cuts << " separation cuts)\n";
    else
        out << "quantization   target " << opt.q.hexes << " hexes, scale " << qs.scale << " (" << qs.rounds
            << " integer programs, " << qs.cuts << " separation cuts)\n";
    out << "zero elements  blocks " << z.blocks << "  patches " << z.patches << "  arcs " << z.arcs << "\n"
        << "hexes          " << z.hexes << "\n"
        << "check          " << (valid ? "valid" : first_violation(v)) << "\n"
        << "seconds        read " << t.read << "  build " << t.build << "  quantize " << t.quantize << "  check "
        << t.check << "\n";
    if (!opt.output.empty() && valid) {
        io::write_hexq(opt.output, md->mesh, md->emb, md->cx);
        out << "wrote          " << opt.output << "\n";
    }
    if (!opt.stats.empty()) {
        io::write_file_atomically(opt.stats, stats_json(opt, *md, ce, z, qs, t, valid));
        out << "wrote          " << opt.stats << "\n";
    }
    out << (valid ? "valid" : "invalid") << "\n";
    return valid ? exit_ok : exit_violation;
}

}  // namespace

std::string json_string(const std::string& s) {
    std::string o = "\"";
    for (const char c : s) {
        if (c == '"' || c == '\\') o += '\\', o += c;
        else if (static_cast<unsigned char>(c) < 0x20) o += str("\\u00", "0123456789abcdef"[(c >> 4) & 15], "0123456789abcdef"[c & 15]);
        else o += c;
    }
    return o + "\"";
}

std::string quantize_usage() {
    const QuantizeOptions d;
    return str(
        "Usage: hexcollapse quantize MODEL.hexex (--coarsest | --hexes N | --import Q.hexq) [-o OUT.hexq]\n"
        "                            [--stats S.json]\n"
        "\n"
        "Read a tet mesh with charts and walls, rebuild the embedded complex, and give every arc an integer\n"
        "length: opposite patch sides equal, blocks cuboids, every critical link at least 1, and boundaries,\n"
        "features and singularities kept apart (separation). The integer programs are solved by ", ilp_solver_name(), ",\n"
        "with separation added as cuts until the validator accepts. Prints the zero elements (blocks, patches\n"
        "and arcs of zero extent), the hex count, the validator's verdict and the times.\n"
        "\n"
        "Options:\n"
        "  --coarsest          as few hex layers as the constraints allow (minimum total arc length)\n"
        "  --hexes N           scale the parametrization so the hex count approaches N, then quantize as close\n"
        "                      to the scaled lengths as the constraints allow (N in 1..10^9)\n"
        "  --import Q.hexq     validate a quantization computed elsewhere instead (arcs named by vertex paths)\n"
        "  -o, --output F      write the quantization as .hexq (only when valid; atomically)\n"
        "  --stats S.json      write counts, zero elements and times as JSON (atomically)\n"
        "  -h, --help          print this help and exit\n"
        "\n"
        "--hexes stops each integer program at a ", 100 * d.hexes_gap, "% gap or after ", d.node_limit,
        " branch-and-bound nodes; any program\n"
        "stops after ", d.seconds_per_solve, " s (then the best solution found is used).\n"
        "Exit status: 0 valid, 1 the imported quantization is invalid (the violated constraint is printed),\n"
        "2 usage error, 3 invalid input, unreadable file, or no valid quantization found.\n");
}

int run_quantize_command(std::span<const std::string_view> args, std::ostream& out) {
    const auto opt = parse_quantize(args, out);
    return opt ? run_quantize(*opt, out) : exit_ok;
}

}  // namespace hexc::cli
