#include "cli/collapse_cmd.hpp"

#include <chrono>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "cli/args.hpp"
#include "cli/cli.hpp"
#include "cli/mesh_cmd.hpp"
#include "cli/quantize_cmd.hpp"
#include "collapse/collapse.hpp"
#include "io/atomic_file.hpp"
#include "io/hexmesh_out.hpp"
#include "io/hexmesh_pipeline.hpp"
#include "io/hexq.hpp"
#include "io/vtu_complex.hpp"
#include "quantize/check_quantization.hpp"
#include "quantize/quantize.hpp"
#include "synth/tmesh_gen.hpp"

namespace hexc::cli {

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct CollapseCmdOptions {
    std::string input, output, before, stats;
    collapse::CollapseOptions c;
    io::RemeshWhen remesh = io::RemeshWhen::never;  ///< --remesh: after the collapse
    remesh::RemeshOptions rm;
    QuantizationSource quant;  ///< default: coarsest
    bool dry_run = false;
    bool trace = false;  ///< --trace: one line per operator on stderr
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
        if (parse_quantization_option(r, name, opt.quant) || parse_collapse_option(r, name, opt.c) ||
            parse_remesh_option(r, name, opt.remesh, opt.rm)) {
        } else if (name == "-o" || name == "--output" || name == "--before") {
            file(name == "--before" ? opt.before : opt.output);
        } else if (name == "--stats") {
            file(opt.stats);
        } else if (name == "--dry-run" || name == "--trace") {
            r.no_value(name);
            (name == "--trace" ? opt.trace : opt.dry_run) = true;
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

/// --trace: after every operator, which kind ran (from the counts that grew), the live tets and what
/// this operator alone cost in refinement, node merges and wall time (stderr, so stdout keeps the report).
std::function<void(const collapse::CollapseStats&)> operator_tracer(const TetMesh& m) {
    struct Last {  // shared: std::function copies its callable
        collapse::CollapseStats stats;
        double t = now();
        std::uint64_t ops = 0;
    };
    auto last = std::make_shared<Last>();
    return [&m, last](const collapse::CollapseStats& s) {
        const collapse::CollapseStats& p = last->stats;
        const char* kind = s.arc_collapses > p.arc_collapses             ? "arc"
                           : s.patch_collapses > p.patch_collapses       ? "patch"
                           : s.block_collapses > p.block_collapses       ? "block"
                           : s.patch_bisections > p.patch_bisections     ? "patch-bisection"
                                                                         : "block-bisection";
        std::uint64_t refused = 0;
        for (std::size_t i = 0; i < std::size(s.shift.merge_refused); ++i)
            refused += s.shift.merge_refused[i] - p.shift.merge_refused[i];
        const double t = now();
        std::cerr << "trace " << ++last->ops << " " << kind << "  tets " << m.n_tets() << "  edge splits +"
                  << s.shift.edge_splits - p.shift.edge_splits << "  face splits +"
                  << s.shift.face_splits - p.shift.face_splits << "  merges +"
                  << s.shift.node_merges - p.shift.node_merges << " (refused +" << refused << ")  patch merges +"
                  << s.shift.patch_merges - p.shift.patch_merges << "  ms " << 1e3 * (t - last->t) << "\n";
        last->stats = s, last->t = t;
    };
}

std::string counts_json(const Counts& c) {
    return str("{\"blocks\": ", c.blocks, ", \"patches\": ", c.patches, ", \"arcs\": ", c.arcs, ", \"nodes\": ", c.nodes, "}");
}

std::string zero_json(const ZeroCounts& z) {
    return str("{\"blocks\": ", z.blocks, ", \"patches\": ", z.patches, ", \"arcs\": ", z.arcs, "}");
}


}  // namespace

bool parse_quantization_option(ArgReader& r, std::string_view name, QuantizationSource& src) {
    const bool import = name == "--quantization" || name == "-q";
    if (!import && name != "--coarsest" && name != "--hexes") return false;
    if (src.given) r.fail("give one of --quantization Q.hexq, --coarsest, --hexes N");
    src.given = true;
    if (import) {
        src.hexq = std::string(r.value(name));
        if (src.hexq.empty()) r.fail(str("option '", name, "' needs a file name"));
    } else if (name == "--coarsest") {
        r.no_value(name);
        src.q.mode = QuantizeOptions::Mode::coarsest;
    } else {
        src.q.mode = QuantizeOptions::Mode::hexes;
        src.q.hexes = parse_int<std::uint64_t>(r, name, r.value(name), 1, 1'000'000'000);
    }
    return true;
}

bool parse_collapse_option(ArgReader& r, std::string_view name, collapse::CollapseOptions& c) {
    if (name == "--order") {
        const std::string_view v = r.value(name);
        if (v == "smallest") c.order = collapse::Order::smallest;
        else if (v == "random") c.order = collapse::Order::random;
        else if (v == "coordinated") c.order = collapse::Order::coordinated;
        else r.fail(str("invalid value '", v, "' for --order: expected smallest, random or coordinated"));
    } else if (name == "--seed") {
        c.seed = parse_int<std::uint64_t>(r, name, r.value(name), 0, UINT64_MAX);
    } else if (name == "--check") {
        const std::string_view v = r.value(name);
        if (v == "every") c.check = collapse::CheckMode::every;
        else if (v == "end") c.check = collapse::CheckMode::end;
        else if (v == "off") c.check = collapse::CheckMode::off;
        else r.fail(str("invalid value '", v, "' for --check: expected every, end or off"));
    } else if (name == "--relax" || name == "--no-relax") {
        r.no_value(name);
        c.relax = name == "--relax";
    } else if (name == "--node-merge" || name == "--no-node-merge") {
        r.no_value(name);
        c.node_merge = name == "--node-merge";
    } else if (name == "--patch-merge" || name == "--no-patch-merge") {
        r.no_value(name);
        c.patch_merge = name == "--patch-merge";
    } else if (name == "--arc-merge" || name == "--no-arc-merge") {
        r.no_value(name);
        c.arc_merge = name == "--arc-merge";
    } else {
        return false;
    }
    return true;
}

bool parse_remesh_option(ArgReader& r, std::string_view name, io::RemeshWhen& when, remesh::RemeshOptions& o) {
    if (name == "--remesh") {
        r.no_value(name);
        when = io::RemeshWhen::always;
    } else if (name == "--no-remesh") {
        r.no_value(name);
        when = io::RemeshWhen::never;
    } else if (name == "--remesh-target") {
        o.target_min_dihedral = parse_int<int>(r, name, r.value(name), 1, 60);
    } else {
        return false;
    }
    return true;
}

void print_remesh_report(const remesh::RemeshStats& st, std::ostream& out) {
    out << "remesh         min dihedral " << st.before.min_dihedral << " -> " << st.after.min_dihedral << "  avg "
        << st.before.avg_dihedral << " -> " << st.after.avg_dihedral << "  min face angle " << st.before.min_face_angle
        << " -> " << st.after.min_face_angle << "  tets " << st.before.tets << " -> " << st.after.tets << "\n"
        << "remesh ops     relocations " << st.relocations << "  flips 2-3 " << st.flips_23 << "  3-2 " << st.flips_32
        << "  collapses " << st.collapses << "  splits " << st.splits << " (" << st.split_moves << " moved)  tets worked on "
        << st.pops << (st.budget_hit ? "  (budget hit)" : "")
        << "  seconds " << st.seconds << "\n";
}

std::string remesh_json_member(const remesh::RemeshStats& st) {
    auto q = [](const remesh::Quality& x) {
        return str("{\"min_dihedral\": ", x.min_dihedral, ", \"avg_dihedral\": ", x.avg_dihedral,
                   ", \"min_face_angle\": ", x.min_face_angle, ", \"tets\": ", x.tets, "}");
    };
    return str("  \"remesh\": {\"before\": ", q(st.before), ", \"after\": ", q(st.after), ", \"relocations\": ",
               st.relocations, ", \"flips_23\": ", st.flips_23, ", \"flips_32\": ", st.flips_32, ", \"collapses\": ",
               st.collapses, ", \"splits\": ", st.splits, ", \"split_moves\": ", st.split_moves,
               ", \"worked_on\": ", st.pops, ", \"budget_hit\": ", st.budget_hit ? "true" : "false",
               ", \"seconds\": ", st.seconds, "},\n");
}

namespace {

/// The geometry pass's stats (collapse/relax.hpp), or "" when it did not run.
std::string relax_json_member(const collapse::RelaxStats& x) {
    if (!x.ran) return "";
    return str("  \"relax\": {\"arc_shifts\": ", x.arc_shifts, ", \"patch_shifts\": ", x.patch_shifts,
               ", \"refused\": ", x.refused, ", \"rollbacks\": ", x.rollbacks, ", \"length_before\": ", x.length_before,
               ", \"length_after\": ", x.length_after, ", \"area_before\": ", x.area_before, ", \"area_after\": ",
               x.area_after, ", \"splits\": ", x.shift.edge_splits + x.shift.face_splits + x.shift.tet_splits,
               ", \"edge_collapses\": ", x.shift.collapses, ", \"seconds\": ", x.seconds, "},\n");
}

}  // namespace

std::string collapse_json_members(const CollapseReport& r) {
    const collapse::CollapseStats& st = r.st;
    return str("  \"zero\": ", zero_json(r.zero), ",\n",
               "  \"ops\": {\"arc_collapses\": ", st.arc_collapses, ", \"patch_collapses\": ", st.patch_collapses,
               ", \"block_collapses\": ", st.block_collapses, ", \"patch_bisections\": ", st.patch_bisections,
               ", \"block_bisections\": ", st.block_bisections, "},\n",
               "  \"complex_after\": ", counts_json(r.after), ",\n",
               "  \"refinement\": {\"edge_splits\": ", st.shift.edge_splits, ", \"face_splits\": ", st.shift.face_splits,
               ", \"tet_splits\": ", st.shift.tet_splits, ", \"edge_collapses\": ", st.shift.collapses,
               ", \"node_merges\": ", st.shift.node_merges, ", \"node_merges_inside\": ", st.shift.merges_inside,
               ", \"patch_merges\": ", st.shift.patch_merges, ", \"arc_merges\": ", st.shift.arc_merges, "},\n",
               "  \"tets_after\": ", r.tets_after, ",\n  \"zero_remaining\": ", r.zero_left, ",\n",
               "  \"checks_run\": ", st.checks_run, ",\n", relax_json_member(st.relax));
}

std::string collapse_usage() {
    return "Usage: hexcollapse collapse MODEL.hexex [--quantization Q.hexq | --coarsest | --hexes N]\n"
           "                            [--order smallest|random|coordinated]\n"
           "                            [--seed S] [--check every|end|off] [--stats S.json] [--before B.vtu]\n"
           "                            [-o OUT.vtu] [--dry-run] [--trace] [--relax] [--no-node-merge] [--no-patch-merge] [--no-arc-merge] [--remesh [--remesh-target DEG]]\n"
           "\n"
           "Read a tet mesh with charts and walls, rebuild the embedded complex, quantize it (coarsest) or import\n"
           "a quantization, and collapse every zero element (paper Sec. 6.2): pillow-block, cigar-block and\n"
           "pillow-patch collapses, zero-arc collapses (NODEARCPATCHSHIFT edge by edge), patch bisections\n"
           "(Alg. 3) and block bisections (Alg. 4), with the embedding in\n"
           "the tet mesh kept valid by local refinement and de-refinement. Prints the row of the paper's tables:\n"
           "counts before and after, zero elements, operations, refinement, tets and times.\n"
           "A run that cannot finish (a locked element, or a block bisection whose new patch could not be\n"
           "embedded) exits 1 naming the element.\n"
           "\n"
           "Options:\n"
           "  -q, --quantization Q  the .hexq to collapse (default: the coarsest valid quantization)\n"
           "  --coarsest            quantize as coarse as the constraints allow (the default)\n"
           "  --hexes N             quantize towards N hexes (hexcollapse quantize --hexes)\n"
           "  --order O             smallest (default: zero arcs by parametric length, least-effort direction)\n"
           "                        random (seeded), or coordinated (smallest first, one direction per sheet\n"
           "                        of zero arcs: Sec. 6.2.1)\n"
           "  --seed S              seed of the random order (default 1)\n"
           "  --check C             every: check_embedding + check_tmesh after every operator; end (default): at\n"
           "                        the end; off\n"
           "  --stats S.json        write the table row as JSON (atomically)\n"
           "  --before B.vtu        write the complex before the collapse (atomically)\n"
           "  -o, --output OUT.vtu  write the collapsed complex (atomically; only when every zero is gone)\n"
           "  --dry-run             connectivity only: which collapses the quantization needs, no mesh updates\n"
           "  --trace               after every operator, print its kind, the tets and what it cost (stderr)\n"
           "  --relax, --no-relax   after the collapses, shorten arcs and shrink patches in the parametric metric\n"
           "                        by shifts (paper Sec. 6.2.2, collapse/relax.hpp; default off here)\n"
           "  --node-merge, --no-node-merge  arc collapses move a node by collapsing the arc's edge in the tet\n"
           "                        mesh where that keeps the embedding valid (no refinement), NODEARCPATCHSHIFT\n"
           "                        elsewhere (default on); off: NODEARCPATCHSHIFT everywhere (paper Alg. 2)\n"
           "  --patch-merge, --no-patch-merge  pillow-patch collapses first shrink the patch by edge collapses\n"
           "                        in the tet mesh where that keeps the embedding valid, then zip the rest\n"
           "                        (default on); off: the zipper across every face (paper Sec. 5.3)\n"
           "  --arc-merge, --no-arc-merge  with node merges, an arc collapse first merges the arc's inner\n"
           "                        vertices along it (fewer NODEARCPATCHSHIFT steps; default on)\n"
           "  --remesh              after the collapse, remesh the tet mesh keeping the embedding (paper App. A.3:\n"
           "                        relocation, 2-3/3-2 flips, edge collapses and splits on the worst tets) and\n"
           "                        print the min/avg dihedral angle, tets and time before and after\n"
           "  --remesh-target DEG   remesh until every tet's smallest dihedral angle is >= DEG (default 5)\n"
           "  -h, --help            print this help and exit\n"
           "\n"
           "Exit status: 0 every zero element collapsed and valid, 1 the collapse stopped (the element and the\n"
           "reason are printed) or a check failed, 2 usage error, 3 invalid input or unreadable file.\n";
}

void print_collapse_report(const CollapseReport& r, std::ostream& out) {
    const collapse::CollapseStats& st = r.st;
    out << "input          |V| " << r.verts << "  |T| " << r.tets << "  walls " << r.walls << "\n"
        << "complex before |B| " << r.before.blocks << "  |P| " << r.before.patches << "  |A| " << r.before.arcs << "  |N| "
        << r.before.nodes << "\n"
        << "zero           blocks " << r.zero.blocks << "  patches " << r.zero.patches << "  arcs " << r.zero.arcs << "\n"
        << "operations     arc collapses " << st.arc_collapses << "  patch collapses " << st.patch_collapses
        << "  block collapses " << st.block_collapses << "  patch bisections " << st.patch_bisections
        << "  block bisections " << st.block_bisections << (r.dry_run ? "  (dry run)" : "") << "\n"
        << "complex after  |B| " << r.after.blocks << "  |P| " << r.after.patches << "  |A| " << r.after.arcs << "  |N| "
        << r.after.nodes << "\n"
        << "refinement     edge splits " << st.shift.edge_splits << "  face splits " << st.shift.face_splits
        << "  tet splits " << st.shift.tet_splits << "  edge collapses " << st.shift.collapses << "\n"
        << "node merges    " << st.shift.node_merges << "  refused: curve " << st.shift.merge_refused[0] << "  not flat "
        << st.shift.merge_refused[1] << "  pinch " << st.shift.merge_refused[2] << "  sliver " << st.shift.merge_refused[3]
        << "  mesh " << st.shift.merge_refused[4] << "\n"
        << "patch merges   " << st.shift.patch_merges << "  arc merges " << st.shift.arc_merges
        << "  node merges at an inner point " << st.shift.merges_inside << "\n"
        << "tets after     " << r.tets_after << "\n"
        << "zero left      " << r.zero_left << "\n"
        << "checks run     " << st.checks_run << " (" << collapse::to_string(r.check)
        << (r.dry_run ? ": check_tmesh" : ": check_embedding + check_tmesh") << ")\n";
    if (st.relax.ran)
        out << "relax          arc shifts " << st.relax.arc_shifts << "  patch shifts " << st.relax.patch_shifts
            << "  length " << st.relax.length_before << " -> " << st.relax.length_after << "  area "
            << st.relax.area_before << " -> " << st.relax.area_after << "  rollbacks " << st.relax.rollbacks << "  "
            << st.relax.seconds << " s\n";
    if (!r.result.ok) out << "stopped        " << r.result.error << "\n";
}

std::string collapse_report_json(const CollapseReport& r, double read_s, double build_s, double quantize_s, double total_s) {
    std::ostringstream js;
    js << "{\n  \"input\": {\"file\": " << json_string(r.input) << ", \"vertices\": " << r.verts << ", \"tets\": " << r.tets
       << ", \"walls\": " << r.walls << "},\n"
       << "  \"complex_before\": " << counts_json(r.before) << ",\n"
       << collapse_json_members(r)
       << "  \"valid\": " << (r.result.ok ? "true" : "false") << ",\n"
       << "  \"dry_run\": " << (r.dry_run ? "true" : "false") << ",\n"
       << "  \"error\": " << json_string(r.result.error) << ",\n"
       << "  \"seconds\": {\"read\": " << read_s << ", \"build\": " << build_s << ", \"quantize\": " << quantize_s
       << ", \"collapse\": " << r.seconds_collapse << ", \"total\": " << total_s << "}\n}\n";
    return js.str();
}

int run_collapse_demo(std::uint32_t blocks, std::uint32_t tets, std::uint64_t seed, double zeros, bool check_every,
                      const std::string& prefix, std::ostream& out) {
    const double t_start = now();
    synth::TMeshOptions o;
    o.blocks = blocks;
    o.target_tets = tets;
    o.seed = seed;
    o.conforming = true;
    synth::GeneratedTMesh g = synth::generate_tmesh(o);
    io::HexRun run;
    run.model = std::move(g.model);
    Model& m = *run.model;
    synth::random_quantization(g.info, m.cx, seed, zeros);
    const double gen_s = now() - t_start;
    if (const auto qv = check_quantization(m.cx); !qv.empty())
        throw std::runtime_error(str("the generated quantization is invalid: ", qv.front().rule, ": ", qv.front().detail));
    collapse::CollapseOptions copt = io::pipeline_collapse_options();  // as in `mesh`: the demo maps too
    copt.check = check_every ? collapse::CheckMode::every : collapse::CheckMode::end;
    copt.seed = seed;
    const std::string before = prefix + "_before.vtu", after = prefix + "_after.vtu", hexes = prefix + "_hex.vtu";
    const CollapseReport rep = collapse_model(m, "generated", copt, false, before);
    out << "demo           a conforming T-mesh of " << blocks << " blocks (seed " << seed << ", zero steps " << zeros
        << "), collapsed with " << (check_every ? "check_embedding + check_tmesh after every operator" : "checks at the end")
        << ", then mapped and meshed\n";
    print_collapse_report(rep, out);
    bool valid = rep.result.ok;
    if (valid) {  // the rest of the pipeline on the collapsed complex
        // a small untangling budget and no refine-and-map-again rounds: around a collapse the untangler
        // leaves some blocks inverted whatever the budget, the rounds only make them worse and cost most of
        // the time (engine/DESIGN.md, "The pipeline on collapsed complexes"); the demo stays a few seconds
        igm::IgmOptions io;
        io.max_refinements = 0;
        io.max_rounds = 10;
        io.max_lbfgs = 300;
        io::mesh_model(run, {.igm = io, .optimize = io::kPipelineOptimizeMap, .smooth = io::kPipelineSmoothRounds});
        print_hex_report(run, out);
        valid = run.quality.inverted == 0 && run.conformity.ok() &&
                std::uint64_t{run.quality.hexes} == hex_count(m.cx);
    }
    out << "seconds        generate " << gen_s << "  collapse " << rep.seconds_collapse << "  igm " << run.seconds.igm
        << "  extract " << run.seconds.extract << "  total " << now() - t_start << "\n"
        << "wrote          " << before << "\n";
    if (rep.result.ok) {
        io::write_complex_vtu(after, m.mesh, m.cx, m.emb);
        io::write_hex_mesh(hexes, run.hexes);
        out << "wrote          " << after << "\n" << "wrote          " << hexes << "\n";
    }
    out << (!rep.result.ok ? "not collapsed" : valid ? "collapsed and meshed: valid" : "collapsed, hex mesh INVALID")
        << "\n";
    return valid ? exit_ok : exit_violation;
}

int run_collapse_command(std::span<const std::string_view> args, std::ostream& out) {
    const auto o = parse_collapse(args, out);
    if (!o) return exit_ok;
    const CollapseCmdOptions& opt = *o;
    double read_s = 0, build_s = 0;
    const double t_start = now();
    const std::unique_ptr<Model> md = read_model(opt.input, &read_s, &build_s);
    Model& m = *md;
    const double quantize_s = quantize_or_import(m, opt.quant);
    collapse::CollapseOptions copt = opt.c;
    if (opt.trace) copt.on_operator = operator_tracer(m.mesh);
    const CollapseReport rep = collapse_model(m, opt.input, copt, opt.dry_run, opt.before);
    std::optional<remesh::RemeshStats> rs;
    if (opt.remesh == io::RemeshWhen::always && rep.result.ok && !opt.dry_run) rs = remesh::remesh(m.mesh, m.emb, opt.rm);
    const double total_s = now() - t_start;
    out << "file           " << opt.input << "\n";
    print_collapse_report(rep, out);
    if (rs) print_remesh_report(*rs, out);
    out << "seconds        read " << read_s << "  build " << build_s << "  quantize " << quantize_s << "  collapse "
        << rep.seconds_collapse << (rs ? str("  remesh ", rs->seconds) : std::string()) << "  total " << total_s << "\n";
    const bool valid = rep.result.ok;
    if (!opt.output.empty() && valid && !opt.dry_run) {
        io::write_complex_vtu(opt.output, m.mesh, m.cx, m.emb);
        out << "wrote          " << opt.output << "\n";
    }
    if (!opt.stats.empty()) {
        std::string js = collapse_report_json(rep, read_s, build_s, quantize_s, total_s);
        if (rs) js.insert(2, remesh_json_member(*rs));  // after the opening "{" and newline
        io::write_file_atomically(opt.stats, js);
        out << "wrote          " << opt.stats << "\n";
    }
    out << (valid ? "collapsed" : "not collapsed") << "\n";
    return valid ? exit_ok : exit_violation;
}

}  // namespace hexc::cli
