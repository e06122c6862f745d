/// engine/quantize on the 13 shared MC3D samples: each gets a valid coarsest and a valid 10000-hex
/// quantization, and each reference quantization (the reference implementation's coarsest, .hexq)
/// imports, validates, and has exactly the zero counts its README lists. Our counts are printed beside.
#include <doctest/doctest.h>

#include <array>
#include <map>
#include <sstream>
#include <vector>
#include <string>

#include "cli/cli.hpp"
#include "cli/quantize_cmd.hpp"
#include "core/str.hpp"
#include "io/hexq.hpp"
#include "quantize/check_quantization.hpp"
#include "quantize/quantize.hpp"
#include "test_files.hpp"

using namespace hexc;
using namespace hexc::test_files;

namespace {

/// The reference's zero counts (blocks, patches, arcs) from shared/data/reference-quantizations/README.md;
/// models not listed have none.
const std::map<std::string, std::array<std::uint32_t, 3>>& reference_zeros() {
    static const std::map<std::string, std::array<std::uint32_t, 3>> z{
        {"s09c_bridge", {2, 8, 8}},
        {"s07c_notch", {0, 1, 2}},
        {"s15c_cylinder", {5, 20, 20}},
        {"n04c_transition_prism", {2, 8, 8}},
        {"s10c_cyl_cutsphere", {0, 2, 4}},
        {"2017_-_Hexahedral_Mesh_Generation_via_Constrained_Quadrilateralization_fandisk", {5, 21, 20}},
        {"2019_-_Symmetric_Moving_Frames_hex_brokenbullet", {0, 2, 4}},
        {"broken_bullet", {0, 2, 4}},
    };
    return z;
}

std::string counts(const ZeroCounts& z) { return str(z.blocks, "/", z.patches, "/", z.arcs, " (", z.hexes, " hexes)"); }

std::int64_t total(const Complex& cx) {
    std::int64_t s = 0;
    for (const auto l : cx.arc_length) s += l;
    return s;
}

}  // namespace

TEST_CASE("quantize/MC3D samples: ours valid (coarsest and 10000 hexes), the reference quantizations import, validate and match its README") {
    const fs::path root = data_root() / "mc3d-samples", refs = data_root() / "reference-quantizations";
    const std::vector<fs::path> files = files_under(root, ".hexex");
    if (files.empty()) {
        MESSAGE(str("no MC3D samples under ", root.string(), " (set HEXCOLLAPSE_DATA); skipping"));
        return;
    }
    CHECK(files.size() == 13);
    std::size_t imported = 0;
    for (const fs::path& f : files) {
        std::string name = f.stem().string();
        name = name.substr(0, name.size() - 3);  // drop "_MC"
        CAPTURE(name);
        const auto md = cli::read_model(f.string());
        Complex& cx = md->cx;

        const QuantizeStats st = quantize(cx, {});
        CHECK(first_violation(check_quantization(cx)) == "");
        const ZeroCounts ours = zero_counts(cx);
        const std::int64_t ours_total = total(cx);

        const QuantizeStats h = quantize(cx, {.mode = QuantizeOptions::Mode::hexes, .hexes = 10000});
        CHECK(first_violation(check_quantization(cx)) == "");
        CHECK(h.zeros.hexes > 5000);
        CHECK(h.zeros.hexes < 20000);

        std::string line = str(name, ": ours coarsest ", counts(ours), " in ", st.rounds, " ILPs / ", st.cuts, " cuts; 10000-target ",
                               h.zeros.hexes, " hexes");
        const fs::path q = refs / (name + ".hexq");
        if (fs::exists(q)) {
            io::read_hexq(q, md->mesh, md->emb, cx);
            CHECK(first_violation(check_quantization(cx)) == "");
            const ZeroCounts ref = zero_counts(cx);
            const auto it = reference_zeros().find(name);
            const std::array<std::uint32_t, 3> want = it == reference_zeros().end() ? std::array<std::uint32_t, 3>{0, 0, 0} : it->second;
            CHECK(std::array<std::uint32_t, 3>{ref.blocks, ref.patches, ref.arcs} == want);
            // ours minimizes the total arc length over valid quantizations, and the reference's is valid
            CHECK(ours_total <= total(cx));
            line += str("; reference ", counts(ref));
            ++imported;
        }
        MESSAGE(line);
    }
    if (fs::is_directory(refs)) CHECK(imported == 13);
}

TEST_CASE("quantize/cli: hexcollapse quantize on a sample, and an invalid import is rejected naming the patch") {
    const fs::path cube = data_root() / "mc3d-samples" / "hex-me" / "s01c_cube_MC.hexex";
    const fs::path ref = data_root() / "reference-quantizations" / "s01c_cube.hexq";
    if (!fs::exists(cube) || !fs::exists(ref)) {
        MESSAGE("no s01c_cube sample or reference quantization (set HEXCOLLAPSE_DATA); skipping");
        return;
    }
    TempDir d;
    const fs::path out = d.path / "q.hexq", stats = d.path / "s.json";
    std::ostringstream o, e;
    const std::vector<std::string> args{"quantize", cube.string(), "--coarsest", "-o", out.string(), "--stats", stats.string()};
    std::vector<std::string_view> av(args.begin(), args.end());
    CHECK(cli::run_cli(av, o, e) == cli::exit_ok);
    CHECK(o.str().find("zero elements  blocks 0  patches 0  arcs 0") != std::string::npos);
    CHECK(o.str().find("check          valid") != std::string::npos);
    const io::HexqFile written = io::parse_hexq(slurp(out)), theirs = io::parse_hexq(slurp(ref));
    CHECK(written.arcs.size() == theirs.arcs.size());  // a cube: one hex, every arc 1, like the reference's
    for (const auto& r : written.arcs) CHECK(r.length == 1);
    CHECK(slurp(stats).find("\"hexes\": 1,") != std::string::npos);

    // one arc raised to 5: its patches' opposite sides no longer agree
    std::string text = slurp(ref);
    const std::size_t third = text.find('\n', text.find('\n') + 1) + 1;  // the first record
    text.replace(third, 1, "5");
    const fs::path bad = d.file("bad.hexq", text);
    std::ostringstream o2, e2;
    const std::vector<std::string> args2{"quantize", cube.string(), "--import", bad.string(), "-o", (d.path / "no.hexq").string()};
    std::vector<std::string_view> av2(args2.begin(), args2.end());
    CHECK(cli::run_cli(av2, o2, e2) == cli::exit_violation);
    CHECK(o2.str().find("check          quant.patch: patch ") != std::string::npos);
    CHECK(o2.str().find("invalid") != std::string::npos);
    CHECK_FALSE(fs::exists(d.path / "no.hexq"));  // nothing written for an invalid quantization

    std::ostringstream o3, e3;
    const std::vector<std::string> args3{"quantize", cube.string()};
    std::vector<std::string_view> av3(args3.begin(), args3.end());
    CHECK(cli::run_cli(av3, o3, e3) == cli::exit_usage);
    CHECK(e3.str().find("give one of --coarsest, --hexes N, --import Q.hexq") != std::string::npos);
}
