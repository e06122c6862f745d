#include "cli/refine_cmd.hpp"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>

#include "cli/args.hpp"
#include "cli/cli.hpp"
#include "io/hexex.hpp"
#include "io/refine.hpp"

namespace hexc::cli {

namespace {

struct RefineOptions {
    std::string input, output;
    std::uint32_t levels = 1;
    bool exact = true;
};

constexpr std::uint32_t max_levels = 10;

std::optional<RefineOptions> parse_refine(std::span<const std::string_view> args, std::ostream& out) {
    RefineOptions opt;
    ArgReader r(args, "refine");
    while (!r.done()) {
        const std::string_view name = r.next_option_or_positional();
        if (name == "-h" || name == "--help") {
            r.no_value(name);
            out << refine_usage();
            return std::nullopt;
        }
        if (name == "--levels" || name == "-k") {
            opt.levels = parse_int<std::uint32_t>(r, name, r.value(name), 0, max_levels);
        } else if (name == "--no-exact") {
            r.no_value(name);
            opt.exact = false;
        } else if (name == "-o" || name == "--output") {
            opt.output = std::string(r.value(name));
            if (opt.output.empty()) r.fail(str("option '", name, "' needs a file name"));
        } else if (!name.starts_with("-")) {
            if (!opt.input.empty()) r.fail(str("unexpected argument '", name, "' (one input file)"));
            opt.input = std::string(name);
        } else {
            r.fail(str("unknown option '", name, "'"));
        }
    }
    if (opt.input.empty()) r.fail("an input file is required: hexcollapse refine MODEL.hexex --levels K -o OUT.hexex");
    if (opt.output.empty()) r.fail("an output file is required: -o OUT.hexex");
    return opt;
}

/// Fails early, before minutes of refinement, when the output cannot be created: its directory is missing
/// or not writable, or it names a directory. (write_hexex decides in the end; this is only a pre-check.)
void check_output(const std::string& output) {
    namespace fs = std::filesystem;
    fs::path dir = fs::path(output).parent_path();
    if (dir.empty()) dir = ".";
    std::error_code ec;
    if (fs::is_directory(output, ec)) throw std::runtime_error(str("cannot write ", output, ": it is a directory"));
    if (!fs::is_directory(dir, ec))
        throw std::runtime_error(str("cannot write ", output, ": directory ", dir.string(), " does not exist"));
    if (::access(dir.c_str(), W_OK) != 0)
        throw std::runtime_error(
            str("cannot write ", output, ": directory ", dir.string(), " is not writable: ", std::strerror(errno)));
}

/// This process's peak resident set (VmHWM) in MiB; 0 when /proc is unavailable.
double peak_rss_mib() {
    std::ifstream f("/proc/self/status");
    for (std::string line; std::getline(f, line);)
        if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
    return 0;
}

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int run_refine(const RefineOptions& opt, std::ostream& out) {
    check_output(opt.output);
    auto t0 = std::chrono::steady_clock::now();
    io::HexexModel m = io::read_hexex(opt.input, {.keep_exact = opt.exact});
    out << "read           " << opt.input << ": " << m.mesh.n_tets() << " tets, " << m.mesh.n_verts() << " vertices, "
        << m.walls.size() << " walls, features V/E/F " << m.feature_verts.size() << "/" << m.feature_edges.size() << "/"
        << m.feature_faces.size() << ", " << m.n_rational_tokens << " rational parameters ("
        << (opt.exact ? "kept exactly" : "rounded: --no-exact") << ") in " << since(t0) << " s\n";
    const std::uint64_t target = io::refined_tet_count(m.mesh.n_tets(), opt.levels);
    if (target > io::max_tets())
        throw std::runtime_error(str("refining ", m.mesh.n_tets(), " tets ", opt.levels, " times gives ",
                                     target == UINT64_MAX ? std::string("more than 2^64") : std::to_string(target),
                                     " tets, more than the 32-bit half-face ids allow (", io::max_tets(),
                                     "); use fewer --levels"));
    std::vector<io::RefineLevel> levels;
    m = io::refine(std::move(m), opt.levels, &levels);
    for (std::size_t l = 0; l < levels.size(); ++l) {
        const io::RefineLevel& s = levels[l];
        out << "level " << l + 1 << "        " << s.tets << " tets, " << s.verts << " vertices, " << s.rational_tokens
            << " parameters no double, diagonal fallbacks " << s.diagonal_fallbacks << ", uvw flat after rounding "
            << s.uvw_rounding_flat << ", " << s.seconds << " s (cpu " << s.cpu_seconds << " s)\n";
    }
    t0 = std::chrono::steady_clock::now();
    io::write_hexex(opt.output, m);
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(opt.output, ec);
    out << "wrote          " << opt.output << ": " << m.mesh.n_tets() << " tets, " << m.walls.size() << " walls, "
        << (ec ? 0 : bytes) << " bytes in " << since(t0) << " s\n"
        << "peak memory    " << peak_rss_mib() << " MiB (VmHWM)\n";
    return exit_ok;
}

}  // namespace

std::string refine_usage() {
    return str(
        "Usage: hexcollapse refine MODEL.hexex --levels K -o OUT.hexex [--no-exact]\n"
        "\n"
        "Refine every tet of a tet mesh with charts (.hexex: MC3D samples with walls, or plain) uniformly 1:8,\n"
        "K times: new vertices at the edge midpoints, four corner tets and the inner octahedron split into four\n"
        "along its shortest diagonal. Parameters at the midpoints are exact (the average of the corners' exact\n"
        "values in each tet's own chart); walls become their 4 sub-triangles, feature edges their 2 halves,\n"
        "feature faces their 4 sub-faces; feature vertices stay. Every child is checked positive in XYZ and,\n"
        "exactly, in UVW. Tets grow 8^K-fold; memory is ~1.5 kB per output tet with exact parameters.\n"
        "\n"
        "Options:\n"
        "  -k, --levels K      levels of 1:8 refinement, 0..",
        max_levels,
        " (default 1; 0 rewrites the model as hexcollapse\n"
        "                      writes it)\n"
        "  -o, --output OUT    the .hexex to write (atomically: OUT is complete or untouched)\n"
        "  --no-exact          doubles only (~4x less memory): midpoints rounded, parameters written as decimals\n"
        "  -h, --help          print this help and exit\n"
        "\n"
        "Exit status: 0 success, 2 usage error, 3 the input is unreadable or invalid, the result would exceed the\n"
        "32-bit ids, or the output cannot be written.\n");
}

int run_refine_command(std::span<const std::string_view> args, std::ostream& out) {
    const auto opt = parse_refine(args, out);
    return opt ? run_refine(*opt, out) : exit_ok;
}

}  // namespace hexc::cli
