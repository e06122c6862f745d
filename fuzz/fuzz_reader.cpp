/// fuzz_reader: the libFuzzer entry over the .hexex reader (io/hexex.hpp) and, without HEXC_LIBFUZZER, its
/// seeded mutation driver:
///
///   fuzz_reader --seed S --cases N [--case I] [--print] [--emit DIR]
///       N cases, case i driven by bytes from std::mt19937_64(S * 1000003 + i): a small valid file made in
///       memory (a Kuhn grid of 6 or 48 tets, or two tets; per-tet rotated charts with decimal, dyadic,
///       non-canonical and long rationals; walls with random orientation and dist; features; blank lines,
///       tabs, CRLF), then 0-5 random mutations: delete/duplicate/swap/insert lines, change a count, replace
///       a token (negative, huge or out-of-range indices, nan, inf, 1e999, 1/0, long rationals, garbage),
///       delete/duplicate/swap tokens, flip/insert/delete bytes, truncate. --case I runs case I alone,
///       --print prints each input, --emit DIR writes the unmutated files (a libFuzzer seed corpus).
///   fuzz_reader --corpus DIR
///       every file of DIR (sorted by name) through the libFuzzer entry's check.
///
/// The property, for every input: parse_hexex either throws ParseError — whose what() starts with the file
/// name and whose line lies within the input (or one past it), the same with ReadOptions::keep_exact off —
/// or returns a model that passes check_topology, that write_hexex accepts, whose text parses back to the
/// same model (mesh, exact parameters, walls, features) and is byte-stable, and whose doubles equal those of
/// a keep_exact-off read. Anything else (another exception, a crash, a hang) is a failure.
///
/// Ends with "<passed> passed, <failed> failed"; a failure prints the case, the reason and a replay command
/// and exits 1.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <string>
#include <string_view>
#include <typeinfo>

#include "check/check_topology.hpp"
#include "core/str.hpp"
#include "io/hexex.hpp"

namespace {

using namespace hexc;

struct Outcome {
    bool accepted = false;
    std::string failure;    ///< empty: the property held
    std::string rejection;  ///< the ParseError's message, when rejected
};

std::string to_text(const io::HexexModel& m) {
    std::ostringstream os;
    io::write_hexex(os, m);
    return os.str();
}

/// The first field in which two models differ, or "".
std::string first_difference(const io::HexexModel& a, const io::HexexModel& b) {
    const TetMesh &x = a.mesh, &y = b.mesh;
    if (x.vert_pos != y.vert_pos) return "vertex positions";
    if (x.tet_vert != y.tet_vert) return "tet vertices";
    if (x.tet_adj != y.tet_adj) return "tet adjacency";
    if (x.tet_edge != y.tet_edge || x.edge_vert != y.edge_vert) return "edges";
    if (x.tet_uvw != y.tet_uvw) return "parameters (doubles)";
    if (a.exact_uvw != b.exact_uvw) return "exact parameters";
    if (a.has_walls != b.has_walls || a.walls != b.walls) return "walls";
    if (a.wall_hf != b.wall_hf) return "wall half-faces";
    if (a.wall_dist != b.wall_dist) return "wall dists";
    if (a.feature_verts != b.feature_verts) return "feature vertices";
    if (a.feature_edges != b.feature_edges) return "feature edges";
    if (a.feature_faces != b.feature_faces) return "feature faces";
    return "";
}

std::size_t n_lines(std::string_view text) {
    std::size_t n = 1;
    for (const char c : text) n += c == '\n';
    return n;
}

/// The rejection must be a well-formed ParseError.
std::string check_rejection(const io::ParseError& e, std::string_view text) {
    const std::string w = e.what();
    if (w.rfind("fuzz:", 0) != 0) return "ParseError without the file name: " + w;
    if (e.line > n_lines(text) + 1) return str("ParseError names line ", e.line, " of ", n_lines(text), ": ", w);
    return "";
}

/// The property of the file comment, on one input. Cost: two parses, two writes, one check_topology.
Outcome check_input(std::string_view text) {
    Outcome o;
    io::HexexModel m;
    try {
        m = io::parse_hexex(text, "fuzz");
    } catch (const io::ParseError& e) {
        o.rejection = e.what();
        o.failure = check_rejection(e, text);
        if (!o.failure.empty()) return o;
        try {
            static_cast<void>(io::parse_hexex(text, "fuzz", {.keep_exact = false}));
            o.failure = str("rejected with exact values kept (", e.what(), ") but accepted without");
        } catch (const io::ParseError& e2) {
            if (std::string(e2.what()) != e.what())
                o.failure = str("the keep_exact-off read fails differently: '", e2.what(), "' vs '", e.what(), "'");
        } catch (const std::exception& e2) {
            o.failure = str("keep_exact off: not a ParseError: ", typeid(e2).name(), ": ", e2.what());
        }
        return o;
    } catch (const std::exception& e) {
        o.failure = str("not a ParseError: ", typeid(e).name(), ": ", e.what());
        return o;
    }
    o.accepted = true;
    const auto fail = [&o](std::string why) {
        o.failure = std::move(why);
        return o;
    };
    try {
        const auto v = check_topology(m.mesh);
        if (!v.empty()) return fail("accepted a mesh that fails check_topology: " + first_violation(v));
        std::string s1;
        try {
            s1 = to_text(m);
        } catch (const std::exception& e) {
            return fail(str("write_hexex refused an accepted model: ", e.what()));
        }
        io::HexexModel b;
        try {
            b = io::parse_hexex(s1, "rewritten");
        } catch (const std::exception& e) {
            return fail(str("our own output does not read back: ", e.what()));
        }
        if (const std::string d = first_difference(m, b); !d.empty()) return fail("write -> parse changed the " + d);
        if (to_text(b) != s1) return fail("write(parse(write(m))) != write(m)");
        const io::HexexModel d = io::parse_hexex(text, "fuzz", {.keep_exact = false});
        if (d.mesh.tet_uvw != m.mesh.tet_uvw || d.walls != m.walls || d.feature_faces != m.feature_faces)
            return fail("the keep_exact-off read differs");
    } catch (const std::exception& e) {
        o.failure = str("exception after a successful read: ", typeid(e).name(), ": ", e.what());
    }
    return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const Outcome o = check_input(std::string_view(reinterpret_cast<const char*>(data), size));
    if (!o.failure.empty()) {
        std::fprintf(stderr, "fuzz_reader: %s\n", o.failure.c_str());
        std::abort();
    }
    return 0;
}

#ifndef HEXC_LIBFUZZER

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <vector>

#include "byte_source.hpp"
#include "corpus.hpp"
#include "core/predicates.hpp"

namespace {

using fuzz::ByteSource;

// ---- valid seed files ----------------------------------------------------------------------------------

/// The 24 rotations of the cube as signed permutations: axis i of the image is sign[i] * x[perm[i]].
struct Rot {
    std::array<int, 3> perm, sign;
};
std::vector<Rot> rotations() {
    std::vector<Rot> out;
    std::array<int, 3> p{0, 1, 2};
    do {
        const int inv = (p[0] > p[1]) + (p[0] > p[2]) + (p[1] > p[2]);
        for (int s = 0; s < 8; ++s) {
            const std::array<int, 3> sg{s & 1 ? -1 : 1, s & 2 ? -1 : 1, s & 4 ? -1 : 1};
            if ((inv % 2 ? -1 : 1) * sg[0] * sg[1] * sg[2] == 1) out.push_back({p, sg});
        }
    } while (std::next_permutation(p.begin(), p.end()));
    return out;
}

/// A random positive rational: small, dyadic, long (up to ~60 digits), or not a double.
mpq_class random_rational(ByteSource& in, bool positive) {
    mpq_class q;
    switch (in.below(5)) {
        case 0:
            q = mpq_class(1 + in.below(9), 1 + in.below(9));
            break;
        case 1:
            q = mpq_class(mpz_class(1 + in.below(1000)), mpz_class(1) << in.below(60));
            break;
        case 2: {
            mpz_class n = 1 + in.below(1000), d = 1 + in.below(1000);
            for (std::uint32_t i = in.below(6); i > 0; --i) n = n * 1000003 + in.u32(), d = d * 999983 + in.u32();
            q = mpq_class(n, d);
            break;
        }
        case 3:
            q = mpq_class(1) + mpq_class(mpz_class(1), mpz_class(1) << (54 + in.below(200)));
            break;
        default:
            q = mpq_class(in.below(4) + 1);
            break;
    }
    q.canonicalize();
    if (!positive && in.below(2)) q = -q;
    return q;
}

/// A parameter token for q: its double as a decimal when exact, else (or sometimes anyway) the canonical
/// or a non-canonical rational.
std::string param_token(ByteSource& in, const mpq_class& q) {
    const double d = io::nearest_double(q);
    const std::uint32_t r = in.below(8);
    if (io::equals_double(q, d) && r < 5) {
        char buf[32];
        const auto res = std::to_chars(buf, buf + sizeof buf, d);
        return std::string(buf, res.ptr);
    }
    if (r == 7) {
        const mpz_class k = 1 + in.below(30);
        return mpz_class(q.get_num() * k).get_str() + "/" + mpz_class(q.get_den() * k).get_str();
    }
    return q.get_num().get_str() + "/" + q.get_den().get_str();
}

struct Style {
    bool crlf = false, tabs = false, blank_lines = false;
};

void end_line(std::string& s, const Style& st, ByteSource& in) {
    s += st.crlf ? "\r\n" : "\n";
    if (st.blank_lines && in.below(8) == 0) s += st.crlf ? "\r\n" : "\n";
}

std::string sep(const Style& st, ByteSource& in) {
    if (st.tabs && in.below(3) == 0) return "\t";
    return in.below(6) == 0 ? "  " : " ";
}

/// A valid .hexex: a Kuhn grid of n^3 cubes (6 tets each; n = 1 or 2) or two tets, jittered positions,
/// per-tet charts R_t (s x + c_t) with random rotations R_t, scale s and shifts c_t, walls (every
/// boundary face and some interior ones, random orientation and dist) and features, each section optional.
std::string make_seed(ByteSource& in) {
    static const std::vector<Rot> rots = rotations();
    std::vector<Vec3> pos;
    std::vector<std::array<std::uint32_t, 4>> tets;
    const std::uint32_t kind = in.below(3);
    if (kind == 2) {
        pos = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 1)};
        tets = {{0, 1, 2, 3}, {1, 2, 3, 4}};
    } else {
        const int n = 1 + static_cast<int>(kind), n1 = n + 1;
        const double h = 1.0 / (1 + in.below(4));
        for (int z = 0; z < n1; ++z)
            for (int y = 0; y < n1; ++y)
                for (int x = 0; x < n1; ++x) {
                    Vec3 p(x * h, y * h, z * h);
                    if (in.below(2))
                        for (int k = 0; k < 3; ++k) p[k] += h * 0.01 * (static_cast<double>(in.below(200)) - 100) / 100;
                    pos.push_back(p);
                }
        const auto id = [&](int x, int y, int z) { return static_cast<std::uint32_t>(x + n1 * (y + n1 * z)); };
        std::array<int, 3> perm{0, 1, 2};
        for (int z = 0; z < n; ++z)
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    perm = {0, 1, 2};
                    do {
                        std::array<int, 3> c{x, y, z};
                        std::array<std::uint32_t, 4> t;
                        t[0] = id(c[0], c[1], c[2]);
                        for (int i = 0; i < 3; ++i) {
                            ++c[static_cast<std::size_t>(perm[static_cast<std::size_t>(i)])];
                            t[static_cast<std::size_t>(i + 1)] = id(c[0], c[1], c[2]);
                        }
                        if (orient3d(pos[t[0]], pos[t[1]], pos[t[2]], pos[t[3]]) < 0) std::swap(t[2], t[3]);
                        tets.push_back(t);
                    } while (std::next_permutation(perm.begin(), perm.end()));
                }
    }
    const TetMesh m = TetMesh::from_arrays(pos, tets);
    Style st;
    st.crlf = in.below(8) == 0;
    st.tabs = in.below(4) == 0;
    st.blank_lines = in.below(6) == 0;

    std::string s = std::to_string(pos.size());
    end_line(s, st, in);
    for (const Vec3& p : pos) {
        for (int k = 0; k < 3; ++k) {
            char buf[32];
            const auto r = std::to_chars(buf, buf + sizeof buf, p[k]);
            s += std::string(buf, r.ptr);
            if (k < 2) s += sep(st, in);
        }
        end_line(s, st, in);
    }
    s += std::to_string(tets.size());
    end_line(s, st, in);
    const mpq_class scale = random_rational(in, true);
    for (std::uint32_t t = 0; t < m.n_tets(); ++t) {
        const Rot& r = rots[in.below(24)];
        const std::array<mpq_class, 3> shift{random_rational(in, false), random_rational(in, false),
                                             in.below(2) ? mpq_class(0) : random_rational(in, false)};
        for (int i = 0; i < 4; ++i) s += std::to_string(m.vert(Tet{t}, i).v) + sep(st, in);
        for (int i = 0; i < 4; ++i) {
            const Vec3& p = m.pos(m.vert(Tet{t}, i));
            for (std::size_t k = 0; k < 3; ++k) {
                const mpq_class u = r.sign[k] * scale * mpq_class(p[r.perm[k]]) + shift[k];
                s += param_token(in, u);
                if (i < 3 || k < 2) s += sep(st, in);
            }
        }
        end_line(s, st, in);
    }
    // Walls: every boundary face, some interior ones (once), in random cyclic order and orientation.
    std::vector<std::array<Vert, 3>> walls, faces;
    for (std::uint32_t h = 0; h < 4 * m.n_tets(); ++h) {
        const HalfFace hh{h};
        if (!m.is_boundary(hh) && m.opp(hh).v < h) continue;
        faces.push_back(m.hf_verts(hh));
        if (m.is_boundary(hh) || in.below(3) == 0) walls.push_back(m.hf_verts(hh));
    }
    const auto shuffle_tri = [&](std::array<Vert, 3> f) {
        std::rotate(f.begin(), f.begin() + in.below(3), f.end());
        if (in.below(2)) std::swap(f[1], f[2]);
        return f;
    };
    const auto tri = [&](const std::array<Vert, 3>& f) {
        return std::to_string(f[0].v) + sep(st, in) + std::to_string(f[1].v) + sep(st, in) + std::to_string(f[2].v);
    };
    const bool with_walls = in.below(5) != 0, with_features = in.below(4) != 0;
    if (with_walls) {
        const bool none = in.below(10) == 0;
        s += std::to_string(none ? 0 : walls.size());
        end_line(s, st, in);
        static const char* const dists[] = {
            "0", "0.5", "1.5", "21.632673263549805", "1e30", "3.4028235e38", "1e39", "-2.5", "1e-50", "7"};
        for (std::size_t w = 0; !none && w < walls.size(); ++w) {
            s += tri(shuffle_tri(walls[w])) + sep(st, in) + dists[in.below(10)];
            end_line(s, st, in);
        }
    }
    if (with_features) {
        std::vector<std::uint32_t> fv;
        for (std::uint32_t i = in.below(4); i > 0; --i) fv.push_back(in.below(m.n_verts()));
        std::vector<std::array<Vert, 2>> fe;
        for (std::uint32_t i = in.below(6); i > 0; --i) {
            const Edge e{in.below(m.n_edges())};
            fe.push_back({m.edge_v(e, in.below(2)), m.edge_v(e, 0)});
            if (fe.back()[0] == fe.back()[1]) fe.back()[1] = m.edge_v(e, 1);
        }
        std::vector<std::array<Vert, 3>> ff;
        for (std::uint32_t i = in.below(6); i > 0; --i)
            ff.push_back(shuffle_tri(faces[in.below(static_cast<std::uint32_t>(faces.size()))]));
        s += std::to_string(fv.size()) + sep(st, in) + std::to_string(fe.size()) + sep(st, in) +
             std::to_string(ff.size());
        end_line(s, st, in);
        for (const std::uint32_t v : fv) s += std::to_string(v), end_line(s, st, in);
        for (const auto& e : fe)
            s += std::to_string(e[0].v) + sep(st, in) + std::to_string(e[1].v), end_line(s, st, in);
        for (const auto& f : ff) s += tri(f), end_line(s, st, in);
    }
    if (in.below(10) == 0 && !s.empty() && s.back() == '\n') s.pop_back();  // no final newline
    return s;
}

// ---- mutations -------------------------------------------------------------------------------------------

std::vector<std::string> split_lines(const std::string& s) {
    std::vector<std::string> out;
    std::size_t b = 0;
    for (std::size_t i = 0; i <= s.size(); ++i)
        if (i == s.size() || s[i] == '\n') {
            out.push_back(s.substr(b, i - b));
            b = i + 1;
        }
    return out;
}

std::string join_lines(const std::vector<std::string>& l) {
    std::string s;
    for (std::size_t i = 0; i < l.size(); ++i) s += l[i] + (i + 1 < l.size() ? "\n" : "");
    return s;
}

std::vector<std::string> split_tokens(const std::string& line) {
    std::vector<std::string> out;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
        const std::size_t b = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
        if (i > b) out.push_back(line.substr(b, i - b));
    }
    return out;
}

std::string join_tokens(const std::vector<std::string>& t) {
    std::string s;
    for (std::size_t i = 0; i < t.size(); ++i) s += (i ? " " : "") + t[i];
    return s;
}

std::string long_digits(ByteSource& in, std::uint32_t n) {
    std::string s(1, static_cast<char>('1' + in.below(9)));
    while (s.size() < n) s += static_cast<char>('0' + in.below(10));
    return s;
}

/// A hostile replacement for a token.
std::string evil_token(ByteSource& in, const std::string& old) {
    std::uint64_t v = 0;
    const bool is_int = std::from_chars(old.data(), old.data() + old.size(), v).ec == std::errc() && !old.empty();
    switch (in.below(24)) {
        case 0:
            return "-1";
        case 1:
            return "4294967295";
        case 2:
            return "4294967296";
        case 3:
            return "99999999999999999999999";
        case 4:
            return "0";
        case 5:
            return is_int ? std::to_string(v + 1) : "1";
        case 6:
            return is_int && v > 0 ? std::to_string(v - 1) : "-0";
        case 7:
            return is_int ? std::to_string(v * 2 + in.below(5)) : "2";
        case 8:
            return "nan";
        case 9:
            return in.below(2) ? "inf" : "-inf";
        case 10:
            return in.below(2) ? "1e999" : "-1e-999";
        case 11:
            return "1/0";
        case 12:
            return in.below(2) ? "0/0" : "-0/5";
        case 13:
            return long_digits(in, 20 + in.below(400)) + "/" + long_digits(in, 1 + in.below(400));
        case 14:
            return "1" + std::string(in.below(2) ? 330 : 20, '0') + "/3";
        case 15:
            return "1/" + long_digits(in, 320 + in.below(40));
        case 16:
            return in.below(2) ? "1//2" : "+1/2";
        case 17:
            return in.below(2) ? "1.5" : "0x1p3";
        case 18:
            return in.below(2) ? "-" : "/";
        case 19:
            return std::string(1, static_cast<char>(in.u8()));
        case 20:
            return in.below(2) ? "1e-320" : "4.9e-324";
        case 21:
            return "-" + long_digits(in, 1 + in.below(30)) + "/" + long_digits(in, 1 + in.below(30));
        case 22:
            return old + old;
        default:
            return "junk";
    }
}

/// One random mutation of s.
void mutate(ByteSource& in, std::string& s) {
    std::vector<std::string> lines = split_lines(s);
    const auto line_index = [&] {
        return in.below(static_cast<std::uint32_t>(std::max<std::size_t>(1, lines.size())));
    };
    switch (in.below(13)) {
        case 0:  // delete a line
            if (!lines.empty()) lines.erase(lines.begin() + line_index());
            break;
        case 1: {  // duplicate a line
            if (lines.empty()) break;
            const std::uint32_t i = line_index();
            lines.insert(lines.begin() + i, lines[i]);
            break;
        }
        case 2: {  // swap two lines
            if (lines.empty()) break;
            std::swap(lines[line_index()], lines[line_index()]);
            break;
        }
        case 3: {  // insert a line copied from elsewhere, or garbage
            const std::uint32_t i = line_index();
            lines.insert(lines.begin() + i, in.below(2) && !lines.empty() ? lines[line_index()] : evil_token(in, ""));
            break;
        }
        case 4: {  // change a count line (the first numbers of each section)
            const std::uint32_t i = in.below(2) || lines.empty() ? 0 : line_index();
            if (i >= lines.size()) break;
            std::vector<std::string> t = split_tokens(lines[i]);
            if (t.empty()) break;
            const std::size_t k = in.below(static_cast<std::uint32_t>(t.size()));
            t[k] = evil_token(in, t[k]);
            lines[i] = join_tokens(t);
            break;
        }
        case 5:
        case 6: {  // replace a token
            if (lines.empty()) break;
            const std::uint32_t i = line_index();
            std::vector<std::string> t = split_tokens(lines[i]);
            if (t.empty()) break;
            const std::size_t k = in.below(static_cast<std::uint32_t>(t.size()));
            t[k] = evil_token(in, t[k]);
            lines[i] = join_tokens(t);
            break;
        }
        case 7: {  // delete, duplicate or swap tokens
            if (lines.empty()) break;
            const std::uint32_t i = line_index();
            std::vector<std::string> t = split_tokens(lines[i]);
            if (t.empty()) break;
            const std::size_t k = in.below(static_cast<std::uint32_t>(t.size()));
            const std::uint32_t op = in.below(3);
            if (op == 0)
                t.erase(t.begin() + static_cast<std::ptrdiff_t>(k));
            else if (op == 1)
                t.insert(t.begin() + static_cast<std::ptrdiff_t>(k), t[k]);
            else
                std::swap(t[k], t[in.below(static_cast<std::uint32_t>(t.size()))]);
            lines[i] = join_tokens(t);
            break;
        }
        case 8: {  // move a section boundary: join two lines or split one
            if (lines.size() < 2) break;
            const std::uint32_t i = in.below(static_cast<std::uint32_t>(lines.size() - 1));
            if (in.below(2)) {
                lines[i] += " " + lines[i + 1];
                lines.erase(lines.begin() + i + 1);
            } else if (const auto sp = lines[i].find(' '); sp != std::string::npos) {
                lines.insert(lines.begin() + i + 1, lines[i].substr(sp + 1));
                lines[i].resize(sp);
            }
            break;
        }
        default:
            break;
    }
    s = join_lines(lines);
    switch (in.below(8)) {  // byte-level, half of the time
        case 0:
            if (!s.empty()) s[in.below(static_cast<std::uint32_t>(s.size()))] ^= static_cast<char>(1u << in.below(8));
            break;
        case 1: {
            static const char bytes[] = {'\0', '\r', '\t', '/', '-', '.', 'e', '0', '9', ' ', '\n', '\x7f'};
            s.insert(s.begin() + in.below(static_cast<std::uint32_t>(s.size() + 1)), bytes[in.below(sizeof bytes)]);
            break;
        }
        case 2:
            if (!s.empty()) s.erase(s.begin() + in.below(static_cast<std::uint32_t>(s.size())));
            break;
        case 3:
            if (in.below(4) == 0) s.resize(in.below(static_cast<std::uint32_t>(s.size() + 1)));  // truncate
            break;
        default:
            break;
    }
}

// ---- the driver ------------------------------------------------------------------------------------------

struct Args {
    std::uint64_t seed = 1, cases = 1000, only = ~std::uint64_t{0};
    bool seeded = false, print = false, stats = false;
    std::string corpus, emit;
};

[[noreturn]] void usage(const std::string& why) {
    std::cerr << "fuzz_reader: " << why << "\n"
              << "usage: fuzz_reader --seed S --cases N [--case I] [--print] [--stats] [--emit DIR]\n"
              << "       fuzz_reader --corpus DIR\n";
    std::exit(2);
}

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string_view k = argv[i];
        if (k == "--print" || k == "--stats") {
            (k == "--print" ? a.print : a.stats) = true;
            continue;
        }
        if (i + 1 >= argc) usage(std::string("missing value for ") + argv[i]);
        const std::string v = argv[++i];
        try {
            if (k == "--seed") {
                a.seed = std::stoull(v);
                a.seeded = true;
            } else if (k == "--cases") {
                a.cases = std::stoull(v);
                a.seeded = true;
            } else if (k == "--case") {
                a.only = std::stoull(v);
                a.seeded = true;
            } else if (k == "--corpus") {
                a.corpus = v;
            } else if (k == "--emit") {
                a.emit = v;
            } else {
                usage("unknown option " + std::string(k));
            }
        } catch (const std::logic_error&) {
            usage("bad value " + v + " for " + std::string(k));
        }
    }
    if (a.corpus.empty()) a.seeded = true;
    return a;
}

/// A rejection message without its file, line and numbers: "tet #: vertex index # out of range [#, #)".
std::string rejection_kind(const std::string& msg) {
    std::string k;
    const std::size_t colon = msg.find(": ");
    for (std::size_t i = colon == std::string::npos ? 0 : colon + 2; i < msg.size() && k.size() < 70; ++i) {
        if (msg[i] == '\'') break;  // quoted tokens vary
        if (msg[i] >= '0' && msg[i] <= '9') {
            if (k.empty() || k.back() != '#') k += '#';
        } else {
            k += msg[i];
        }
    }
    return k;
}

int run_seeded(const Args& a) {
    std::cout << "fuzz_reader: seed " << a.seed << ", " << a.cases << " cases" << std::endl;
    std::uint64_t passed = 0, failed = 0, accepted = 0, seeds_ok = 0, n_seeds = 0;
    double worst_ms = 0;
    std::uint64_t worst_case = 0;
    std::map<std::string, std::uint64_t> kinds;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::uint64_t c = 0; c < a.cases; ++c) {
        if (a.only != ~std::uint64_t{0} && c != a.only) continue;
        ByteSource in(a.seed * 1000003 + c);
        std::string text = make_seed(in);
        if (!a.emit.empty()) {
            std::filesystem::create_directories(a.emit);
            std::ofstream(std::filesystem::path(a.emit) / str("seed-", a.seed, "-", c, ".hexex"), std::ios::binary)
                << text;
        }
        const std::uint32_t n_mut = in.below(8) == 0 ? 0 : 1 + in.below(5);
        for (std::uint32_t i = 0; i < n_mut; ++i) mutate(in, text);
        if (a.print) std::cout << "---- case " << c << " (" << n_mut << " mutations)\n" << text << "\n----\n";
        const auto c0 = std::chrono::steady_clock::now();
        Outcome o = check_input(text);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count();
        if (ms > worst_ms) worst_ms = ms, worst_case = c;
        if (n_mut == 0) {  // an unmutated seed must be accepted: else the generator tests nothing
            ++n_seeds;
            seeds_ok += o.accepted;
            if (!o.accepted && o.failure.empty()) o.failure = "a generated (unmutated) file was rejected";
        }
        accepted += o.accepted;
        if (!o.rejection.empty()) ++kinds[rejection_kind(o.rejection)];
        if (o.failure.empty()) {
            ++passed;
            continue;
        }
        ++failed;
        std::cout << "FAILED: case " << c << " (" << n_mut << " mutations): " << o.failure << "\n"
                  << "  replay: fuzz_reader --seed " << a.seed << " --cases " << c + 1 << " --case " << c
                  << " --print\n";
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "  " << accepted << " inputs accepted (each written, read back and compared), "
              << passed + failed - accepted << " rejected with a ParseError; unmutated seeds accepted " << seeds_ok
              << "/" << n_seeds << "; " << kinds.size() << " kinds of rejection; " << s << " s, slowest case "
              << worst_case << " " << worst_ms << " ms\n";
    if (a.stats) {
        std::vector<std::pair<std::uint64_t, std::string>> by_count;
        for (const auto& [k, n] : kinds) by_count.emplace_back(n, k);
        std::sort(by_count.rbegin(), by_count.rend());
        for (const auto& [n, k] : by_count) std::cout << "    " << n << "  " << k << "\n";
    }
    std::cout << passed << " passed, " << failed << " failed" << std::endl;
    return failed ? 1 : 0;
}

int run_corpus(const Args& a) {
    using hexc::fuzz::CorpusFile;
    using hexc::fuzz::read_corpus;
    std::vector<CorpusFile> files;
    std::string error;
    if (!read_corpus(a.corpus, files, error)) usage(error);
    std::cout << "fuzz_reader: corpus " << a.corpus << ", " << files.size() << " files" << std::endl;
    std::uint64_t passed = 0, failed = 0;
    for (const auto& f : files) {
        const Outcome o = check_input(f.bytes);
        if (o.failure.empty()) {
            ++passed;
        } else {
            ++failed;
            std::cout << "FAILED: " << f.path.string() << ": " << o.failure << "\n";
        }
    }
    std::cout << passed << " passed, " << failed << " failed" << std::endl;
    return failed ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    const Args a = parse(argc, argv);
    int rc = 0;
    if (!a.corpus.empty()) rc |= run_corpus(a);
    if (a.seeded) rc |= run_seeded(a);
    return rc;
}

#endif  // HEXC_LIBFUZZER
