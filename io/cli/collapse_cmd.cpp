#include "cli/collapse_cmd.hpp"

#include <chrono>
#include <optional>
#include <sstream>

#include "cli/args.hpp"
#include "cli/cli.hpp"
#include "cli/quantize_cmd.hpp"
#include "collapse/collapse.hpp"
#include "io/atomic_file.hpp"
#include "io/hexq.hpp"
#include "io/vtu_complex.hpp"
#include "quantize/check_quantization.hpp"
#include "quantize/quantize.hpp"

namespace hexc::cli {

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct CollapseCmdOptions {
    std::string input, quantization, output, before, stats;
    collapse::CollapseOptions c;
    bool dry_run = false;
};

std::optional<CollapseCmdOptions> parse_collapse(std::span<const std::string_view> args, std::ostream& out) {
    CollapseCmdOptions opt;
    ArgReader r(args, "collapse");
    while (!r.done()) {
        const std::string_view name = r.next_option_or_positional();
        if (name == "-h" || name == "--help") {
            r.no_value(name);
            out << collapse_usage();
            return std::nullopt;
        }
        auto file = [&](std::string& into) {
            into = std::string(r.value(name));
            if (into.empty()) r.fail(str("option '", name, "' needs a file name"));
        };
        if (name == "--quantization" || name == "-q") {
            file(opt.quantization);
        } else if (name == "-o" || name == "--output" || name == "--before") {
            file(name == "--before" ? opt.before : opt.output);
        } else if (name == "--stats") {
            file(opt.stats);
        } else if (name == "--order") {
            const std::string_view v = r.value(name);
            if (v == "smallest") opt.c.order = collapse::Order::smallest;
            else if (v == "random") opt.c.order = collapse::Order::random;
            else if (v == "coordinated") r.fail("--order coordinated (Sec. 6.2.1) is not implemented yet: use smallest or random");
            else r.fail(str("invalid value '", v, "' for --order: expected smallest, random or coordinated"));
        } else if (name == "--seed") {
            opt.c.seed = parse_int<std::uint64_t>(r, name, r.value(name), 0, UINT64_MAX);
        } else if (name == "--check") {
            const std::string_view v = r.value(name);
            if (v == "every") opt.c.check = collapse::CheckMode::every;
            else if (v == "end") opt.c.check = collapse::CheckMode::end;
            else if (v == "off") opt.c.check = collapse::CheckMode::off;
            else r.fail(str("invalid value '", v, "' for --check: expected every, end or off"));
        } else if (name == "--dry-run") {
            r.no_value(name);
            opt.dry_run = true;
        } else if (!name.starts_with("-")) {
            if (!opt.input.empty()) r.fail(str("unexpected argument '", name, "' (one input file)"));
            opt.input = std::string(name);
        } else {
            r.fail(str("unknown option '", name, "'"));
        }
    }
    if (opt.input.empty()) r.fail("an input file is required: hexcollapse collapse MODEL.hexex [--quantization Q.hexq]");
    return opt;
}

struct Counts {
    std::uint32_t blocks = 0, patches = 0, arcs = 0, nodes = 0;
};

Counts live_counts(const Complex& cx) {
    Counts c;
    for (std::uint32_t i = 0; i < cx.n_blocks(); ++i) c.blocks += cx.alive(Block{i});
    for (std::uint32_t i = 0; i < cx.n_patches(); ++i) c.patches += cx.alive(Patch{i});
    for (std::uint32_t i = 0; i < cx.n_arcs(); ++i) c.arcs += cx.alive(Arc{i});
    for (std::uint32_t i = 0; i < cx.n_nodes(); ++i) c.nodes += cx.alive(Node{i});
    return c;
}

std::string counts_json(const Counts& c) {
    return str("{\"blocks\": ", c.blocks, ", \"patches\": ", c.patches, ", \"arcs\": ", c.arcs, ", \"nodes\": ", c.nodes, "}");
}

std::string zero_json(const ZeroCounts& z) {
    return str("{\"blocks\": ", z.blocks, ", \"patches\": ", z.patches, ", \"arcs\": ", z.arcs, "}");
}

/// JSON string literal (quotes, backslashes and control characters escaped).
std::string json_string(const std::string& s) {
    std::string o = "\"";
    for (const char c : s) {
        if (c == '"' || c == '\\') o += '\\', o += c;
        else if (static_cast<unsigned char>(c) < 0x20) o += ' ';
        else o += c;
    }
    return o + "\"";
}

struct Times {
    double read = 0, build = 0, quantize = 0, collapse = 0, total = 0;
};

}  // namespace

std::string collapse_usage() {
    return "Usage: hexcollapse collapse MODEL.hexex [--quantization Q.hexq] [--order smallest|random] [--seed S]\n"
           "                            [--check every|end|off] [--stats S.json] [--before B.vtu] [-o OUT.vtu]\n"
           "                            [--dry-run]\n"
           "\n"
           "Read a tet mesh with charts and walls, rebuild the embedded complex, quantize it (coarsest) or import\n"
           "a quantization, and collapse every zero element (paper Sec. 6.2): pillow-block, cigar-block and\n"
           "pillow-patch collapses and zero-arc collapses (NODEARCPATCHSHIFT edge by edge), with the embedding in\n"
           "the tet mesh kept valid by local refinement and de-refinement. Prints the row of the paper's tables:\n"
           "counts before and after, zero elements, operations, refinement, tets and times.\n"
           "Not yet: patch and block bisection (quasi-pillow patches and blocks of T-meshes stop the run with the\n"
           "element named), the coordinated order, feature surfaces next to zero arcs.\n"
           "\n"
           "Options:\n"
           "  -q, --quantization Q  the .hexq to collapse (default: the coarsest valid quantization)\n"
           "  --order O             smallest (default: zero arcs by parametric length, least-effort direction)\n"
           "                        or random (seeded)\n"
           "  --seed S              seed of the random order (default 1)\n"
           "  --check C             every: check_embedding + check_tmesh after every operator; end (default): at\n"
           "                        the end; off\n"
           "  --stats S.json        write the table row as JSON (atomically)\n"
           "  --before B.vtu        write the complex before the collapse (atomically)\n"
           "  -o, --output OUT.vtu  write the collapsed complex (atomically; only when every zero is gone)\n"
           "  --dry-run             connectivity only: which collapses the quantization needs, no mesh updates\n"
           "  -h, --help            print this help and exit\n"
           "\n"
           "Exit status: 0 every zero element collapsed and valid, 1 the collapse stopped (the element and the\n"
           "reason are printed) or a check failed, 2 usage error, 3 invalid input or unreadable file.\n";
}

int run_collapse_command(std::span<const std::string_view> args, std::ostream& out) {
    const auto o = parse_collapse(args, out);
    if (!o) return exit_ok;
    const CollapseCmdOptions& opt = *o;
    Times t;
    const double t_start = now();
    const std::unique_ptr<Model> md = read_model(opt.input, &t.read, &t.build);
    Model& m = *md;
    double t0 = now();
    if (!opt.quantization.empty()) io::read_hexq(opt.quantization, m.mesh, m.emb, m.cx);
    else (void)quantize(m.cx, {});
    t.quantize = now() - t0;
    const auto qv = check_quantization(m.cx);
    if (!qv.empty()) throw std::runtime_error(str("the quantization is invalid: ", qv.front().rule, ": ", qv.front().detail));
    std::uint64_t walls = 0;
    for (std::uint32_t ti = 0; ti < m.mesh.tet_capacity(); ++ti)
        if (m.mesh.alive(Tet{ti}))
            for (int lf = 0; lf < 4; ++lf) walls += m.emb.halfpatch_of(hf(Tet{ti}, lf)) == HalfPatch(m.emb.patch_of(hf(Tet{ti}, lf)), 0);
    const std::uint32_t verts0 = m.mesh.n_verts(), tets0 = m.mesh.n_tets();
    const Counts before = live_counts(m.cx);
    const ZeroCounts z0 = zero_counts(m.cx);
    if (!opt.before.empty()) io::write_complex_vtu(opt.before, m.mesh, m.cx, m.emb);
    collapse::CollapseStats st;
    t0 = now();
    const collapse::CollapseResult r = collapse::collapse_zeros(m.cx, opt.dry_run ? nullptr : &m.mesh,
                                                                opt.dry_run ? nullptr : &m.emb, opt.c, st);
    t.collapse = now() - t0;
    t.total = now() - t_start;
    const Counts after = live_counts(m.cx);
    const ZeroCounts z1 = zero_counts(m.cx);
    const std::uint64_t zero_left = std::uint64_t{z1.blocks} + z1.patches + z1.arcs;
    const bool valid = r.ok;
    out << "file           " << opt.input << "\n"
        << "input          |V| " << verts0 << "  |T| " << tets0 << "  walls " << walls << "\n"
        << "complex before |B| " << before.blocks << "  |P| " << before.patches << "  |A| " << before.arcs << "  |N| "
        << before.nodes << "\n"
        << "zero           blocks " << z0.blocks << "  patches " << z0.patches << "  arcs " << z0.arcs << "\n"
        << "operations     arc collapses " << st.arc_collapses << "  patch collapses " << st.patch_collapses
        << "  block collapses " << st.block_collapses << "  patch bisections " << st.patch_bisections
        << "  block bisections " << st.block_bisections << (opt.dry_run ? "  (dry run)" : "") << "\n"
        << "complex after  |B| " << after.blocks << "  |P| " << after.patches << "  |A| " << after.arcs << "  |N| "
        << after.nodes << "\n"
        << "refinement     edge splits " << st.shift.edge_splits << "  face splits " << st.shift.face_splits
        << "  tet splits " << st.shift.tet_splits << "  edge collapses " << st.shift.collapses << "\n"
        << "tets after     " << m.mesh.n_tets() << "\n"
        << "zero left      " << zero_left << "\n"
        << "checks run     " << st.checks_run << " (" << collapse::to_string(opt.c.check) << ")\n"
        << "seconds        read " << t.read << "  build " << t.build << "  quantize " << t.quantize << "  collapse "
        << t.collapse << "  total " << t.total << "\n";
    if (!r.ok) out << "stopped        " << r.error << "\n";
    if (!opt.output.empty() && valid && !opt.dry_run) {
        io::write_complex_vtu(opt.output, m.mesh, m.cx, m.emb);
        out << "wrote          " << opt.output << "\n";
    }
    if (!opt.stats.empty()) {
        std::ostringstream js;
        js << "{\n  \"input\": {\"file\": " << json_string(opt.input) << ", \"vertices\": " << verts0 << ", \"tets\": " << tets0
           << ", \"walls\": " << walls << "},\n"
           << "  \"complex_before\": " << counts_json(before) << ",\n"
           << "  \"zero\": " << zero_json(z0) << ",\n"
           << "  \"ops\": {\"arc_collapses\": " << st.arc_collapses << ", \"patch_collapses\": " << st.patch_collapses
           << ", \"block_collapses\": " << st.block_collapses << ", \"patch_bisections\": " << st.patch_bisections
           << ", \"block_bisections\": " << st.block_bisections << "},\n"
           << "  \"complex_after\": " << counts_json(after) << ",\n"
           << "  \"refinement\": {\"edge_splits\": " << st.shift.edge_splits << ", \"face_splits\": " << st.shift.face_splits
           << ", \"tet_splits\": " << st.shift.tet_splits << ", \"edge_collapses\": " << st.shift.collapses << "},\n"
           << "  \"tets_after\": " << m.mesh.n_tets() << ",\n  \"zero_remaining\": " << zero_left << ",\n"
           << "  \"valid\": " << (valid ? "true" : "false") << ",\n  \"checks_run\": " << st.checks_run << ",\n"
           << "  \"dry_run\": " << (opt.dry_run ? "true" : "false") << ",\n"
           << "  \"error\": " << json_string(r.error) << ",\n"
           << "  \"seconds\": {\"read\": " << t.read << ", \"build\": " << t.build << ", \"quantize\": " << t.quantize
           << ", \"collapse\": " << t.collapse << ", \"total\": " << t.total << "}\n}\n";
        io::write_file_atomically(opt.stats, js.str());
        out << "wrote          " << opt.stats << "\n";
    }
    out << (valid ? "collapsed" : "not collapsed") << "\n";
    return valid ? exit_ok : exit_violation;
}

}  // namespace hexc::cli
