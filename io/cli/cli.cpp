#include "cli/cli.hpp"

#include <charconv>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>

#include "cli/args.hpp"
#include "cli/collapse_cmd.hpp"
#include "cli/demo.hpp"
#include "cli/mesh_cmd.hpp"
#include "cli/model_cmds.hpp"
#include "cli/quantize_cmd.hpp"
#include "cli/refine_cmd.hpp"
#include "core/str.hpp"

namespace hexc::cli {

namespace {

constexpr std::string_view program = "hexcollapse";

constexpr std::string_view main_usage =
    "hexcollapse: collapsing embedded cell complexes (Brueckler & Campen 2023) on a flat-array tet mesh.\n"
    "\n"
    "Usage: hexcollapse <command> [options]\n"
    "       hexcollapse <command> --help\n"
    "\n"
    "Commands:\n"
    "  demo          the whole pipeline on a generated model with zeros (--stress: the mesh-operation stress)\n"
    "  refine        uniform 1:8 refinement of a .hexex model, K times (exact charts, walls, features)\n"
    "  quantize      integer arc lengths for a .hexex model: coarsest, or near N hexes; or validate a .hexq\n"
    "  collapse      collapse the zero elements of a quantized .hexex model, the embedding kept valid\n"
    "  mesh          hex mesh of a .hexex model: quantize, collapse zeros, map, extract (.mesh, .vtu, .ovm)\n"
    "  help [CMD]    print this help, or the help of CMD\n"
    "\n"
    "Options:\n"
    "  -h, --help    print this help and exit\n"
    "  --version     print the version and exit\n"
    "\n"
    "Exit status: 0 success, 1 a checker found a violation, 2 usage error, 3 invalid input or runtime error.\n";

/// The demo's help; defaults are read from DemoOptions{} so the text cannot drift from the code.
std::string demo_usage() {
    const DemoOptions d;
    return str(
        "Usage: hexcollapse demo [options]\n"
        "       hexcollapse demo --stress [options]\n"
        "\n"
        "By default: generate a conforming T-mesh (a grid of blocks cut by global planes, tetrahedralized by\n"
        "TetGen with the complex embedded) under a random valid quantization with zero elements, collapse\n"
        "every zero element with check_embedding and check_tmesh after every operator, map the collapsed\n"
        "complex blockwise onto its integer grid and extract the hex mesh; write the complex before and after\n"
        "and the hex mesh as .vtu (demo_before.vtu, demo_after.vtu, demo_hex.vtu, or -o PREFIX), and print\n"
        "the row of the paper's tables and the hex row (defaults: 27 blocks, ~4000 tets, zero steps 0.3;\n"
        "--blocks, --tets, --seed, --zeros, --check every|end).\n"
        "\n"
        "With --stress: generate a T-mesh with its embedded complex (or tetrahedralize a plain shape) with\n"
        "TetGen, then in each round split pseudo-random tets, faces and edges and remove every inserted vertex\n"
        "again (newest first) under the embedding's veto, checking the topology and the embedding as asked.\n"
        "Prints the counts, the operations applied and refused, the volume and the check result.\n"
        "\n"
        "Options:\n"
        "  --stress                the refine/de-refine stress instead of the collapse demo\n"
        "  --zeros P               collapse demo: probability of a zero step per axis, 0..1 (default ", d.zeros, ")\n"
        "  --shape tmesh|box|ball  a generated T-mesh with its complex, or a plain shape (default ",
        to_string(d.shape), ")\n"
        "  --blocks N              tmesh: blocks of the T-mesh, 1..100000 (default ", d.blocks, ")\n"
        "  --tets N                target tet count, 1..10000000 (default ", d.tets, ")\n"
        "  --rounds R              refine/de-refine rounds, 0..1000000 (default ", d.rounds, ")\n"
        "  --splits K              insertions of each kind per round, 1..10000000 (default ", d.splits, ")\n"
        "  --seed S                seed of every pseudo-random choice, 0..2^64-1 (default ", d.seed, ")\n"
        "  --check every|end|off   run the checkers after every operation, at the end only, or never\n"
        "                          (default ", to_string(d.check), ")\n"
        "  --derefine remove_vertex|inverse\n"
        "                          remove a vertex with the engine's remove_vertex (first allowed edge), or\n"
        "                          collapse it onto the vertex its split started from, the exact inverse\n"
        "                          (default ", to_string(d.derefine), ")\n"
        "  -o, --output OUT        stress: write the final mesh as OUT (.vtu); collapse demo: OUT_before.vtu,\n"
        "                          OUT_after.vtu and OUT_hex.vtu (atomically)\n"
        "  -h, --help              print this help and exit\n"
        "\n"
        "Exit status: 0 valid, 1 a checker found a violation, 2 usage error, 3 runtime error.\n");
}

DemoShape parse_shape(const ArgReader& r, std::string_view text) {
    if (text == "tmesh") return DemoShape::tmesh;
    if (text == "box") return DemoShape::box;
    if (text == "ball") return DemoShape::ball;
    r.fail(str("invalid value '", text, "' for --shape: expected tmesh, box or ball"));
}

Derefine parse_derefine(const ArgReader& r, std::string_view text) {
    if (text == "remove_vertex") return Derefine::remove_vertex;
    if (text == "inverse") return Derefine::inverse;
    r.fail(str("invalid value '", text, "' for --derefine: expected remove_vertex or inverse"));
}

CheckMode parse_check(const ArgReader& r, std::string_view text) {
    if (text == "every") return CheckMode::every;
    if (text == "end") return CheckMode::end;
    if (text == "off") return CheckMode::off;
    r.fail(str("invalid value '", text, "' for --check: expected every, end or off"));
}

/// The demo's options, or nullopt when --help was asked (and printed).
std::optional<DemoOptions> parse_demo(std::span<const std::string_view> args, std::ostream& out) {
    DemoOptions opt;
    ArgReader r(args, "demo");
    while (!r.done()) {
        const std::string_view name = r.next_option();
        if (name == "-h" || name == "--help") {
            r.no_value(name);
            out << demo_usage();
            return std::nullopt;
        }
        if (name == "--stress") {
            r.no_value(name);
            opt.stress = true;
        } else if (name == "--zeros") {
            const std::string_view v = r.value(name);
            double z = -1;
            const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), z);
            if (ec != std::errc{} || end != v.data() + v.size() || !(z >= 0 && z <= 1))
                r.fail(str("invalid value '", v, "' for --zeros: expected a number in [0, 1]"));
            opt.zeros = z;
        } else if (name == "--shape") {
            opt.shape = parse_shape(r, r.value(name));
        } else if (name == "--blocks") {
            opt.blocks = parse_int<std::uint32_t>(r, name, r.value(name), 1, 100'000);
            opt.blocks_given = true;
        } else if (name == "--tets") {
            opt.tets = parse_int<std::uint32_t>(r, name, r.value(name), 1, 10'000'000);
            opt.tets_given = true;
        } else if (name == "--rounds") {
            opt.rounds = parse_int<std::uint32_t>(r, name, r.value(name), 0, 1'000'000);
        } else if (name == "--splits") {
            opt.splits = parse_int<std::uint32_t>(r, name, r.value(name), 1, 10'000'000);
        } else if (name == "--seed") {
            opt.seed = parse_int<std::uint64_t>(r, name, r.value(name), 0, UINT64_MAX);
        } else if (name == "--check") {
            opt.check = parse_check(r, r.value(name));
        } else if (name == "--derefine") {
            opt.derefine = parse_derefine(r, r.value(name));
        } else if (name == "-o" || name == "--output") {
            opt.output = std::string(r.value(name));
            if (opt.output.empty()) r.fail(str("option '", name, "' needs a file name"));
        } else {
            r.fail(str("unknown option '", name, "'"));
        }
    }
    return opt;
}

int run_demo_command(std::span<const std::string_view> args, std::ostream& out) {
    const std::optional<DemoOptions> opt = parse_demo(args, out);
    if (!opt) return exit_ok;
    if (!opt->stress) {
        if (opt->check == CheckMode::off) throw UsageError("the collapse demo checks always: --check every or end", "demo");
        return run_collapse_demo(opt->blocks_given ? opt->blocks : 27, opt->tets_given ? opt->tets : 4000, opt->seed,
                                 opt->zeros, opt->check == CheckMode::every, opt->output.empty() ? "demo" : opt->output,
                                 out);
    }
    const DemoStats s = run_demo(*opt);
    print_demo_summary(*opt, s, out);
    return s.valid ? exit_ok : exit_violation;
}

/// `help [CMD]`.
int run_help(std::span<const std::string_view> args, std::ostream& out) {
    if (args.empty()) {
        out << main_usage;
        return exit_ok;
    }
    if (args.size() > 1) throw UsageError(str("help takes at most one command, got ", args.size()), "");
    if (args[0] == "demo") {
        out << demo_usage();
        return exit_ok;
    }
    if (args[0] == "generate") {
        out << generate_usage();
        return exit_ok;
    }
    if (args[0] == "info") {
        out << info_usage();
        return exit_ok;
    }
    if (args[0] == "refine") {
        out << refine_usage();
        return exit_ok;
    }
    if (args[0] == "quantize") {
        out << quantize_usage();
        return exit_ok;
    }
    if (args[0] == "mesh") {
        out << mesh_usage();
        return exit_ok;
    }
    if (args[0] == "collapse") {
        out << collapse_usage();
        return exit_ok;
    }
    throw UsageError(str("unknown command '", args[0], "'"), "");
}

int dispatch(std::span<const std::string_view> args, std::ostream& out) {
    if (args.empty()) throw UsageError("no command given", "");
    const std::string_view cmd = args[0];
    const auto rest = args.subspan(1);
    if (cmd == "-h" || cmd == "--help") {
        out << main_usage;
        return exit_ok;
    }
    if (cmd == "--version") {
        out << program << " " << HEXC_VERSION << "\n";
        return exit_ok;
    }
    if (cmd == "help") return run_help(rest, out);
    if (cmd == "demo") return run_demo_command(rest, out);
    if (cmd == "generate") return run_generate_command(rest, out);
    if (cmd == "info") return run_info_command(rest, out);
    if (cmd == "refine") return run_refine_command(rest, out);
    if (cmd == "quantize") return run_quantize_command(rest, out);
    if (cmd == "mesh") return run_mesh_command(rest, out);
    if (cmd == "collapse") return run_collapse_command(rest, out);
    if (cmd.starts_with("-")) throw UsageError(str("unknown option '", cmd, "'"), "");
    throw UsageError(str("unknown command '", cmd, "'"), "");
}

}  // namespace

int run_cli(std::span<const std::string_view> args, std::ostream& out, std::ostream& err) {
    try {
        return dispatch(args, out);
    } catch (const UsageError& e) {
        const std::string prefix = e.command.empty() ? std::string(program) : str(program, " ", e.command);
        err << prefix << ": " << e.what() << "\n"
            << "Try '" << prefix << " --help' for more information.\n";
        return exit_usage;
    } catch (const std::exception& e) {
        err << program << ": error: " << e.what() << "\n";
        return exit_runtime;
    }
}

}  // namespace hexc::cli
