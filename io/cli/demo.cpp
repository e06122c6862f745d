#include "cli/demo.hpp"

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <random>
#include <utility>
#include <vector>

#include "check/check_embedding.hpp"
#include "check/check_topology.hpp"
#include "synth/tmesh_gen.hpp"
#include "core/str.hpp"
#include "io/vtu.hpp"

namespace hexc::cli {

namespace {

static_assert(static_cast<std::size_t>(Refusal::vetoed) + 1 == std::tuple_size_v<decltype(OpTally::why)>,
              "OpTally::why needs one slot per Refusal");

/// Draws from one std::mt19937_64. The bounded draw and the shuffle are spelled out because
/// std::uniform_int_distribution and std::shuffle are implementation-defined: the same seed must give
/// the same run with any standard library.
class Rng {
public:
    explicit Rng(std::uint64_t seed) : g_(seed) {}
    /// Uniform in [0, n). Pre: n > 0. Rejection keeps it unbiased.
    std::uint64_t below(std::uint64_t n) {
        const std::uint64_t reject_under = (0 - n) % n;  // 2^64 mod n
        for (;;) {
            const std::uint64_t r = g_();
            if (r >= reject_under) return r % n;
        }
    }
    /// Uniform in [0, 1), 53 random bits.
    double unit() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
    /// Fisher-Yates.
    template <class T>
    void shuffle(std::vector<T>& v) {
        for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[below(i)]);
    }

private:
    std::mt19937_64 g_;
};

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Pre: m has a live tet. Rejection over the id range: the free lists keep it mostly live.
Tet random_tet(const TetMesh& m, Rng& rng) {
    for (;;) {
        const Tet t{static_cast<std::uint32_t>(rng.below(m.tet_capacity()))};
        if (m.alive(t)) return t;
    }
}

/// Pre: m has a live edge.
Edge random_edge(const TetMesh& m, Rng& rng) {
    for (;;) {
        const Edge e{static_cast<std::uint32_t>(rng.below(m.edge_capacity()))};
        if (m.alive(e)) return e;
    }
}

/// Half the time the centroid, else random weights kept away from 0 so the point is well inside.
template <int N>
Eigen::Matrix<double, N, 1> random_bary(Rng& rng) {
    Eigen::Matrix<double, N, 1> b;
    if (rng.below(2) == 0) return b.setConstant(1.0 / N);
    for (int i = 0; i < N; ++i) b[i] = 0.05 + rng.unit();
    return b / b.sum();
}

double random_edge_param(Rng& rng) { return rng.below(2) == 0 ? 0.5 : 0.1 + 0.8 * rng.unit(); }

double total_volume(const TetMesh& m) {
    double v6 = 0;
    for (std::uint32_t i = 0; i < m.tet_capacity(); ++i)
        if (m.alive(Tet{i})) v6 += m.volume6(Tet{i});
    return v6 / 6.0;
}

/// Runs check_topology (and check_embedding, when there is a complex) on demand, keeps the time it takes
/// out of the operation timings, and records the first violation with the operation that preceded it.
class Checker {
public:
    Checker(const TetMesh& m, const Embedding* emb, DemoStats& s) : m_(m), emb_(emb), s_(s) {}
    /// `where` names the last operation; it is called only on a violation, so the happy path builds no
    /// strings. Returns false on a violation.
    template <class Where>
    bool run(Where&& where) {
        const auto t0 = Clock::now();
        std::vector<Violation> v = check_topology(m_);
        if (v.empty() && emb_) v = check_embedding(m_, *emb_);
        s_.t_check += seconds_since(t0);
        ++s_.checks;
        s_.checked = true;
        if (v.empty()) return true;
        s_.valid = false;
        s_.violation = first_violation(v);
        s_.violation_at = where();
        return false;
    }

private:
    const TetMesh& m_;
    const Embedding* emb_;
    DemoStats& s_;
};

enum class SplitKind { tet, face, edge };

/// An inserted vertex and the vertex its split started from: collapsing onto it undoes the split.
struct Inserted {
    Vert v, parent;
};

/// One refinement round: opt.splits insertions of each kind in a shuffled order; new vertices are
/// appended to `inserted`. Returns false when a check found a violation.
bool refine(TetMesh& m, const DemoOptions& opt, std::uint32_t round, Rng& rng, std::vector<Inserted>& inserted,
            DemoStats& s, Checker& chk) {
    const std::uint32_t n = opt.splits;
    std::vector<SplitKind> order;
    order.reserve(3 * std::size_t{n});
    for (const SplitKind k : {SplitKind::tet, SplitKind::face, SplitKind::edge}) order.insert(order.end(), n, k);
    rng.shuffle(order);
    const bool every = opt.check == CheckMode::every;
    for (std::size_t i = 0; i < order.size(); ++i) {
        Vert v, parent;
        const char* what = "";
        std::uint32_t id = NONE;
        switch (order[i]) {
            case SplitKind::tet: {
                const Tet t = random_tet(m, rng);
                parent = m.vert(t, 0);
                const SplitTetResult r = split_tet(m, t, random_bary<4>(rng));
                s.split_tet.add(r.why);
                what = "split_tet of tet ";
                id = t.v;
                v = r.v;
                break;
            }
            case SplitKind::face: {
                const HalfFace h = hf(random_tet(m, rng), static_cast<int>(rng.below(4)));
                parent = m.hf_verts(h)[0];
                const SplitFaceResult r = split_face(m, h, random_bary<3>(rng));
                s.split_face.add(r.why);
                what = "split_face of half-face ";
                id = h.v;
                v = r.v;
                break;
            }
            case SplitKind::edge: {
                const Edge e = random_edge(m, rng);
                parent = m.edge_v(e, 0);
                const SplitEdgeResult r = split_edge(m, e, random_edge_param(rng));
                s.split_edge.add(r.why);
                what = "split_edge of edge ";
                id = e.v;
                v = r.v;
                break;
            }
        }
        if (!v.valid()) continue;  // refused: the mesh is unchanged
        inserted.push_back({v, parent});
        if (every && !chk.run([&] { return str(what, id, " (operation ", i + 1, " of round ", round + 1, ")"); }))
            return false;
    }
    return true;
}

/// Removes p.v as opt.derefine says; returns the name of the operation that removed it, or nullptr.
/// NB: p.parent may be dead or, in a later round, a reused id; then it is not an inverse, just a collapse.
const char* remove_one(TetMesh& m, const DemoOptions& opt, const Inserted& p, DemoStats& s) {
    if (opt.derefine == Derefine::inverse && m.alive(p.parent)) {
        const Edge e = m.find_edge(p.v, p.parent);
        if (e.valid()) {
            const CollapseEdgeResult r = collapse_edge(m, e, p.v);
            s.collapse_edge.add(r.why);
            if (r.ok()) return "collapse_edge";
        }
    }
    const CollapseEdgeResult r = remove_vertex(m, p.v);
    s.remove_vertex.add(r.why);
    return r.ok() ? "remove_vertex" : nullptr;
}

/// Removes the vertices of `pending` newest first, then retries the refused ones (their stars changed)
/// until a pass removes nothing. Post: `pending` holds the vertices still in the mesh, oldest first.
/// Returns false when a check found a violation.
bool derefine(TetMesh& m, const DemoOptions& opt, std::uint32_t round, std::vector<Inserted>& pending, DemoStats& s,
              Checker& chk) {
    const bool every = opt.check == CheckMode::every;
    std::vector<Inserted> left;
    for (bool progress = true; progress && !pending.empty();) {
        progress = false;
        left.clear();
        for (auto it = pending.rbegin(); it != pending.rend(); ++it) {
            const Inserted p = *it;
            const char* how = remove_one(m, opt, p, s);
            if (!how) {
                left.push_back(p);
                continue;
            }
            progress = true;
            if (every && !chk.run([&] { return str(how, " of vertex ", p.v.v, " (round ", round + 1, ")"); }))
                return false;
        }
        std::reverse(left.begin(), left.end());
        std::swap(pending, left);
    }
    return true;
}

void print_counts(std::ostream& os, const char* label, const MeshCounts& c) {
    os << label << "V " << c.verts << "  E " << c.edges << "  F " << c.faces << "  T " << c.tets << "\n";
}

void print_tally(std::ostream& os, const char* label, const OpTally& t) {
    os << label << "applied " << t.applied << "  refused " << t.refused;
    if (t.refused == 0) {
        os << "\n";
        return;
    }
    const char* sep = " (";
    for (std::size_t i = 0; i < t.why.size(); ++i)
        if (t.why[i] != 0) {
            os << sep << to_string(static_cast<Refusal>(i)) << " " << t.why[i];
            sep = ", ";
        }
    os << ")\n";
}

}  // namespace

const char* to_string(DemoShape s) {
    switch (s) {
        case DemoShape::tmesh: return "tmesh";
        case DemoShape::box: return "box";
        case DemoShape::ball: return "ball";
    }
    return "?";
}

const char* to_string(CheckMode c) {
    switch (c) {
        case CheckMode::every: return "every";
        case CheckMode::end: return "end";
        case CheckMode::off: return "off";
    }
    return "?";
}

const char* to_string(Derefine d) { return d == Derefine::inverse ? "inverse" : "remove_vertex"; }

MeshCounts counts(const TetMesh& m) { return {m.n_verts(), m.n_edges(), m.n_faces(), m.n_tets()}; }

void OpTally::add(Refusal r) {
    if (r == Refusal::none) {
        ++applied;
    } else {
        ++refused;
        ++why[static_cast<std::size_t>(r)];
    }
}

DemoStats run_demo(const DemoOptions& opt) {
    DemoStats s;
    auto t0 = Clock::now();
    // The T-mesh's model owns its mesh and has attached the embedding as the mesh's listener.
    std::unique_ptr<Model> md;
    TetMesh plain;
    if (opt.shape == DemoShape::tmesh) {
        md = synth::generate_tmesh({.blocks = opt.blocks, .target_tets = opt.tets, .seed = opt.seed}).model;
        s.embedded = true;
        s.blocks = md->cx.n_blocks();
        s.patches = md->cx.n_patches();
        s.arcs = md->cx.n_arcs();
        s.nodes = md->cx.n_nodes();
    } else {
        plain = synth::tetgen_shape(
            {.shape = opt.shape == DemoShape::ball ? synth::Shape::ball : synth::Shape::box, .target_tets = opt.tets});
    }
    TetMesh& m = md ? md->mesh : plain;
    s.t_generate = seconds_since(t0);
    s.initial = counts(m);
    s.volume_before = total_volume(m);

    Checker chk(m, md ? &md->emb : nullptr, s);
    bool ok = opt.check == CheckMode::off || chk.run([] { return std::string("mesh generation"); });
    Rng rng(opt.seed);
    std::vector<Inserted> pending;  // inserted and not yet removed, oldest first
    for (std::uint32_t round = 0; ok && round < opt.rounds; ++round) {
        double check_before = s.t_check;
        t0 = Clock::now();
        ok = refine(m, opt, round, rng, pending, s, chk);
        s.t_split += seconds_since(t0) - (s.t_check - check_before);
        if (!ok) break;
        check_before = s.t_check;
        t0 = Clock::now();
        ok = derefine(m, opt, round, pending, s, chk);
        s.t_remove += seconds_since(t0) - (s.t_check - check_before);
    }
    if (ok && opt.check == CheckMode::end) chk.run([] { return std::string("the last round"); });
    s.final = counts(m);
    s.volume_after = total_volume(m);
    s.not_removed = pending.size();
    if (!opt.output.empty() && s.valid) {
        t0 = Clock::now();
        io::write_vtu(opt.output, m);
        s.t_write = seconds_since(t0);
        s.wrote_output = true;
    }
    return s;
}

void print_demo_summary(const DemoOptions& opt, const DemoStats& s, std::ostream& os) {
    const auto flags = os.flags();
    const auto precision = os.precision();
    os << "hexcollapse demo: shape " << to_string(opt.shape) << ", target " << opt.tets << " tets, "
       << opt.rounds << " rounds of " << opt.splits << " splits per kind, seed " << opt.seed << ", check "
       << to_string(opt.check) << ", derefine " << to_string(opt.derefine) << "\n";
    if (s.embedded)
        os << "complex            |B| " << s.blocks << "  |P| " << s.patches << "  |A| " << s.arcs << "  |N| " << s.nodes
           << " (embedded; the embedding vetoes collapses)\n";
    print_counts(os, "initial mesh       ", s.initial);
    print_tally(os, "split_tet          ", s.split_tet);
    print_tally(os, "split_face         ", s.split_face);
    print_tally(os, "split_edge         ", s.split_edge);
    if (opt.derefine == Derefine::inverse) print_tally(os, "collapse_edge      ", s.collapse_edge);
    print_tally(os, "remove_vertex      ", s.remove_vertex);
    os << "not removed        " << s.not_removed << " vertices\n";
    print_counts(os, "final mesh         ", s.final);
    os << "counts restored    " << (s.restored() ? "yes" : "no") << "\n";
    os << std::setprecision(17) << "volume             before " << s.volume_before << "  after " << s.volume_after
       << std::setprecision(3) << "  (relative change "
       << (s.volume_before != 0 ? (s.volume_after - s.volume_before) / s.volume_before : 0.0) << ")\n";
    os << (s.embedded ? "check_topology     + check_embedding " : "check_topology     ");
    if (!s.checked)
        os << "not run (--check off)\n";
    else if (s.valid)
        os << "valid (" << s.checks << " checks)\n";
    else
        os << "VIOLATION after " << s.violation_at << ": " << s.violation << "\n";
    os << std::fixed << "time               generate " << s.t_generate << " s  split " << s.t_split << " s  remove "
       << s.t_remove << " s  check " << s.t_check << " s  write " << s.t_write << " s\n";
    if (s.wrote_output) os << "wrote              " << opt.output << "\n";
    if (!opt.output.empty() && !s.wrote_output) os << "not written        " << opt.output << " (the mesh is invalid)\n";
    os.flags(flags);
    os.precision(precision);
}

}  // namespace hexc::cli
