#include "cli/model_cmds.hpp"

#include <algorithm>
#include <filesystem>
#include <optional>
#include <set>

#include "build/build_complex.hpp"
#include "check/check_embedding.hpp"
#include "check/check_tmesh.hpp"
#include "check/check_topology.hpp"
#include "cli/args.hpp"
#include "cli/cli.hpp"
#include "io/build_model.hpp"
#include "io/hexex.hpp"
#include "io/hexq.hpp"
#include "io/vtu_complex.hpp"
#include "param/charts.hpp"
#include "param/singular.hpp"
#include "synth/ring.hpp"
#include "synth/tmesh_gen.hpp"

namespace hexc::cli {

namespace {

struct GenerateOptions {
    synth::TMeshOptions gen;
    bool ring = false;  ///< --shape ring: synth::ring_model instead of the T-mesh generator
    synth::RingOptions ring_opt;
    double zeros = 0.3;  ///< probability of a zero increment in the quantization
    std::string output;
};

synth::Domain parse_domain(const ArgReader& r, std::string_view text) {
    for (const auto d : {synth::Domain::box, synth::Domain::L, synth::Domain::U, synth::Domain::frame})
        if (text == synth::to_string(d)) return d;
    r.fail(str("invalid value '", text, "' for --domain: expected box, L, U or frame"));
}

double parse_probability(const ArgReader& r, std::string_view name, std::string_view text) {
    double x = -1;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
    if (ec != std::errc{} || end != text.data() + text.size() || !(x >= 0 && x <= 1))
        r.fail(str("invalid value '", text, "' for ", name, ": expected a number in [0, 1]"));
    return x;
}

std::optional<GenerateOptions> parse_generate(std::span<const std::string_view> args, std::ostream& out) {
    GenerateOptions opt;
    ArgReader r(args, "generate");
    while (!r.done()) {
        const std::string_view name = r.next_option();
        if (name == "-h" || name == "--help") {
            r.no_value(name);
            out << generate_usage();
            return std::nullopt;
        }
        if (name == "--blocks") {
            opt.gen.blocks = parse_int<std::uint32_t>(r, name, r.value(name), 1, 100'000);
        } else if (name == "--tets") {
            opt.gen.target_tets = parse_int<std::uint32_t>(r, name, r.value(name), 100, 10'000'000);
        } else if (name == "--seed") {
            opt.gen.seed = parse_int<std::uint64_t>(r, name, r.value(name), 0, UINT64_MAX);
        } else if (name == "--domain") {
            opt.gen.domain = parse_domain(r, r.value(name));
        } else if (name == "--features") {
            r.no_value(name);
            opt.gen.features = true;
        } else if (name == "--conforming") {
            r.no_value(name);
            opt.gen.conforming = true;
        } else if (name == "--singular") {
            r.no_value(name);
            opt.gen.singular = true;
        } else if (name == "--shape") {
            const std::string_view v = r.value(name);
            if (v != "tmesh" && v != "ring") r.fail(str("invalid value '", v, "' for --shape: expected tmesh or ring"));
            opt.ring = v == "ring";
        } else if (name == "--sectors") {
            opt.ring_opt.sectors = parse_int<std::uint32_t>(r, name, r.value(name), 6, 10'000);
        } else if (name == "--self-adjacent") {
            r.no_value(name);
            opt.ring_opt.self_adjacent = true;
        } else if (name == "--twist") {
            opt.ring_opt.twist = parse_int<std::uint32_t>(r, name, r.value(name), 0, 3);
        } else if (name == "--cross-walls") {
            r.no_value(name);
            opt.ring_opt.cross_walls = true;
        } else if (name == "--shell") {
            r.no_value(name);
            opt.ring_opt.shell = true;
            opt.ring_opt.layers = std::max(opt.ring_opt.layers, 6u);
        } else if (name == "--zeros") {
            opt.zeros = parse_probability(r, name, r.value(name));
        } else if (name == "-o" || name == "--output") {
            opt.output = std::string(r.value(name));
            if (opt.output.empty()) r.fail(str("option '", name, "' needs a file name"));
        } else {
            r.fail(str("unknown option '", name, "'"));
        }
    }
    if (opt.output.empty()) r.fail("an output file is required: -o MODEL.hexex");
    return opt;
}

/// The model as a .hexex file's content: the walls are every patch face, once, by its side-0 half-face
/// (the inside one on the boundary), in half-face order.
io::HexexModel to_hexex(const Model& md) {
    io::HexexModel hm;
    hm.mesh = md.mesh;
    hm.mesh.listener = nullptr;
    hm.has_walls = true;
    for (std::uint32_t h = 0; h < 4 * md.mesh.tet_capacity(); ++h) {
        const HalfPatch hp = md.emb.halfpatch_of(HalfFace{h});
        if (!md.mesh.alive(tet_of(HalfFace{h})) || !hp.valid() || hp.side() != 0) continue;
        hm.walls.push_back(md.mesh.hf_verts(HalfFace{h}));
        hm.wall_hf.push_back(HalfFace{h});
        hm.wall_dist.push_back(0.0f);
    }
    hm.has_features = true;
    hm.feature_verts = md.feature_verts;
    hm.feature_edges = md.feature_edges;
    hm.feature_faces = md.feature_faces;
    return hm;
}

void print_mesh_counts(std::ostream& out, const TetMesh& m) {
    out << "tets           " << m.n_tets() << " (vertices " << m.n_verts() << ")\n";
}

void print_complex_counts(std::ostream& out, const Complex& cx, const ComplexSummary& s) {
    out << "complex        |B| " << cx.n_blocks() << "  |P| " << cx.n_patches() << "  |A| " << cx.n_arcs()
        << "  |N| " << cx.n_nodes() << "\n"
        << "T-junctions    nodes " << s.t_nodes << " (" << s.t_nodes_edge << " inside block edges), arcs "
        << s.t_arcs << "\n";
    if (s.quantized)
        out << "zero elements  arcs " << s.zero_arcs << "  patches " << s.zero_patches << "  blocks " << s.zero_blocks
            << "\n";
}

void print_counts(std::ostream& out, const Model& md, const ComplexSummary& s) {
    print_mesh_counts(out, md.mesh);
    print_complex_counts(out, md.cx, s);
}

/// The seamless map's own counts (engine/param), printed before the complex is built, so they are there
/// even when the build refuses the input.
void print_param_counts(std::ostream& out, const io::HexexModel& hm) {
    std::vector<Vec3Q> from_doubles;
    if (!hm.has_exact()) from_doubles = exact_charts(hm.mesh);
    const std::span<const Vec3Q> exact = hm.has_exact() ? std::span<const Vec3Q>(hm.exact_uvw) : from_doubles;
    const FaceTransitions tr = face_transitions(hm.mesh, exact);
    const SingularEdges s = find_singular_edges(hm.mesh, exact, tr);
    out << "features       vertices " << hm.feature_verts.size() << "  edges " << hm.feature_edges.size() << "  faces "
        << hm.feature_faces.size() << "\n"
        << "transitions    " << tr.n_faces() << " faces (non-identity)\n"
        << "singular edges interior " << s.interior << " (valence 3: " << s.valence3 << ", valence 5: " << s.valence5
        << ", other: " << s.interior - s.valence3 - s.valence5 << "), boundary 90° " << s.boundary_90 << ", 270° "
        << s.boundary_270 << (s.boundary_other ? str(", other ", s.boundary_other) : std::string()) << "\n";
}

std::string with_extension(const std::string& path, const char* ext) {
    return std::filesystem::path(path).replace_extension(ext).string();
}

/// --shape ring: the annulus with one toroidal (or self-adjacent) block, walls only, no quantization.
int run_generate_ring(const GenerateOptions& opt, std::ostream& out) {
    synth::RingModel r = synth::ring_model(opt.ring_opt);
    io::HexexModel hm;
    hm.mesh = std::move(r.mesh);
    hm.has_walls = true;
    for (const HalfFace h : r.walls) {
        hm.walls.push_back(hm.mesh.hf_verts(h));
        hm.wall_hf.push_back(h);
        hm.wall_dist.push_back(0.0f);
    }
    hm.has_features = true;
    io::write_hexex(opt.output, hm);
    out << "generated      " << opt.output << "\n"
        << "shape          ring, " << opt.ring_opt.sectors << " sectors x " << opt.ring_opt.radial << " radial x "
        << opt.ring_opt.layers << " layers"
        << (opt.ring_opt.twist ? str(", twisted by ", opt.ring_opt.twist, " quarter turns") : std::string())
        << (opt.ring_opt.cross_walls ? ", cross walls" : "") << (opt.ring_opt.shell ? ", wrapped round a tube (shell)" : "")
        << (opt.ring_opt.self_adjacent ? ", one wall across it (self-adjacent block)" : "") << "\n";
    print_mesh_counts(out, hm.mesh);
    out << "walls          " << hm.walls.size() << "\n";
    return exit_ok;
}

int run_generate(const GenerateOptions& opt, std::ostream& out) {
    if (opt.ring) return run_generate_ring(opt, out);
    synth::GeneratedTMesh g = synth::generate_tmesh(opt.gen);
    Model& md = *g.model;
    synth::random_quantization(g.info, md.cx, opt.gen.seed, opt.zeros);
    const std::string hexq = with_extension(opt.output, ".hexq");
    io::write_hexex(opt.output, to_hexex(md));
    io::write_hexq(hexq, md.mesh, md.emb, md.cx);
    out << "generated      " << opt.output << " and " << hexq << "\n"
        << "domain         " << synth::to_string(opt.gen.domain) << ", seed " << opt.gen.seed
        << (opt.gen.features ? ", features" : "") << (opt.gen.singular ? ", singular arcs (not stored in .hexex)" : "")
        << "\n";
    print_counts(out, md, summarize(md.cx));
    return exit_ok;
}

struct InfoOptions {
    std::string input, quantization, vtu;
};

std::optional<InfoOptions> parse_info(std::span<const std::string_view> args, std::ostream& out) {
    InfoOptions opt;
    ArgReader r(args, "info");
    while (!r.done()) {
        const std::string_view name = r.next_option_or_positional();
        if (name == "-h" || name == "--help") {
            r.no_value(name);
            out << info_usage();
            return std::nullopt;
        }
        if (name == "--quantization" || name == "-q") {
            opt.quantization = std::string(r.value(name));
        } else if (name == "--vtu") {
            opt.vtu = std::string(r.value(name));
            if (opt.vtu.empty()) r.fail(str("option '", name, "' needs a file name"));
        } else if (!name.starts_with("-")) {
            if (!opt.input.empty()) r.fail(str("unexpected argument '", name, "' (one input file)"));
            opt.input = std::string(name);
        } else {
            r.fail(str("unknown option '", name, "'"));
        }
    }
    if (opt.input.empty()) r.fail("an input file is required: hexcollapse info MODEL.hexex");
    return opt;
}

/// Prints "name valid" or "name <first violation>"; returns whether valid.
bool report(std::ostream& out, const char* name, const std::vector<Violation>& v) {
    out << name << (v.empty() ? "valid" : first_violation(v)) << "\n";
    return v.empty();
}

int run_info(const InfoOptions& opt, std::ostream& out) {
    io::HexexModel hm = io::read_hexex(opt.input);
    std::uint32_t boundary_walls = 0;
    for (const HalfFace h : hm.wall_hf) boundary_walls += hm.mesh.is_boundary(h) ? 1 : 0;
    const std::size_t n_walls = hm.walls.size();
    out << "file           " << opt.input << "\n";
    print_mesh_counts(out, hm.mesh);
    out << "walls          " << n_walls << " (" << boundary_walls << " on the boundary)\n";
    print_param_counts(out, hm);
    BuildStats stats;
    const std::unique_ptr<Model> md = io::build_model(hm, {.stats = &stats});
    if (stats.derived_feature_edges || stats.derived_feature_verts)
        out << "derived        feature edges " << stats.derived_feature_edges << "  feature vertices "
            << stats.derived_feature_verts << " (consistency rules)\n";
    if (!stats.splits.empty()) {
        out << "split          " << stats.toroidal_splits << " toroidal, " << stats.self_adjacent_splits << " self-adjacent ("
            << stats.edges_split << " edges split, " << stats.walls_added << " wall faces added)\n";
        for (const std::string& s : stats.splits) out << "               " << s << "\n";
        print_mesh_counts(out, md->mesh);
    }
    bool quantized = false;
    if (!opt.quantization.empty()) {
        io::read_hexq(opt.quantization, md->mesh, md->emb, md->cx);
        quantized = true;
    }
    print_complex_counts(out, md->cx, summarize(md->cx));
    bool ok = report(out, "check_topology  ", check_topology(md->mesh));
    ok = report(out, "check_embedding ", check_embedding(md->mesh, md->emb)) && ok;
    ok = report(out, "check_tmesh     ", check_tmesh(md->cx, {.require_quantization = quantized})) && ok;
    if (!opt.vtu.empty()) {
        io::write_complex_vtu(opt.vtu, md->mesh, md->cx, md->emb);
        out << "wrote          " << opt.vtu << "\n";
    }
    out << (ok ? "valid" : "invalid") << "\n";
    return ok ? exit_ok : exit_violation;
}

}  // namespace

ComplexSummary summarize(const Complex& cx) {
    ComplexSummary s;
    std::set<std::uint32_t> t_nodes, edge_nodes, t_arcs;
    for (const BlockFrame& f : cx.block_frame) {
        for (const auto& side : f.side_nodes)
            for (const Node n : side) t_nodes.insert(n.v);
        for (const auto& edge : f.edge_nodes)
            for (const Node n : edge) {
                t_nodes.insert(n.v);
                edge_nodes.insert(n.v);
            }
        for (const auto& side : f.side_arcs)
            for (const Arc a : side) t_arcs.insert(a.v);
    }
    s.t_nodes = static_cast<std::uint32_t>(t_nodes.size());
    s.t_nodes_edge = static_cast<std::uint32_t>(edge_nodes.size());
    s.t_arcs = static_cast<std::uint32_t>(t_arcs.size());
    s.quantized = cx.n_arcs() > 0 && std::none_of(cx.arc_length.begin(), cx.arc_length.end(),
                                                  [](std::int32_t l) { return l == Complex::kUnset; });
    if (!s.quantized) return s;
    for (const std::int32_t l : cx.arc_length) s.zero_arcs += l == 0 ? 1 : 0;
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        s.zero_patches += cx.patch_side_length(Patch{p}, 0) == 0 || cx.patch_side_length(Patch{p}, 1) == 0 ? 1 : 0;
    for (const BlockFrame& f : cx.block_frame) {
        bool zero = false;
        for (int axis = 0; axis < 3; ++axis) {
            std::int64_t sum = 0;
            for (const HalfArc h : f.edge_arcs[block_edge_index(axis, false, false)]) sum += cx.arc_length[h.arc().v];
            zero = zero || sum == 0;
        }
        s.zero_blocks += zero ? 1 : 0;
    }
    return s;
}

std::string generate_usage() {
    const synth::TMeshOptions d;
    const GenerateOptions g;
    return str(
        "Usage: hexcollapse generate [options] -o MODEL.hexex\n"
        "\n"
        "Generate a random axis-aligned T-mesh (recursive kd-splits of a domain), tetrahedralize it with TetGen\n"
        "with every patch a constrained facet, and write the tet mesh with identity charts, its walls (every\n"
        "patch face) and features as MODEL.hexex, and a random valid quantization with zero arcs as MODEL.hexq.\n"
        "\n"
        "Options:\n"
        "  --blocks N              blocks (kd-split leaves), 1..100000 (default ", d.blocks, ")\n"
        "  --tets M                target tet count, 100..10000000 (default ", d.target_tets, ")\n"
        "  --seed S                seed of every random choice (default ", d.seed, ")\n"
        "  --domain box|L|U|frame  the domain: a cube, or a union of unit cells (default ", synth::to_string(d.domain),
        ")\n"
        "  --conforming            cut the domain by global planes instead (about N blocks, no T-junctions)\n"
        "  --features              mark feature surfaces, curves and points\n"
        "  --singular              mark a few interior arcs singular (kept in memory only; .hexex has no field)\n"
        "  --zeros P               probability of a zero step in the quantization, 0..1 (default ", g.zeros, ")\n"
        "  --shape tmesh|ring      ring: instead, a structured annulus (6 tets per cell) whose one block is\n"
        "                          toroidal (walls: the boundary only; no .hexq); info splits it\n"
        "  --sectors N             ring: sectors around the hole, 6..10000 (default ", g.ring_opt.sectors, ")\n"
        "  --self-adjacent         ring: one wall across the ring, so the block touches itself instead\n"
        "  --twist Q               ring: the cross-section turns by Q quarter turns round the ring, 0..3\n"
        "                          (a screw: the seam's transition turns about the loop axis; default 0)\n"
        "  --cross-walls           ring: walls on the two mid planes of the cross-section (4 quadrant\n"
        "                          tubes; with --twist 2, two blocks each touching itself along an arc)\n"
        "  --shell                 ring: the layers wrap round a tube too (a thick torus shell: one block\n"
        "                          with two loops; at least 6 layers)\n"
        "  -o, --output FILE       the .hexex to write; the .hexq goes next to it (both atomically)\n"
        "  -h, --help              print this help and exit\n"
        "\n"
        "Exit status: 0 success, 2 usage error, 3 runtime error (TetGen failed, a file could not be written).\n");
}

std::string info_usage() {
    return "Usage: hexcollapse info MODEL.hexex [--quantization Q.hexq]\n"
           "\n"
           "Read a tet mesh with charts and walls (MC3D-samples format), rebuild the embedded complex from the\n"
           "walls (toroidal and self-adjacent blocks are first cut by exact iso-surfaces; the cuts are listed),\n"
           "and print the input's counts (tets, walls, features, faces with a chart transition, singular\n"
           "edges by valence and boundary angle), the complex's counts, T-junctions, zero elements under the\n"
           "quantization, and the verdict of check_topology, check_embedding and check_tmesh (with the\n"
           "quantization's conditions when given).\n"
           "\n"
           "Options:\n"
           "  -q, --quantization Q    a .hexq file: one integer length per arc, arcs named by vertex paths\n"
           "  --vtu OUT.vtu           write the complex for ParaView: tets by block, patch faces, arc edges\n"
           "                          (length, zero flag) and nodes, with a `dim` cell array (atomically)\n"
           "  -h, --help              print this help and exit\n"
           "\n"
           "Exit status: 0 valid, 1 a checker found a violation, 2 usage error, 3 the input is invalid (a\n"
           "malformed file, a wall set that is no complex, a quantization that names no arc) or unreadable.\n";
}

int run_generate_command(std::span<const std::string_view> args, std::ostream& out) {
    const auto opt = parse_generate(args, out);
    return opt ? run_generate(*opt, out) : exit_ok;
}

int run_info_command(std::span<const std::string_view> args, std::ostream& out) {
    const auto opt = parse_info(args, out);
    return opt ? run_info(*opt, out) : exit_ok;
}

}  // namespace hexc::cli
