#include "cli/cli.hpp"

#include <charconv>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>

#include "cli/demo.hpp"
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
    "  demo          refine/de-refine stress of the local mesh operations on a TetGen mesh\n"
    "  help [CMD]    print this help, or the help of CMD\n"
    "\n"
    "Options:\n"
    "  -h, --help    print this help and exit\n"
    "  --version     print the version and exit\n"
    "\n"
    "Exit status: 0 success, 1 check_topology found a violation, 2 usage error, 3 runtime error.\n";

/// The demo's help; defaults are read from DemoOptions{} so the text cannot drift from the code.
std::string demo_usage() {
    const DemoOptions d;
    return str(
        "Usage: hexcollapse demo [options]\n"
        "\n"
        "Tetrahedralize a built-in shape with TetGen, then in each round split pseudo-random tets, faces and\n"
        "edges and remove every inserted vertex again (newest first), checking the topology as asked. Prints\n"
        "the counts, the operations applied and refused, the volume and the check result.\n"
        "\n"
        "Options:\n"
        "  --shape box|ball        shape to mesh (default ", synth::to_string(d.shape), ")\n"
        "  --tets N                target tet count, 1..10000000 (default ", d.tets, ")\n"
        "  --rounds R              refine/de-refine rounds, 0..1000000 (default ", d.rounds, ")\n"
        "  --splits K              insertions of each kind per round, 1..10000000 (default ", d.splits, ")\n"
        "  --seed S                seed of every pseudo-random choice, 0..2^64-1 (default ", d.seed, ")\n"
        "  --check every|end|off   check_topology after every operation, at the end only, or never\n"
        "                          (default ", to_string(d.check), ")\n"
        "  --derefine remove_vertex|inverse\n"
        "                          remove a vertex with the engine's remove_vertex (first allowed edge), or\n"
        "                          collapse it onto the vertex its split started from, the exact inverse\n"
        "                          (default ", to_string(d.derefine), ")\n"
        "  -o, --output OUT.vtu    write the final mesh as VTK XML for ParaView (atomically)\n"
        "  -h, --help              print this help and exit\n"
        "\n"
        "Exit status: 0 valid, 1 check_topology found a violation, 2 usage error, 3 runtime error.\n");
}

/// A command-line mistake: reported with a hint to the relevant --help, exit code 2.
struct UsageError : std::runtime_error {
    UsageError(std::string msg, std::string cmd) : std::runtime_error(std::move(msg)), command(std::move(cmd)) {}
    std::string command;  ///< "" for the top level, else the subcommand whose --help to suggest
};

/// Walks the arguments of one command: "--name value", "--name=value" and "-o value".
class ArgReader {
public:
    ArgReader(std::span<const std::string_view> args, std::string_view command) : args_(args), command_(command) {}

    [[nodiscard]] bool done() const { return i_ >= args_.size(); }

    /// The next option's name; its "=value" part, if any, is kept for value().
    /// Throws UsageError for an argument that is not an option.
    std::string_view next_option() {
        std::string_view a = args_[i_++];
        inline_value_.reset();
        if (a.size() < 2 || a[0] != '-') fail(str("unexpected argument '", a, "'"));
        if (a.starts_with("--")) {
            if (const auto eq = a.find('='); eq != std::string_view::npos) {
                inline_value_ = a.substr(eq + 1);
                a = a.substr(0, eq);
            }
        }
        return a;
    }

    /// The value of option `name`. Throws UsageError when there is none.
    std::string_view value(std::string_view name) {
        if (inline_value_) return *inline_value_;
        if (done()) fail(str("option '", name, "' needs a value"));
        return args_[i_++];
    }

    /// Throws UsageError for an option that takes no value but was given one ("--help=x").
    void no_value(std::string_view name) const {
        if (inline_value_) fail(str("option '", name, "' takes no value"));
    }

    [[noreturn]] void fail(const std::string& msg) const { throw UsageError(msg, std::string(command_)); }

private:
    std::span<const std::string_view> args_;
    std::string_view command_;
    std::size_t i_ = 0;
    std::optional<std::string_view> inline_value_;
};

/// `text` as an integer in [lo, hi], the whole text and nothing else (no sign, no spaces, no suffix).
template <class T>
T parse_int(const ArgReader& r, std::string_view name, std::string_view text, T lo, T hi) {
    T x{};
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
    if (ec != std::errc{} || end != text.data() + text.size() || x < lo || x > hi)
        r.fail(str("invalid value '", text, "' for ", name, ": expected an integer in [", lo, ", ", hi, "]"));
    return x;
}

synth::Shape parse_shape(const ArgReader& r, std::string_view text) {
    if (text == "box") return synth::Shape::box;
    if (text == "ball") return synth::Shape::ball;
    r.fail(str("invalid value '", text, "' for --shape: expected box or ball"));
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
        if (name == "--shape") {
            opt.shape = parse_shape(r, r.value(name));
        } else if (name == "--tets") {
            opt.tets = parse_int<std::uint32_t>(r, name, r.value(name), 1, 10'000'000);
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
