#include "mesh_ops_fuzz.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <vector>

#include "check/check_topology.hpp"
#include "core/str.hpp"
#include "mesh/tags.hpp"
#include "start_meshes.hpp"

namespace hexc::fuzz {

const char* to_string(FuzzOp op) {
    switch (op) {
        case FuzzOp::split_tet:
            return "split_tet";
        case FuzzOp::split_face:
            return "split_face";
        case FuzzOp::split_edge:
            return "split_edge";
        case FuzzOp::collapse_edge:
            return "collapse_edge";
        case FuzzOp::remove_vertex:
            return "remove_vertex";
        case FuzzOp::compact:
            return "compact";
    }
    return "?";
}

namespace {

using local::edge_of;
using local::face_vert;

/// Start tags are drawn from [0, n_tag_values), or NONE for about a quarter of the elements.
constexpr std::uint32_t n_tag_values = 1000;

/// A failed check; run_ops adds the operation's context.
struct Failure {
    std::string what;
};

template <class... A>
void require(bool ok, const A&... a) {
    if (!ok) throw Failure{str(a...)};
}

std::string fmt(double x) {
    std::ostringstream os;
    os << std::setprecision(17) << x;
    return os.str();
}

template <class V>
std::string fmt_vec(const V& v) {
    std::string s = "(";
    for (int i = 0; i < static_cast<int>(v.size()); ++i) s += (i ? " " : "") + fmt(v[i]);
    return s + ")";
}

/// A tag for messages, formatted only when a message is built.
struct TagStr {
    std::uint32_t t;
};
std::ostream& operator<<(std::ostream& os, TagStr x) {
    return x.t == NONE ? os << "NONE" : os << x.t;
}
TagStr tag_str(std::uint32_t t) {
    return {t};
}

/// Forwards to TagChannels and records how the mesh used its listener; can veto collapses.
class FuzzListener final : public MeshListener {
public:
    explicit FuzzListener(const TetMesh& m) : tags(m) {}
    TagChannels tags;
    int n_change = 0, n_compact = 0, n_allow = 0;
    MeshOp last_op = MeshOp::none;
    bool veto = false;

    void on_change(const TetMesh& m, const MeshDelta& d) override {
        ++n_change;
        last_op = d.op;
        tags.on_change(m, d);
    }
    void on_compact(const TetMesh& m, const Compaction& c) override {
        ++n_compact;
        tags.on_compact(m, c);
    }
    bool allow_collapse(const TetMesh&, Edge, Vert, Vert) override {
        ++n_allow;
        return !veto;
    }
    void reset_counts() { n_change = n_compact = n_allow = 0; }
};

/// Calls f(name, array) for every array of the store and of the tags (scalars packed into one array).
template <class F>
void visit_arrays(const TetMesh& m, const TagChannels& t, std::vector<std::uint32_t>& scalars, F&& f) {
    scalars.assign({m.tet_free.v, m.edge_free.v, m.vert_free.v, m.n_tets(), m.n_edges(), m.n_verts()});
    f("tet_vert", m.tet_vert);
    f("tet_adj", m.tet_adj);
    f("tet_edge", m.tet_edge);
    f("tet_uvw", m.tet_uvw);
    f("tet_gen", m.tet_gen);
    f("edge_vert", m.edge_vert);
    f("edge_hf", m.edge_hf);
    f("edge_gen", m.edge_gen);
    f("vert_pos", m.vert_pos);
    f("vert_hf", m.vert_hf);
    f("vert_gen", m.vert_gen);
    f("free heads and counts", scalars);
    f("tags.tet", t.tet);
    f("tags.hf", t.hf);
    f("tags.edge", t.edge);
    f("tags.vert", t.vert);
}

/// The bytes of every array, for "a refused operation changes nothing".
class Image {
public:
    void take(const TetMesh& m, const TagChannels& t) {
        std::size_t n = 0;
        visit_arrays(m, t, scalars_, [&](const char*, const auto& v) {
            if (n == arrays_.size()) arrays_.emplace_back();
            auto& a = arrays_[n++];
            a.resize(v.size() * sizeof(v[0]));
            if (!a.empty()) std::memcpy(a.data(), v.data(), a.size());
        });
    }
    /// "" when m and t equal the image, else the first differing array and element.
    [[nodiscard]] std::string diff(const TetMesh& m, const TagChannels& t) {
        std::string out;
        std::size_t n = 0;
        visit_arrays(m, t, scalars_, [&](const char* name, const auto& v) {
            const auto& a = arrays_[n++];
            if (!out.empty()) return;
            const std::size_t es = sizeof(v[0]);
            if (a.size() != v.size() * es) {
                out = str(name, " size ", a.size() / es, " -> ", v.size());
                return;
            }
            if (a.empty() || std::memcmp(a.data(), v.data(), a.size()) == 0) return;
            const auto* b = reinterpret_cast<const unsigned char*>(v.data());
            std::size_t i = 0;
            while (a[i] == b[i]) ++i;
            out = str(name, "[", i / es, "]");
        });
        return out;
    }

private:
    std::vector<std::vector<unsigned char>> arrays_;
    std::vector<std::uint32_t> scalars_;
};

/// What the checks of an applied operation need from the mesh before it.
struct Before {
    std::vector<Vert> tet_vert, edge_vert;
    std::vector<HalfFace> tet_adj;
    std::vector<std::uint32_t> tet_gen, edge_gen, vert_gen;
    std::vector<std::uint32_t> tag_tet, tag_hf, tag_edge, tag_vert;
    std::uint32_t nv = 0, ne = 0, nf = 0, nt = 0;

    void take(const TetMesh& m, const TagChannels& t) {
        tet_vert = m.tet_vert;
        edge_vert = m.edge_vert;
        tet_adj = m.tet_adj;
        tet_gen = m.tet_gen;
        edge_gen = m.edge_gen;
        vert_gen = m.vert_gen;
        tag_tet = t.tet;
        tag_hf = t.hf;
        tag_edge = t.edge;
        tag_vert = t.vert;
        nv = m.n_verts();
        ne = m.n_edges();
        nf = m.n_faces();
        nt = m.n_tets();
    }
    [[nodiscard]] bool alive(Tet x) const { return x.v < tet_gen.size() && !(tet_gen[x.v] & 1u); }
    [[nodiscard]] bool alive(Edge x) const { return x.v < edge_gen.size() && !(edge_gen[x.v] & 1u); }
    [[nodiscard]] bool alive(Vert x) const { return x.v < vert_gen.size() && !(vert_gen[x.v] & 1u); }
};

/// A tet written by a split: `parent` with corner `slot` replaced by the new vertex; v_face[lf] says
/// whether the new vertex lies in the parent's face lf.
struct Child {
    Tet c, parent;
    int slot;
    std::array<bool, 4> v_face;
};

/// The scale of the rounding in a tet's volume: R L^2, with L its longest edge and R the largest
/// coordinate magnitude of its corners (at least L). New vertices are rounded to within eps R, and
/// det3 subtracts coordinates of size R, so both volume errors are a small multiple of eps R L^2.
double volume_scale(const TetMesh& m, Tet t) {
    double l = 0, r = 0;
    for (const auto& ev : local::edge_vert) l = std::max(l, (m.pos(m.vert(t, ev[0])) - m.pos(m.vert(t, ev[1]))).norm());
    for (int i = 0; i < 4; ++i) r = std::max(r, m.pos(m.vert(t, i)).cwiseAbs().maxCoeff());
    return std::max(r, l) * l * l;
}

/// A rigid chart uvw = R p + t with R a signed permutation matrix (a rotation by quarter turns), so
/// that R p is exact.
struct RigidChart {
    std::array<std::array<int, 3>, 3> r;
    std::array<double, 3> t;
    [[nodiscard]] Vec3 operator()(const Vec3& p) const {
        Vec3 q;
        for (int i = 0; i < 3; ++i) q[i] = r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2] + t[i];
        return q;
    }
};

constexpr std::array<RigidChart, 4> rigid_charts{{
    {{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, {0, 0, 0}},     // identity
    {{{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}}, {3, 0, 0}},    // quarter turn about z
    {{{{1, 0, 0}, {0, -1, 0}, {0, 0, -1}}}, {0, 5, -2}},  // half turn about x
    {{{{0, 0, 1}, {1, 0, 0}, {0, 1, 0}}}, {-1, 2, 7}},    // cyclic permutation of the axes
}};

/// The chart of tet t among rigid_charts that fits its corners best, and that fit's error.
std::pair<int, double> best_chart(const TetMesh& m, Tet t) {
    std::pair<int, double> best{-1, std::numeric_limits<double>::infinity()};
    for (int k = 0; k < static_cast<int>(rigid_charts.size()); ++k) {
        double err = 0;
        for (int i = 0; i < 4; ++i)
            err = std::max(err, (m.tet_uvw[4 * t.v + i] - rigid_charts[k](m.pos(m.vert(t, i)))).cwiseAbs().maxCoeff());
        if (err < best.second) best = {k, err};
    }
    return best;
}

class Fuzzer {
public:
    Fuzzer(TetMesh& m, ByteSource& in, const RunOptions& opt) : m_(m), in_(in), opt_(opt), lis_(m) {}

    RunStats run() {
        struct Restore {
            TetMesh& m;
            MeshListener* prev;
            ~Restore() { m.listener = prev; }
        } restore{m_, m_.listener};
        m_.listener = &lis_;
        // Tiny start meshes (one tet, a ring) may grow to a few dozen tets before collapses dominate.
        size_ref_ = std::max<std::uint32_t>(24, m_.n_tets());
        try {
            desc_ = "start mesh";
            if (const auto v = check_topology(m_); !v.empty()) throw Failure{first_violation(v)};
            check_vertex_links();
            identity_uvw_ = has_identity_uvw();
            rigid_charts_ = !identity_uvw_ && fits_rigid_charts();
            euler_ = euler();
            init_tags();
            check_tag_invariants();
            note_size();
            if (in_.endless()) start_ = std::make_unique<TetMesh>(m_);
        } catch (const Failure& f) {
            fail(f);
            return st_;
        }
        for (;;) {
            if (opt_.max_applied && st_.applied >= opt_.max_applied) break;
            if (!in_.endless() && in_.exhausted()) break;
            if (opt_.max_attempts && st_.attempts >= opt_.max_attempts) {
                st_.failed = true;
                st_.message = str("stalled: ", st_.attempts, " operations decoded, only ", st_.applied, " applied");
                break;
            }
            try {
                step();
            } catch (const Failure& f) {
                fail(f);
                break;
            }
        }
        return st_;
    }

private:
    enum class Outcome { applied, refused, skipped, ended };

    TetMesh& m_;
    ByteSource& in_;
    const RunOptions& opt_;
    FuzzListener lis_;
    RunStats st_;
    std::uint32_t size_ref_ = 1;
    bool identity_uvw_ = false, rigid_charts_ = false;
    std::unique_ptr<TetMesh> start_;                 ///< endless input only: for restart()
    std::uint64_t window_ = 0, window_applied_ = 0;  ///< attempts and applied ones in the current window
    // rigid charts: per-tet errors, and the pending operation's rewritten tets and source error
    std::vector<double> chart_err_, chart_err_new_;
    std::vector<Tet> chart_touched_;
    double chart_src_err_ = 0;
    bool chart_collapse_ = false;
    std::int64_t euler_ = 0;
    Before pre_;
    Image img_;
    std::string desc_;
    // scratch, reused across operations
    std::vector<RingTet> ring_;
    std::vector<Tet> star_;
    std::vector<Child> children_;
    std::vector<char> mark_;
    std::vector<std::uint32_t> exp_hf_;
    std::vector<Edge> cand_;
    std::vector<std::uint32_t> uf_, comps_;
    std::vector<std::int64_t> chi_;
    std::vector<char> bnd_;

    void fail(const Failure& f) {
        st_.failed = true;
        // attempts are numbered from 0, as --trace-from counts them
        st_.message = st_.attempts == 0
                          ? str(desc_, ": ", f.what)
                          : str("op #", st_.applied + 1, " (attempt ", st_.attempts - 1, "): ", desc_, ": ", f.what);
    }

    void note_size() {
        st_.min_tets = std::min(st_.min_tets, m_.n_tets());
        st_.max_tets = std::max(st_.max_tets, m_.n_tets());
    }

    [[nodiscard]] std::int64_t euler() const {
        return std::int64_t{m_.n_verts()} - m_.n_edges() + m_.n_faces() - m_.n_tets();
    }

    /// Whether every tet fits one of rigid_charts to rounding; fills chart_err_.
    [[nodiscard]] bool fits_rigid_charts() {
        chart_err_.assign(m_.tet_capacity(), 0.0);
        for (std::uint32_t i = 0; i < m_.tet_capacity(); ++i) {
            if (!m_.alive(Tet{i})) continue;
            double r = 0;
            for (int j = 0; j < 4; ++j) r = std::max(r, m_.tet_uvw[4 * i + j].cwiseAbs().maxCoeff());
            chart_err_[i] = best_chart(m_, Tet{i}).second;
            if (chart_err_[i] > 1e-13 * (1 + r)) return false;
        }
        return true;
    }

    [[nodiscard]] bool has_identity_uvw() const {
        for (std::uint32_t t = 0; t < m_.tet_capacity(); ++t)
            if (m_.alive(Tet{t}))
                for (int i = 0; i < 4; ++i)
                    if (std::memcmp(m_.tet_uvw[4 * t + i].data(), m_.vert_pos[m_.tet_vert[4 * t + i].v].data(),
                                    sizeof(Vec3)) != 0)
                        return false;
        return true;
    }

    /// Rigid charts. A tet's chart error is how far its corners are from their image under the best of
    /// rigid_charts. Refinement interpolates, so a child's error is at most its parent's; a collapse fits
    /// a rigid map to each face it crosses, which may amplify the errors already present in star(from)
    /// by the face's conditioning (transport() prefers faces that keep this below about 1e3; we allow
    /// 1e4), but not create error from nothing; every other tet keeps its error exactly.
    /// Beyond that no tet may drift more than 1e-6 (times 1 + |uvw|) off its chart.
    /// NB: the engine's fits do compound over many collapses across chart seams (see the report in
    /// fuzz/README.md), so long --charts rigid runs fail on that bound; the seeded tests run identity
    /// charts.
    void check_charts() {
        chart_err_new_.assign(m_.tet_capacity(), 0.0);
        mark_.assign(m_.tet_capacity(), 0);
        for (const Tet t : chart_touched_) mark_[t.v] = 1;
        for (std::uint32_t i = 0; i < m_.tet_capacity(); ++i) {
            const Tet t{i};
            if (!m_.alive(t)) continue;
            double r = 0;
            for (int j = 0; j < 4; ++j) r = std::max(r, m_.tet_uvw[4 * i + j].cwiseAbs().maxCoeff());
            const auto [k, err] = best_chart(m_, t);
            chart_err_new_[i] = err;
            st_.max_chart_error = std::max(st_.max_chart_error, err);
            const double floor = 1e-13 * (1 + r);
            double bound = chart_src_err_ + floor;  // a split's children
            if (!mark_[i])
                bound = i < chart_err_.size() ? chart_err_[i] : 0.0;
            else if (chart_collapse_)
                bound = 1e4 * chart_src_err_ + 1e3 * floor;
            // and in any case a parametrization off by more than 1e-6 (of a unit cell) is broken
            bound = std::min(bound, 1e-6 * (1 + r));
            if (err <= bound) continue;
            std::string corners;
            for (int j = 0; j < 4; ++j)
                corners += str(j ? ", " : "", "vertex ", m_.vert(t, j).v, " by ",
                               fmt((m_.tet_uvw[4 * i + j] - rigid_charts[k](m_.pos(m_.vert(t, j)))).norm()));
            throw Failure{str("rigid charts: tet ", i, (mark_[i] ? "" : " (untouched)"), " is off its best chart (", k,
                              ") by ", fmt(err), ", more than the bound ", fmt(bound),
                              " (the operation's sources were off by ", fmt(chart_src_err_), "); corners: ", corners)};
        }
        chart_err_.swap(chart_err_new_);
        chart_touched_.clear();
        chart_src_err_ = 0;
    }

    /// Before an operation: the tets it will rewrite (`touched`) get their errors bounded by those of
    /// `sources` (the parents, or star(from)).
    void chart_sources(std::span<const Tet> sources, bool collapse) {
        chart_collapse_ = collapse;
        chart_src_err_ = 0;
        for (const Tet t : sources) chart_src_err_ = std::max(chart_src_err_, chart_err_[t.v]);
    }

    // ---- tags ----

    void init_tags() {
        const std::uint8_t mode = in_.u8();
        std::mt19937_64 rng(in_.u32());
        st_.face_consistent_tags = opt_.tag_mode < 0 ? (mode & 1u) != 0 : opt_.tag_mode == 1;
        auto draw = [&] {
            const auto x = static_cast<std::uint32_t>(rng() % (n_tag_values + n_tag_values / 3));
            return x < n_tag_values ? x : NONE;
        };
        TagChannels& t = lis_.tags;
        for (std::uint32_t i = 0; i < m_.tet_capacity(); ++i) {
            if (!m_.alive(Tet{i})) continue;
            t.tet[i] = draw();
            for (int lf = 0; lf < 4; ++lf) t.hf[4 * i + lf] = draw();
        }
        if (st_.face_consistent_tags)
            for (std::uint32_t h = 0; h < t.hf.size(); ++h)
                if (m_.alive(tet_of(HalfFace{h})) && m_.tet_adj[h].valid() && m_.tet_adj[h].v < h)
                    t.hf[h] = t.hf[m_.tet_adj[h].v];
        for (std::uint32_t i = 0; i < m_.edge_capacity(); ++i)
            if (m_.alive(Edge{i})) t.edge[i] = draw();
        for (std::uint32_t i = 0; i < m_.vert_capacity(); ++i)
            if (m_.alive(Vert{i})) t.vert[i] = draw();
    }

    static bool tag_ok(std::uint32_t x) { return x < n_tag_values || x == NONE; }

    /// Sizes, range, NONE on dead elements, and (face-consistent start) equal tags on both sides.
    void check_tag_invariants() {
        const TagChannels& t = lis_.tags;
        require(t.tet.size() == m_.tet_capacity() && t.hf.size() == 4 * std::size_t{m_.tet_capacity()} &&
                    t.edge.size() == m_.edge_capacity() && t.vert.size() == m_.vert_capacity(),
                "tags: channel sizes ", t.tet.size(), "/", t.hf.size(), "/", t.edge.size(), "/", t.vert.size(),
                " do not match capacities ", m_.tet_capacity(), "/", m_.edge_capacity(), "/", m_.vert_capacity());
        for (std::uint32_t i = 0; i < m_.tet_capacity(); ++i) {
            const bool a = m_.alive(Tet{i});
            require(a ? tag_ok(t.tet[i]) : t.tet[i] == NONE, "tags: tet ", i, (a ? "" : " (dead)"), " has tag ",
                    tag_str(t.tet[i]));
            for (int lf = 0; lf < 4; ++lf) {
                const std::uint32_t h = 4 * i + lf, x = t.hf[h];
                require(a ? tag_ok(x) : x == NONE, "tags: half-face ", h, (a ? "" : " (dead)"), " has tag ",
                        tag_str(x));
                if (a && st_.face_consistent_tags && m_.tet_adj[h].valid())
                    require(x == t.hf[m_.tet_adj[h].v], "tags: the two sides of face ", h, "|", m_.tet_adj[h].v,
                            " disagree: ", tag_str(x), " vs ", tag_str(t.hf[m_.tet_adj[h].v]));
            }
        }
        for (std::uint32_t i = 0; i < m_.edge_capacity(); ++i) {
            const bool a = m_.alive(Edge{i});
            require(a ? tag_ok(t.edge[i]) : t.edge[i] == NONE, "tags: edge ", i, (a ? "" : " (dead)"), " has tag ",
                    tag_str(t.edge[i]));
        }
        for (std::uint32_t i = 0; i < m_.vert_capacity(); ++i) {
            const bool a = m_.alive(Vert{i});
            require(a ? tag_ok(t.vert[i]) : t.vert[i] == NONE, "tags: vertex ", i, (a ? "" : " (dead)"), " has tag ",
                    tag_str(t.vert[i]));
        }
    }

    // ---- decoding ----

    FuzzOp choose(std::uint8_t code) {
        if (code == 0) return FuzzOp::compact;  // 1 in 256
        const double r = double(m_.n_tets()) / size_ref_;
        // weights of split_tet, split_face, split_edge, collapse_edge, remove_vertex: mostly splits below
        // 0.5x the start size, mostly collapses above 3x, and in between collapses gaining with the size
        // (as r^4: collapses succeed less often than splits, so they balance near r = 1.1 to 1.4)
        std::array<int, 5> row{2, 2, 2, 3, 3};
        if (r < 0.5)
            row = {4, 4, 4, 1, 1};
        else if (r > 3.0)
            row = {1, 1, 1, 5, 6};
        else
            row[3] = row[4] = std::clamp(static_cast<int>(std::lround(3.0 * r * r * r * r)), 1, 30);
        int total = 0;
        for (const int x : row) total += x;
        int x = code % total;
        for (int i = 0; i < 5; ++i) {
            if (x < row[i]) return static_cast<FuzzOp>(i);
            x -= row[i];
        }
        return FuzzOp::remove_vertex;
    }

    /// A live element picked uniformly by index modulo capacity (8 tries), or with `raw` any index in
    /// [0, capacity] or NONE, to probe the dead-element refusals.
    template <class IdT>
    IdT pick(std::uint32_t cap, bool raw) {
        if (raw) {
            const std::uint32_t x = in_.below(cap + 2);
            return x == cap + 1 ? IdT{} : IdT{x};
        }
        if (cap == 0) return IdT{};
        for (int i = 0; i < 8; ++i) {
            const IdT x{in_.below(cap)};
            if (m_.alive(x)) return x;
        }
        return IdT{};
    }

    /// Barycentric coordinates: mostly normalized positive weights, sometimes skewed, tiny, zero,
    /// negative, unnormalized or NaN.
    template <int N>
    Eigen::Matrix<double, N, 1> bary() {
        const std::uint8_t kind = in_.u8();
        Eigen::Matrix<double, N, 1> b;
        for (int i = 0; i < N; ++i) b[i] = 1.0 + in_.u8();
        if (kind % 16 >= 5 && kind % 16 < 8) b = b.array().pow(4.0).matrix();  // skewed towards a corner
        b /= b.sum();
        const int i = (kind >> 4) % N;
        switch (kind % 16) {
            case 0:  // on a face: refused
                b[i] = 0.0;
                break;
            case 1:  // within rounding of a face
                b[i] = 1e-300;
                b /= b.sum();
                break;
            case 2:  // close to a face
                b[i] = 1e-9;
                b /= b.sum();
                break;
            case 3:  // not summing to 1: refused
                b *= 1.5;
                break;
            case 4:  // negative or NaN: refused
                b[i] = (kind & 0x80) ? -0.25 : std::numeric_limits<double>::quiet_NaN();
                break;
            default:
                break;
        }
        return b;
    }

    /// The split parameter s: mostly in (0, 1) on a 1/65536 grid, sometimes at or past the ends, tiny, or NaN.
    double edge_param() {
        const std::uint8_t x = in_.u8(), y = in_.u8();
        switch (x) {
            case 0:
                return 0.0;
            case 1:
                return 1.0;
            case 2:
                return 1e-300;
            case 3:
                return std::nextafter(1.0, 0.0);
            case 4:
                return y & 1 ? std::numeric_limits<double>::quiet_NaN() : -0.25;
            case 5:
                return 1.5;
            case 6:
                return 1e-9;
            default:
                return (x + y / 256.0) / 256.0;
        }
    }

    // ---- one operation ----

    void step() {
        const std::uint8_t code = in_.u8(), flags = in_.u8();
        const FuzzOp op = choose(code);
        const bool raw = flags < 4;  // 1 in 64: probe dead and out-of-range ids
        lis_.veto = flags >= 240;    // 1 in 16: the listener vetoes collapses
        const bool trace = st_.attempts >= opt_.trace_from;
        ++st_.attempts;
        Outcome o = Outcome::skipped;
        desc_ = to_string(op);
        switch (op) {
            case FuzzOp::split_tet:
                o = do_split_tet(raw);
                break;
            case FuzzOp::split_face:
                o = do_split_face(raw);
                break;
            case FuzzOp::split_edge:
                o = do_split_edge(raw);
                break;
            case FuzzOp::collapse_edge:
                o = do_collapse(raw);
                break;
            case FuzzOp::remove_vertex:
                o = do_remove_vertex(raw);
                break;
            case FuzzOp::compact:
                o = do_compact();
                break;
        }
        lis_.veto = false;
        if (trace)
            std::cerr << "attempt " << st_.attempts - 1 << ": " << desc_ << " -> "
                      << (o == Outcome::applied   ? "applied"
                          : o == Outcome::refused ? "refused"
                          : o == Outcome::skipped ? "skipped"
                                                  : "input ended")
                      << " (" << m_.n_tets() << " tets)\n";
        // stuck: fewer than 1 in 20 of the last 10000 attempts applied (compactions aside)
        if (o == Outcome::applied && op != FuzzOp::compact) ++window_applied_;
        if (++window_ == 10000) {
            if (window_applied_ < 500 && start_) restart();
            window_ = window_applied_ = 0;
        }
        switch (o) {
            case Outcome::applied:
                check_after();
                ++st_.applied;
                ++st_.applied_by_op[static_cast<int>(op)];
                note_size();
                if (opt_.progress && opt_.progress_every && st_.applied % opt_.progress_every == 0)
                    opt_.progress(st_, m_);
                break;
            case Outcome::refused:
                ++st_.refused_by_op[static_cast<int>(op)];
                break;
            case Outcome::skipped:
                ++st_.skipped;
                break;
            case Outcome::ended:
                --st_.attempts;
                break;
        }
    }

    /// An endless run can drive a tiny mesh into a corner where nearly every operation is refused (a
    /// couple of slivers whose splits round to flat children): start over from the start mesh, new tags.
    void restart() {
        m_ = *start_;
        m_.listener = &lis_;
        lis_.tags = TagChannels(m_);
        init_tags();
        if (rigid_charts_) (void)fits_rigid_charts();
        chart_touched_.clear();
        ++st_.restarts;
    }

    /// The checks every applied operation ends with.
    void check_after() {
        if (const auto v = check_topology(m_); !v.empty()) throw Failure{first_violation(v)};
        check_vertex_links();
        check_tag_invariants();
        require(euler() == euler_, "Euler characteristic ", euler_, " -> ", euler());
        if (identity_uvw_) require(has_identity_uvw(), "a corner's uvw is no longer its vertex position");
        if (rigid_charts_) check_charts();
    }

    /// Combinatorial manifoldness, which check_topology (faces only) does not see and the collapses' link
    /// condition must keep: the link of every vertex is connected (no pinch) and a sphere, or at the
    /// boundary a disk. O(T): the corners (tet, corner) of a vertex are joined across shared faces by
    /// union-find, and the link's Euler characteristic is #edges - #faces + #tets at the vertex (its
    /// link's vertices, edges and triangles), which is 2 for a sphere and 1 for a disk.
    void check_vertex_links() {
        const std::uint32_t T = m_.tet_capacity(), V = m_.vert_capacity();
        uf_.resize(4 * std::size_t{T});
        for (std::uint32_t s = 0; s < 4 * T; ++s) uf_[s] = s;
        auto find = [&](std::uint32_t x) {
            while (uf_[x] != x) x = uf_[x] = uf_[uf_[x]];
            return x;
        };
        chi_.assign(V, 0);
        comps_.assign(V, 0);
        bnd_.assign(V, 0);
        for (std::uint32_t t = 0; t < T; ++t) {
            if (!m_.alive(Tet{t})) continue;
            for (int i = 0; i < 4; ++i) ++chi_[m_.tet_vert[4 * t + i].v];
            for (int lf = 0; lf < 4; ++lf) {
                const HalfFace h = hf(Tet{t}, lf), o = m_.opp(h);
                if (o.valid() && o.v < h.v) continue;  // each face once
                for (const auto i : face_vert[lf]) {
                    const Vert x = m_.vert(Tet{t}, i);
                    --chi_[x.v];
                    if (!o.valid()) {
                        bnd_[x.v] = 1;
                        continue;
                    }
                    const std::uint32_t p = find(4 * t + i), q = find(4 * tet_of(o).v + m_.local_vert(tet_of(o), x));
                    if (p != q) uf_[p] = q;
                }
            }
        }
        for (std::uint32_t e = 0; e < m_.edge_capacity(); ++e)
            if (m_.alive(Edge{e})) ++chi_[m_.edge_vert[2 * e].v], ++chi_[m_.edge_vert[2 * e + 1].v];
        for (std::uint32_t t = 0; t < T; ++t)
            if (m_.alive(Tet{t}))
                for (std::uint32_t i = 0; i < 4; ++i)
                    if (find(4 * t + i) == 4 * t + i) ++comps_[m_.tet_vert[4 * t + i].v];
        for (std::uint32_t v = 0; v < V; ++v) {
            if (!m_.alive(Vert{v})) continue;
            require(comps_[v] == 1, "vertex ", v, ": its star falls into ", comps_[v],
                    " face-connected parts (a pinched vertex)");
            require(chi_[v] == (bnd_[v] ? 1 : 2), "vertex ", v, (bnd_[v] ? " (boundary)" : " (interior)"),
                    ": the Euler characteristic of its link is ", chi_[v], ", not ",
                    (bnd_[v] ? "1 (a disk)" : "2 (a sphere)"));
        }
    }

    /// A refused operation: the committing function must agree and change nothing.
    template <class Commit>
    Outcome refused(Refusal why, Commit&& commit) {
        img_.take(m_, lis_.tags);
        lis_.reset_counts();
        const Refusal got = commit();
        require(got == why, "the predicate refused with '", to_string(why), "' but the committing function said '",
                to_string(got), "'");
        require(lis_.n_change == 0 && lis_.n_compact == 0, "refused, yet the listener was notified");
        const std::string d = img_.diff(m_, lis_.tags);
        require(d.empty(), "refused ('", to_string(why), "') but changed ", d);
        ++st_.refused;
        ++st_.refusals[static_cast<int>(why)];
        return Outcome::refused;
    }

    void expect_notified(MeshOp op) {
        require(lis_.n_change == 1 && lis_.n_compact == 0, "the listener got ", lis_.n_change, " on_change and ",
                lis_.n_compact, " on_compact calls, expected 1 and 0");
        require(lis_.last_op == op, "the delta's op is ", static_cast<int>(lis_.last_op), ", expected ",
                static_cast<int>(op));
    }

    void check_counts(int dv, int de, int df, int dt) {
        const std::int64_t v = m_.n_verts(), e = m_.n_edges(), f = m_.n_faces(), t = m_.n_tets();
        require(v == pre_.nv + dv && e == pre_.ne + de && f == pre_.nf + df && t == pre_.nt + dt, "counts V", pre_.nv,
                " E", pre_.ne, " F", pre_.nf, " T", pre_.nt, " -> V", v, " E", e, " F", f, " T", t,
                ", expected a change of V", dv, " E", de, " F", df, " T", dt);
    }

    /// Generations: kept while alive or dead, +1 on free and on reuse, 0 in new slots; splits free
    /// nothing, collapses allocate nothing.
    void check_gens(bool split) {
        auto one = [&](const char* kind, const std::vector<std::uint32_t>& b, const std::vector<std::uint32_t>& a) {
            require(split ? a.size() >= b.size() : a.size() == b.size(), kind, " capacity ", b.size(), " -> ",
                    a.size());
            for (std::size_t i = 0; i < a.size(); ++i) {
                if (i >= b.size()) {
                    require(a[i] == 0, kind, " ", i, ": new slot with generation ", a[i]);
                    continue;
                }
                const bool was = !(b[i] & 1u), is = !(a[i] & 1u);
                require(a[i] == b[i] + (was != is ? 1u : 0u), kind, " ", i, ": generation ", b[i], " -> ", a[i]);
                require(split ? (is || !was) : (was || !is), kind, " ", i,
                        split ? " freed by a split" : " allocated by a collapse");
            }
        };
        one("tet", pre_.tet_gen, m_.tet_gen);
        one("edge", pre_.edge_gen, m_.edge_gen);
        one("vert", pre_.vert_gen, m_.vert_gen);
    }

    void check_volume(const char* what, double before, double after, double scale) {
        const double err = std::abs(after - before), tol = 1e-13 * scale + 1e-12 * std::abs(before);
        st_.max_volume_error = std::max(st_.max_volume_error, scale > 0 ? err / scale : err);
        require(err <= tol, what, ": 6*volume ", fmt(before), " -> ", fmt(after), " (error ", fmt(err), ", tolerance ",
                fmt(tol), ")");
    }

    // ---- splits ----

    /// Everything a split must satisfy beyond its counts. `edge_split` names the split edge (a, b) and
    /// its upper half for split_edge, else NONE.
    void check_split(Vert v, Edge e, Edge upper, Vert a, Vert b, double vol_before, double scale) {
        const TagChannels& tg = lis_.tags;
        if (rigid_charts_) {
            chart_collapse_ = false;
            chart_src_err_ = 0;
            for (const Child& ch : children_) {
                chart_touched_.push_back(ch.c);
                chart_src_err_ = std::max(chart_src_err_, chart_err_[ch.parent.v]);
            }
        }
        require(m_.alive(v) && !pre_.alive(v), "new vertex ", v.v, " was alive before or is dead now");
        require(m_.last_delta().new_vert == v, "the delta's new_vert ", m_.last_delta().new_vert.v, " is not ", v.v);
        require(tg.vert[v.v] == NONE, "tags: new vertex ", v.v, " has tag ", tag_str(tg.vert[v.v]));
        check_gens(true);
        mark_.assign(m_.tet_capacity(), 0);
        double vol_after = 0;
        for (const Child& ch : children_) {
            require(m_.alive(ch.c), "child tet ", ch.c.v, " is dead");
            require(!mark_[ch.c.v], "child tet ", ch.c.v, " listed twice");
            mark_[ch.c.v] = 1;
            for (int i = 0; i < 4; ++i) {
                const Vert want = i == ch.slot ? v : pre_.tet_vert[4 * ch.parent.v + i];
                require(m_.vert(ch.c, i) == want, "child tet ", ch.c.v, " of ", ch.parent.v, " corner ", i,
                        " is vertex ", m_.vert(ch.c, i).v, ", expected ", want.v);
            }
            vol_after += m_.volume6(ch.c);
            // tags: the parent's tet tag; a child face lying in a parent face takes its tag, others NONE
            require(tg.tet[ch.c.v] == pre_.tag_tet[ch.parent.v], "tags: child tet ", ch.c.v, " has ",
                    tag_str(tg.tet[ch.c.v]), ", its parent ", ch.parent.v, " had ", tag_str(pre_.tag_tet[ch.parent.v]));
            for (int lf = 0; lf < 4; ++lf) {
                const auto f = m_.hf_verts(hf(ch.c, lf));
                std::uint32_t want = NONE;
                int hits = 0;
                for (int pf = 0; pf < 4; ++pf) {
                    auto in_pf = [&](Vert x) {
                        if (x == v) return ch.v_face[pf];
                        for (const auto i : face_vert[pf])
                            if (pre_.tet_vert[4 * ch.parent.v + i] == x) return true;
                        return false;
                    };
                    if (in_pf(f[0]) && in_pf(f[1]) && in_pf(f[2])) {
                        ++hits;
                        want = pre_.tag_hf[4 * ch.parent.v + pf];
                    }
                }
                require(hits <= 1, "child tet ", ch.c.v, " face ", lf, " lies in ", hits, " faces of its parent");
                require(tg.hf[4 * ch.c.v + lf] == want, "tags: child half-face ", 4 * ch.c.v + lf, " (tet ", ch.c.v,
                        " lf ", lf, ", parent ", ch.parent.v, ") has ", tag_str(tg.hf[4 * ch.c.v + lf]), ", expected ",
                        tag_str(want));
            }
        }
        check_volume("split: children vs parents", vol_before, vol_after, scale);
        for (std::uint32_t i = 0; i < m_.tet_capacity(); ++i) {
            const Tet t{i};
            if (!m_.alive(t) || mark_[i]) continue;
            require(pre_.alive(t), "tet ", i, " is alive but neither old nor a child");
            for (int j = 0; j < 4; ++j)
                require(m_.vert(t, j) == pre_.tet_vert[4 * i + j], "untouched tet ", i, " corner ", j, " changed");
            require(tg.tet[i] == pre_.tag_tet[i], "tags: untouched tet ", i, " tag ", tag_str(pre_.tag_tet[i]), " -> ",
                    tag_str(tg.tet[i]));
            for (int lf = 0; lf < 4; ++lf)
                require(tg.hf[4 * i + lf] == pre_.tag_hf[4 * i + lf], "tags: untouched half-face ", 4 * i + lf, " tag ",
                        tag_str(pre_.tag_hf[4 * i + lf]), " -> ", tag_str(tg.hf[4 * i + lf]));
        }
        for (std::uint32_t i = 0; i < m_.edge_capacity(); ++i) {
            const Edge x{i};
            if (!m_.alive(x)) continue;
            const Vert p = m_.edge_v(x, 0), q = m_.edge_v(x, 1);
            if (p != v && q != v) {
                require(pre_.alive(x) && pre_.edge_vert[2 * i] == p && pre_.edge_vert[2 * i + 1] == q, "edge ", i, " (",
                        p.v, " ", q.v, ") is new or changed but avoids the new vertex");
                require(tg.edge[i] == pre_.tag_edge[i], "tags: untouched edge ", i, " tag ", tag_str(pre_.tag_edge[i]),
                        " -> ", tag_str(tg.edge[i]));
                continue;
            }
            const Vert o = p == v ? q : p;
            const std::uint32_t want = e.valid() && (o == a || o == b) ? pre_.tag_edge[e.v] : NONE;
            require(tg.edge[i] == want, "tags: edge ", i, " (", p.v, " ", q.v, ") at the new vertex has ",
                    tag_str(tg.edge[i]), ", expected ", tag_str(want));
        }
        if (e.valid())
            require(m_.edge_v(e, 0) == a && m_.edge_v(e, 1) == v && m_.alive(upper) && m_.edge_v(upper, 0) == v &&
                        m_.edge_v(upper, 1) == b,
                    "split edge ", e.v, " is (", m_.edge_v(e, 0).v, " ", m_.edge_v(e, 1).v, ") and upper ", upper.v,
                    " is (", m_.edge_v(upper, 0).v, " ", m_.edge_v(upper, 1).v, "), expected (", a.v, " ", v.v,
                    ") and (", v.v, " ", b.v, ")");
        for (std::uint32_t i = 0; i < m_.vert_capacity(); ++i)
            if (Vert{i} != v && pre_.alive(Vert{i}))
                require(m_.alive(Vert{i}) && tg.vert[i] == pre_.tag_vert[i], "tags: vertex ", i, " tag ",
                        tag_str(pre_.tag_vert[i]), " -> ", tag_str(tg.vert[i]));
    }

    Outcome do_split_tet(bool raw) {
        const Tet t = pick<Tet>(m_.tet_capacity(), raw);
        const Eigen::Vector4d b = bary<4>();
        if (in_.exhausted()) return Outcome::ended;
        if (!raw && !t.valid()) return Outcome::skipped;
        desc_ = str("split_tet(t=", t.v, ", bary=", fmt_vec(b), ")");
        const Refusal why = can_split_tet(m_, t, b);
        if (why != Refusal::none) return refused(why, [&] { return split_tet(m_, t, b).why; });
        pre_.take(m_, lis_.tags);
        const double vol = m_.volume6(t), sc = volume_scale(m_, t);
        lis_.reset_counts();
        const SplitTetResult r = split_tet(m_, t, b);
        require(r.ok(), "the predicate passed but split_tet refused: ", to_string(r.why));
        expect_notified(MeshOp::split_tet);
        check_counts(1, 4, 6, 3);
        require(r.tets[0] == t, "tets[0] is ", r.tets[0].v, ", not the parent ", t.v);
        children_.clear();
        for (int i = 0; i < 4; ++i) children_.push_back({r.tets[i], t, i, {false, false, false, false}});
        check_split(r.v, Edge{}, Edge{}, Vert{}, Vert{}, vol, sc);
        return Outcome::applied;
    }

    Outcome do_split_face(bool raw) {
        const Tet t = pick<Tet>(m_.tet_capacity(), raw);
        const int lf = in_.u8() & 3;
        const Eigen::Vector3d b = bary<3>();
        if (in_.exhausted()) return Outcome::ended;
        if (!raw && !t.valid()) return Outcome::skipped;
        const HalfFace h = t.valid() ? hf(t, lf) : HalfFace{};
        desc_ = str("split_face(h=", h.v, " [tet ", t.v, " lf ", lf, "], bary=", fmt_vec(b), ")");
        const Refusal why = can_split_face(m_, h, b);
        if (why != Refusal::none) return refused(why, [&] { return split_face(m_, h, b).why; });
        const HalfFace o = m_.opp(h);
        const int n = o.valid() ? 2 : 1;
        const std::array<HalfFace, 2> side{h, o};
        const auto fv = m_.hf_verts(h);
        std::array<std::array<int, 3>, 2> slot{};
        double vol = 0, sc = 0;
        for (int s = 0; s < n; ++s) {
            const Tet p = tet_of(side[s]);
            for (int j = 0; j < 3; ++j) slot[s][j] = m_.local_vert(p, fv[j]);
            vol += m_.volume6(p);
            sc += volume_scale(m_, p);
        }
        pre_.take(m_, lis_.tags);
        lis_.reset_counts();
        const SplitFaceResult r = split_face(m_, h, b);
        require(r.ok(), "the predicate passed but split_face refused: ", to_string(r.why));
        expect_notified(MeshOp::split_face);
        require(r.n_tets == 3 * n, "n_tets ", r.n_tets, ", expected ", 3 * n);
        if (n == 2)
            check_counts(1, 5, 8, 4);
        else
            check_counts(1, 4, 5, 2);
        children_.clear();
        for (int s = 0; s < n; ++s) {
            const Tet p = tet_of(side[s]);
            require(r.tets[3 * s] == p, "tets[", 3 * s, "] is ", r.tets[3 * s].v, ", not the parent ", p.v);
            std::array<bool, 4> vf{false, false, false, false};
            vf[lf_of(side[s])] = true;
            for (int j = 0; j < 3; ++j) children_.push_back({r.tets[3 * s + j], p, slot[s][j], vf});
        }
        check_split(r.v, Edge{}, Edge{}, Vert{}, Vert{}, vol, sc);
        return Outcome::applied;
    }

    Outcome do_split_edge(bool raw) {
        const Edge e = pick<Edge>(m_.edge_capacity(), raw);
        const double s = edge_param();
        if (in_.exhausted()) return Outcome::ended;
        if (!raw && !e.valid()) return Outcome::skipped;
        desc_ = str("split_edge(e=", e.v, ", s=", fmt(s), ")");
        const Refusal why = can_split_edge(m_, e, s);
        if (why != Refusal::none) return refused(why, [&] { return split_edge(m_, e, s).why; });
        const Vert a = m_.edge_v(e, 0), b = m_.edge_v(e, 1);
        desc_ = str("split_edge(e=", e.v, " [", a.v, " ", b.v, "], s=", fmt(s), ")");
        m_.edge_ring(e, ring_);
        const auto k = static_cast<int>(ring_.size());
        const bool open = !m_.tet_adj[4 * ring_.front().t.v + ring_.front().ld].valid();
        double vol = 0, sc = 0;
        for (const RingTet& rt : ring_) {
            vol += m_.volume6(rt.t);
            sc += volume_scale(m_, rt.t);
        }
        pre_.take(m_, lis_.tags);
        lis_.reset_counts();
        const SplitEdgeResult r = split_edge(m_, e, s);
        require(r.ok(), "the predicate passed but split_edge refused: ", to_string(r.why));
        expect_notified(MeshOp::split_edge);
        require(static_cast<int>(r.new_tets.size()) == k, r.new_tets.size(), " new tets for a ring of ", k);
        if (open)
            check_counts(1, 2 + k, 2 * k + 1, k);
        else
            check_counts(1, 1 + k, 2 * k, k);
        children_.clear();
        for (int i = 0; i < k; ++i) {
            const RingTet& rt = ring_[static_cast<std::size_t>(i)];
            std::array<bool, 4> vf{false, false, false, false};
            vf[rt.lc] = vf[rt.ld] = true;  // the faces containing a and b
            children_.push_back({rt.t, rt.t, rt.lb, vf});
            children_.push_back({r.new_tets[static_cast<std::size_t>(i)], rt.t, rt.la, vf});
        }
        check_split(r.v, e, r.upper, a, b, vol, sc);
        return Outcome::applied;
    }

    // ---- collapses ----

    /// Runs `commit` (a collapse of e moving `from`, by collapse_edge or remove_vertex) and checks it.
    template <class Commit>
    Outcome apply_collapse(Edge e, Vert from, Commit&& commit) {
        const Vert a = from, b = m_.edge_v(e, 0) == from ? m_.edge_v(e, 1) : m_.edge_v(e, 0);
        m_.edge_ring(e, ring_);
        const auto k = static_cast<int>(ring_.size());
        const bool open = !m_.tet_adj[4 * ring_.front().t.v + ring_.front().ld].valid();
        const bool flipped = m_.edge_v(e, 0) != a;
        const TagChannels& tg = lis_.tags;
        // glued faces: (y stationary, x moving) and the tag both must get
        struct Glue {
            HalfFace y, x;
            std::uint32_t tag;
        };
        std::vector<Glue> glue;
        for (const RingTet& rt : ring_) {
            const int sa = flipped ? rt.lb : rt.la, sb = flipped ? rt.la : rt.lb;
            const HalfFace x = m_.tet_adj[4 * rt.t.v + sb], y = m_.tet_adj[4 * rt.t.v + sa];
            const std::uint32_t ty = y.valid() ? tg.hf[y.v] : NONE, tx = x.valid() ? tg.hf[x.v] : NONE;
            glue.push_back({y, x, ty != NONE ? ty : tx});
        }
        // merged edges (a c) -> (b c) over the link vertices c
        struct Merge {
            Edge gone, kept;
            Vert c;
            std::uint32_t tag;
        };
        std::vector<Merge> merge;
        for (int i = 0; i < k + (open ? 1 : 0); ++i) {
            const Vert c = i < k ? m_.vert(ring_[static_cast<std::size_t>(i)].t, ring_[static_cast<std::size_t>(i)].lc)
                                 : m_.vert(ring_.back().t, ring_.back().ld);
            const Edge gone = m_.find_edge(a, c), kept = m_.find_edge(b, c);
            require(gone.valid() && kept.valid(), "link vertex ", c.v, " misses edge (", a.v, " ", c.v, ") or (", b.v,
                    " ", c.v, ")");
            const std::uint32_t tk = tg.edge[kept.v];
            merge.push_back({gone, kept, c, tk != NONE ? tk : tg.edge[gone.v]});
        }
        const bool interior = !m_.is_boundary(a);
        m_.vert_star(a, star_);
        if (rigid_charts_) {
            chart_sources(star_, true);
            chart_touched_.assign(star_.begin(), star_.end());
        }
        double vol = 0, sc = 0;
        if (interior)
            for (const Tet t : star_) {
                vol += m_.volume6(t);
                sc += volume_scale(m_, t);
            }
        pre_.take(m_, lis_.tags);
        lis_.reset_counts();
        const CollapseEdgeResult r = commit();
        require(r.ok(), "the predicate passed but the collapse refused: ", to_string(r.why));
        require(r.to == b, "collapsed onto ", r.to.v, ", expected ", b.v);
        expect_notified(MeshOp::collapse_edge);
        require(m_.last_delta().removed_vert == a && m_.last_delta().kept_vert == b, "the delta names ",
                m_.last_delta().removed_vert.v, " -> ", m_.last_delta().kept_vert.v);
        if (open)
            check_counts(-1, -(k + 2), -(2 * k + 1), -k);
        else
            check_counts(-1, -(k + 1), -(2 * k), -k);
        check_gens(false);
        // tets: the ring is gone, every other tet has b where it had a
        mark_.assign(m_.tet_capacity(), 0);
        for (const RingTet& rt : ring_) {
            require(!m_.alive(rt.t), "ring tet ", rt.t.v, " survived");
            mark_[rt.t.v] = 1;
        }
        exp_hf_ = pre_.tag_hf;
        for (const Glue& g : glue) {
            if (g.y.valid()) exp_hf_[g.y.v] = g.tag;
            if (g.x.valid()) exp_hf_[g.x.v] = g.tag;
        }
        double vol_after = 0;
        for (std::uint32_t i = 0; i < m_.tet_capacity(); ++i) {
            const Tet t{i};
            if (!pre_.alive(t) || mark_[i]) continue;
            require(m_.alive(t), "tet ", i, " outside the ring died");
            bool moved = false;
            for (int j = 0; j < 4; ++j) {
                const Vert old = pre_.tet_vert[4 * i + j];
                moved = moved || old == a;
                require(m_.vert(t, j) == (old == a ? b : old), "tet ", i, " corner ", j, " is ", m_.vert(t, j).v,
                        ", expected ", (old == a ? b : old).v);
            }
            if (moved) vol_after += m_.volume6(t);
            require(tg.tet[i] == pre_.tag_tet[i], "tags: tet ", i, " tag ", tag_str(pre_.tag_tet[i]), " -> ",
                    tag_str(tg.tet[i]));
            for (int lf = 0; lf < 4; ++lf) {
                const std::uint32_t h = 4 * i + lf;
                require(tg.hf[h] == exp_hf_[h], "tags: half-face ", h, " (tet ", i, " lf ", lf, ") has ",
                        tag_str(tg.hf[h]), ", expected ", tag_str(exp_hf_[h]), " (was ", tag_str(pre_.tag_hf[h]), ")");
            }
        }
        if (interior) check_volume("interior collapse: star(from)", vol, vol_after, sc);
        // edges: e and every (a c) gone, (b c) merged, every other (a x) now (b x)
        require(!m_.alive(e), "collapsed edge ", e.v, " survived");
        for (const Merge& mg : merge) {
            require(!m_.alive(mg.gone), "merged edge ", mg.gone.v, " (", a.v, " ", mg.c.v, ") survived");
            require(m_.alive(mg.kept) && ((m_.edge_v(mg.kept, 0) == b && m_.edge_v(mg.kept, 1) == mg.c) ||
                                          (m_.edge_v(mg.kept, 0) == mg.c && m_.edge_v(mg.kept, 1) == b)),
                    "kept edge ", mg.kept.v, " is not (", b.v, " ", mg.c.v, ")");
            require(tg.edge[mg.kept.v] == mg.tag, "tags: kept edge ", mg.kept.v, " (", b.v, " ", mg.c.v, ") has ",
                    tag_str(tg.edge[mg.kept.v]), ", expected ", tag_str(mg.tag), " (it had ",
                    tag_str(pre_.tag_edge[mg.kept.v]), ", the merged edge ", tag_str(pre_.tag_edge[mg.gone.v]), ")");
        }
        for (std::uint32_t i = 0; i < m_.edge_capacity(); ++i) {
            const Edge x{i};
            if (!pre_.alive(x) || !m_.alive(x)) continue;
            bool merged = false;
            for (const Merge& mg : merge) merged = merged || mg.kept == x;
            if (merged) continue;
            for (int j = 0; j < 2; ++j) {
                const Vert old = pre_.edge_vert[2 * i + j];
                require(m_.edge_v(x, j) == (old == a ? b : old), "edge ", i, " end ", j, " is ", m_.edge_v(x, j).v,
                        ", expected ", (old == a ? b : old).v);
            }
            require(tg.edge[i] == pre_.tag_edge[i], "tags: edge ", i, " tag ", tag_str(pre_.tag_edge[i]), " -> ",
                    tag_str(tg.edge[i]));
        }
        require(!m_.alive(a), "vertex ", a.v, " survived its collapse");
        for (std::uint32_t i = 0; i < m_.vert_capacity(); ++i)
            if (Vert{i} != a && pre_.alive(Vert{i}))
                require(m_.alive(Vert{i}) && tg.vert[i] == pre_.tag_vert[i], "vertex ", i, " died or its tag ",
                        tag_str(pre_.tag_vert[i]), " changed to ", tag_str(tg.vert[i]));
        return Outcome::applied;
    }

    Outcome do_collapse(bool raw) {
        const Edge e = pick<Edge>(m_.edge_capacity(), raw);
        const std::uint8_t which = in_.u8();
        // 1 in 32: `from` is any vertex (usually not on e: refused as a dead element)
        const Vert any = which < 8 ? pick<Vert>(m_.vert_capacity(), which < 2) : Vert{};
        if (in_.exhausted()) return Outcome::ended;
        if (!raw && !e.valid()) return Outcome::skipped;
        const Vert from = which < 8 ? any : m_.alive(e) ? m_.edge_v(e, which & 1) : Vert{};
        desc_ =
            str("collapse_edge(e=", e.v, m_.alive(e) ? str(" [", m_.edge_v(e, 0).v, " ", m_.edge_v(e, 1).v, "]") : "",
                ", from=", from.v, lis_.veto ? ", vetoed" : "", ")");
        lis_.reset_counts();
        const Refusal why = can_collapse_edge(m_, e, from);
        // the veto is asked last, and only when the mesh's own checks passed
        const int want_asks = why == Refusal::none || why == Refusal::vetoed ? 1 : 0;
        require(lis_.n_allow == want_asks, "allow_collapse asked ", lis_.n_allow, " times for a '", to_string(why),
                "'");
        require(why != Refusal::none || !lis_.veto, "the listener vetoed, yet the predicate passed");
        require(why != Refusal::vetoed || lis_.veto, "refused as vetoed without a veto");
        if (why != Refusal::none) return refused(why, [&] { return collapse_edge(m_, e, from).why; });
        return apply_collapse(e, from, [&] { return collapse_edge(m_, e, from); });
    }

    Outcome do_remove_vertex(bool raw) {
        const Vert v = pick<Vert>(m_.vert_capacity(), raw);
        if (in_.exhausted()) return Outcome::ended;
        if (!raw && !v.valid()) return Outcome::skipped;
        desc_ = str("remove_vertex(v=", v.v, lis_.veto ? ", vetoed" : "", ")");
        // The predicate: the first edge of v, in star order, whose collapse is allowed.
        Refusal why = Refusal::dead_element;
        Edge chosen;
        if (m_.alive(v)) {
            m_.vert_star(v, star_);
            cand_.clear();
            for (const Tet t : star_) {
                const int lv = m_.local_vert(t, v);
                for (int c = 0; c < 4; ++c)
                    if (c != lv) {
                        const Edge x = m_.edge(t, edge_of[lv][c]);
                        if (std::find(cand_.begin(), cand_.end(), x) == cand_.end()) cand_.push_back(x);
                    }
            }
            for (const Edge x : cand_) {
                why = can_collapse_edge(m_, x, v);
                if (why == Refusal::none) {
                    chosen = x;
                    break;
                }
            }
        }
        if (why != Refusal::none) return refused(why, [&] { return remove_vertex(m_, v).why; });
        desc_ = str("remove_vertex(v=", v.v, ") = collapse_edge(e=", chosen.v, " [", m_.edge_v(chosen, 0).v, " ",
                    m_.edge_v(chosen, 1).v, "], from=", v.v, ")");
        return apply_collapse(chosen, v, [&] { return remove_vertex(m_, v); });
    }

    // ---- compact ----

    Outcome do_compact() {
        desc_ = "compact()";
        const TetMesh old = m_;
        const TagChannels old_tags = lis_.tags;
        const std::uint32_t nf = m_.n_faces();
        lis_.reset_counts();
        const Compaction c = m_.compact();
        if (rigid_charts_) {
            chart_err_new_.assign(m_.tet_capacity(), 0.0);
            for (std::size_t i = 0; i < c.tet.size(); ++i)
                if (c.tet[i].valid()) chart_err_new_[c.tet[i].v] = chart_err_[i];
            chart_err_.swap(chart_err_new_);
        }
        require(lis_.n_compact == 1 && lis_.n_change == 0, "the listener got ", lis_.n_compact, " on_compact and ",
                lis_.n_change, " on_change calls, expected 1 and 0");
        require(m_.n_tets() == old.n_tets() && m_.n_edges() == old.n_edges() && m_.n_verts() == old.n_verts() &&
                    m_.n_faces() == nf,
                "counts changed");
        require(m_.tet_capacity() == m_.n_tets() && m_.edge_capacity() == m_.n_edges() &&
                    m_.vert_capacity() == m_.n_verts(),
                "capacities ", m_.tet_capacity(), "/", m_.edge_capacity(), "/", m_.vert_capacity(),
                " are not the counts");
        require(!m_.tet_free.valid() && !m_.edge_free.valid() && !m_.vert_free.valid(), "free lists not empty");
        auto check_map = [&](const char* kind, const auto& map, std::uint32_t old_cap, std::uint32_t n, auto old_alive,
                             const std::vector<std::uint32_t>& gen) {
            require(map.size() == old_cap, kind, " map has ", map.size(), " entries for capacity ", old_cap);
            std::vector<char> hit(n, 0);
            for (std::uint32_t i = 0; i < old_cap; ++i) {
                const auto x = map[i];
                if (!old_alive(i)) {
                    require(!x.valid(), kind, " ", i, " was dead but maps to ", x.v);
                    continue;
                }
                require(x.valid() && x.v < n && !hit[x.v], kind, " ", i, " maps to ", x.v, " (not a fresh id below ", n,
                        ")");
                hit[x.v] = 1;
            }
            for (std::uint32_t i = 0; i < n; ++i)
                require(gen[i] == 0, kind, " ", i, ": generation ", gen[i], " after compact");
        };
        check_map(
            "tet", c.tet, old.tet_capacity(), m_.n_tets(), [&](std::uint32_t i) { return old.alive(Tet{i}); },
            m_.tet_gen);
        check_map(
            "edge", c.edge, old.edge_capacity(), m_.n_edges(), [&](std::uint32_t i) { return old.alive(Edge{i}); },
            m_.edge_gen);
        check_map(
            "vert", c.vert, old.vert_capacity(), m_.n_verts(), [&](std::uint32_t i) { return old.alive(Vert{i}); },
            m_.vert_gen);
        auto map_hf = [&](HalfFace h) { return h.valid() ? c.half_face(h) : HalfFace{}; };
        const TagChannels& tg = lis_.tags;
        for (std::uint32_t i = 0; i < old.tet_capacity(); ++i) {
            if (!old.alive(Tet{i})) continue;
            const std::uint32_t n = c.tet[i].v;
            for (int j = 0; j < 4; ++j) {
                require(m_.tet_vert[4 * n + j] == c.vert[old.tet_vert[4 * i + j].v] &&
                            m_.tet_adj[4 * n + j] == map_hf(old.tet_adj[4 * i + j]) &&
                            std::memcmp(m_.tet_uvw[4 * n + j].data(), old.tet_uvw[4 * i + j].data(), sizeof(Vec3)) == 0,
                        "tet ", i, " -> ", n, " corner/face ", j, " not carried over");
                require(tg.hf[4 * n + j] == old_tags.hf[4 * i + j], "tags: half-face ", 4 * i + j, " -> ", 4 * n + j,
                        ": ", tag_str(old_tags.hf[4 * i + j]), " -> ", tag_str(tg.hf[4 * n + j]));
            }
            for (int k = 0; k < 6; ++k)
                require(m_.tet_edge[6 * n + k] == c.edge[old.tet_edge[6 * i + k].v], "tet ", i, " -> ", n, " edge ", k,
                        " not carried over");
            require(tg.tet[n] == old_tags.tet[i], "tags: tet ", i, " -> ", n, ": ", tag_str(old_tags.tet[i]), " -> ",
                    tag_str(tg.tet[n]));
        }
        for (std::uint32_t i = 0; i < old.edge_capacity(); ++i) {
            if (!old.alive(Edge{i})) continue;
            const std::uint32_t n = c.edge[i].v;
            require(m_.edge_vert[2 * n] == c.vert[old.edge_vert[2 * i].v] &&
                        m_.edge_vert[2 * n + 1] == c.vert[old.edge_vert[2 * i + 1].v] &&
                        m_.edge_hf[n] == map_hf(old.edge_hf[i]),
                    "edge ", i, " -> ", n, " not carried over");
            require(tg.edge[n] == old_tags.edge[i], "tags: edge ", i, " -> ", n, ": ", tag_str(old_tags.edge[i]),
                    " -> ", tag_str(tg.edge[n]));
        }
        for (std::uint32_t i = 0; i < old.vert_capacity(); ++i) {
            if (!old.alive(Vert{i})) continue;
            const std::uint32_t n = c.vert[i].v;
            require(std::memcmp(m_.vert_pos[n].data(), old.vert_pos[i].data(), sizeof(Vec3)) == 0 &&
                        m_.vert_hf[n] == map_hf(old.vert_hf[i]),
                    "vertex ", i, " -> ", n, " not carried over");
            require(tg.vert[n] == old_tags.vert[i], "tags: vertex ", i, " -> ", n, ": ", tag_str(old_tags.vert[i]),
                    " -> ", tag_str(tg.vert[n]));
        }
        return Outcome::applied;
    }
};

}  // namespace

void assign_rigid_charts(TetMesh& m, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
        if (m.alive(Tet{t})) {
            const RigidChart& c = rigid_charts[rng() % rigid_charts.size()];
            for (int i = 0; i < 4; ++i) m.tet_uvw[4 * t + i] = c(m.pos(m.vert(Tet{t}, i)));
        }
}

RunStats run_ops(TetMesh& m, ByteSource& in, const RunOptions& opt) {
    return Fuzzer(m, in, opt).run();
}

RunStats fuzz_one_input(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return {};
    std::string name;
    TetMesh m = start_mesh(data[0], &name);
    if (data[0] & 16u) {
        assign_rigid_charts(m, data[0]);
        name += ", rigid charts";
    }
    ByteSource in(std::span<const std::uint8_t>(data + 1, size - 1));
    RunStats st = run_ops(m, in);
    if (st.failed) st.message = str(name, ": ", st.message);
    return st;
}

}  // namespace hexc::fuzz
