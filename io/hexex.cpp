#include "hexex.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <span>
#include <sstream>
#include <type_traits>
#include <utility>

#include "atomic_file.hpp"
#include "text_out.hpp"
#include "core/local.hpp"
#include "core/predicates.hpp"
#include "core/str.hpp"

namespace hexc::io {

ParseError::ParseError(std::string file_, std::size_t line_, const std::string& message)
    : std::runtime_error(line_ ? str(file_, ':', line_, ": ", message) : str(file_, ": ", message)),
      file(std::move(file_)),
      line(line_) {}

// ---------------------------------------------------------------------------------------------------
// Numbers
// ---------------------------------------------------------------------------------------------------

double nearest_double(const mpq_class& q) {
    const int s = sgn(q);
    if (s == 0) return 0.0;
    const mpz_class a = abs(q.get_num());
    const mpz_class& b = q.get_den();
    const long la = static_cast<long>(mpz_sizeinbase(a.get_mpz_t(), 2));
    const long lb = static_cast<long>(mpz_sizeinbase(b.get_mpz_t(), 2));
    // |q| lies in [2^(la-lb-1), 2^(la-lb+1)).
    if (la - lb - 1 >= 1024) return s * std::numeric_limits<double>::infinity();
    if (la - lb + 1 < -1075) return s * 0.0;  // below half the smallest subnormal
    // m = floor(|q| 2^k) with 53 significant bits, so m 2^-k is |q| truncated to double precision; the
    // ulp 2^-k may not go below the subnormal ulp 2^-1074, which leaves m fewer bits there.
    mpz_class m, r, num, den;
    const auto quotient = [&](long k) {
        num = a;
        den = b;
        if (k >= 0)
            num <<= static_cast<mp_bitcnt_t>(k);
        else
            den <<= static_cast<mp_bitcnt_t>(-k);
        mpz_fdiv_qr(m.get_mpz_t(), r.get_mpz_t(), num.get_mpz_t(), den.get_mpz_t());
    };
    long k = 53 - (la - lb);  // m in [2^52, 2^54)
    if (k > 1074) {
        k = 1074;
        quotient(k);
    } else {
        quotient(k);
        if (mpz_sizeinbase(m.get_mpz_t(), 2) > 53) quotient(--k);  // now m in [2^52, 2^53)
    }
    // Round to nearest on the remainder, ties to even. m <= 2^53 stays exact in a double.
    r <<= 1;
    const int c = cmp(r, den);
    if (c > 0 || (c == 0 && mpz_odd_p(m.get_mpz_t()))) ++m;
    const double x = std::ldexp(m.get_d(), static_cast<int>(-k));  // exact, or inf past DBL_MAX
    return s < 0 ? -x : x;
}

bool equals_double(const mpq_class& q, double d) {
    // q = num / 2^k with num odd (or k = 0) equals d iff den is a power of two and num == d 2^k; d 2^k is
    // exact (scaling up by a power of two never rounds) unless it overflows, and then num, an integer
    // with at most 53 significant bits if equal, cannot match. k > 1074 is below the least subnormal.
    const mpz_srcptr den = q.get_den_mpz_t();
    const mp_bitcnt_t k = mpz_scan1(den, 0);
    if (k + 1 != mpz_sizeinbase(den, 2) || k > 1074) return false;
    const double s = std::ldexp(d, static_cast<int>(k));
    return std::isfinite(s) && mpz_cmp_d(q.get_num_mpz_t(), s) == 0;
}

namespace {

/// Sign of det(c1-c0, c2-c0, c3-c0), exactly (the UVW orientation of one tet's corners).
int orient3d_exact_q(const std::array<const Vec3Q*, 4>& c) {
    mpq_class m[3][3];
    for (int r = 0; r < 3; ++r)
        for (int i = 0; i < 3; ++i) m[r][i] = (*c[r + 1])[i] - (*c[0])[i];
    const mpq_class det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                          m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                          m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    return sgn(det);
}

/// The sign of an exact chart's determinant from its nearest doubles c, when a filter can tell: each
/// double is off by a relative 2^-53 at most, so a bound covering that and det3's own rounding
/// (< 500 u M^3, M the largest |coordinate|; 1024 for margin) decides; 0 when it cannot (then GMP must).
int orient_filter(const std::array<Vec3, 4>& c) {
    double mx = 0;
    for (const Vec3& x : c) mx = std::max(mx, x.cwiseAbs().maxCoeff());
    const double d = det3(c[0], c[1], c[2], c[3]);
    const double bound = 1024 * 0x1p-53 * mx * mx * mx;
    if (std::isfinite(bound) && bound > 1e-280 && std::abs(d) > bound) return d > 0 ? 1 : -1;
    return 0;
}

}  // namespace

int orient3d_chart(const std::array<Vec3, 4>& d, const std::array<const Vec3Q*, 4>& q, bool exact_doubles) {
    if (exact_doubles) return orient3d(d[0], d[1], d[2], d[3]);
    if (const int s = orient_filter(d)) return s;
    return orient3d_exact_q(q);
}

namespace {

constexpr bool is_digit(char c) {
    return c >= '0' && c <= '9';
}

/// A token "[-]digits/digits", split; n and d are the values of num and den when they have at most 19
/// digits (so they fit in 64 bits).
struct RationalParts {
    bool neg = false;
    std::string_view num, den;
    std::uint64_t n = 0, d = 0;
};

/// One pass over tok. False if tok is not of the form [-]digits/digits.
bool split_rational(std::string_view tok, RationalParts& r) {
    std::size_t i = 0;
    r.neg = !tok.empty() && tok[0] == '-';
    i += r.neg;
    const auto digits = [&](std::string_view& part, std::uint64_t& v) {
        const std::size_t b = i;
        v = 0;
        for (; i < tok.size() && is_digit(tok[i]); ++i)
            if (i - b < 19) v = 10 * v + static_cast<std::uint64_t>(tok[i] - '0');
        part = tok.substr(b, i - b);
        return i > b;
    };
    if (!digits(r.num, r.n) || i == tok.size() || tok[i] != '/') return false;
    ++i;
    return digits(r.den, r.d) && i == tok.size();
}

bool all_zero(std::string_view s) {
    return std::all_of(s.begin(), s.end(), [](char c) { return c == '0'; });
}

/// A decimal token in std::from_chars's grammar; nullptr on success, else why not.
const char* parse_decimal(std::string_view tok, double& out) {
    const char* const end = tok.data() + tok.size();
    const auto r = std::from_chars(tok.data(), end, out);
    if (r.ec == std::errc::result_out_of_range) return "is outside the range of double";
    if (r.ec != std::errc() || r.ptr != end) return "is not a number";
    if (!std::isfinite(out)) return "is not finite";
    return nullptr;
}

mpz_class mpz_from_digits(std::string_view digits, std::string& scratch) {
    scratch.assign(digits);
    mpz_class z;
    mpz_set_str(z.get_mpz_t(), scratch.c_str(), 10);  // digits only: cannot fail
    return z;
}

mpq_class mpq_from_parts(bool neg, std::string_view num, std::string_view den, std::string& scratch) {
    mpq_class q;
    q.get_num() = mpz_from_digits(num, scratch);
    q.get_den() = mpz_from_digits(den, scratch);
    q.canonicalize();
    if (neg) q = -q;
    return q;
}

/// q = [-]n/d from 64-bit parts, canonical.
void set_rational(mpq_class& q, bool neg, std::uint64_t n, std::uint64_t d) {
    static_assert(sizeof(unsigned long) >= sizeof(std::uint64_t), "mpz_set_ui takes 64-bit parts here");
    mpz_set_ui(q.get_num_mpz_t(), static_cast<unsigned long>(n));
    mpz_set_ui(q.get_den_mpz_t(), static_cast<unsigned long>(d));
    q.canonicalize();
    if (neg) mpq_neg(q.get_mpq_t(), q.get_mpq_t());
}

/// A parameter token as the nearest double `out` and, if `exact` is given, its exact value (a decimal
/// token's is its double: every finite double is a rational); `rational` tells whether it had the form
/// num/den. Without GMP arithmetic for the double when numerator and denominator are below 2^53 (both are
/// exact doubles and IEEE division rounds correctly), without a string conversion when they have at most
/// 19 digits (< 2^64), and the exact value is computed once and rounded, not parsed twice. nullptr on
/// success, else why not.
const char* parse_param(std::string_view tok, double& out, bool& rational, mpq_class* exact, std::string& scratch) {
    rational = tok.find('/') != std::string_view::npos;
    if (!rational) {
        const char* why = parse_decimal(tok, out);
        if (!why && exact) *exact = out;  // mpq_set_d: exact and canonical
        return why;
    }
    RationalParts r;
    if (!split_rational(tok, r)) return "is not a number (expected a decimal or [-]num/den)";
    if (all_zero(r.den)) return "has a zero denominator";
    constexpr std::uint64_t two53 = std::uint64_t{1} << 53;
    const bool fits64 = r.num.size() <= 19 && r.den.size() <= 19;
    if (fits64 && r.n < two53 && r.d < two53) {
        // NB: 0/d is +0 whatever the sign, as in the exact path (rationals have no -0).
        out = r.n == 0 ? 0.0 : (r.neg ? -1.0 : 1.0) * (static_cast<double>(r.n) / static_cast<double>(r.d));
        if (exact) set_rational(*exact, r.neg, r.n, r.d);
        return nullptr;
    }
    mpq_class local;
    mpq_class& q = exact ? *exact : local;
    if (fits64)
        set_rational(q, r.neg, r.n, r.d);
    else
        q = mpq_from_parts(r.neg, r.num, r.den, scratch);
    out = nearest_double(q);
    if (!std::isfinite(out)) return "is outside the range of double";
    return nullptr;
}

}  // namespace

ParamValue parse_param_token(std::string_view token) {
    if (token.find('/') != std::string_view::npos) {
        RationalParts r;
        if (!split_rational(token, r))
            throw std::invalid_argument(str("'", token, "' is not a number (expected a decimal or [-]num/den)"));
        if (all_zero(r.den)) throw std::invalid_argument(str("'", token, "' has a zero denominator"));
        std::string scratch;
        return mpq_from_parts(r.neg, r.num, r.den, scratch);
    }
    double d = 0;
    if (const char* why = parse_decimal(token, d)) throw std::invalid_argument(str("'", token, "' ", why));
    return d;
}

// ---------------------------------------------------------------------------------------------------
// Reader
// ---------------------------------------------------------------------------------------------------

namespace {

/// Vertex -> tets incidence in CSR form (tets in increasing id order), for face and edge look-ups.
struct Stars {
    std::vector<std::uint32_t> first, tets;
    explicit Stars(const TetMesh& m) : first(m.vert_capacity() + 1, 0), tets(m.tet_vert.size()) {
        for (const Vert v : m.tet_vert) ++first[v.v + 1];
        for (std::size_t i = 1; i < first.size(); ++i) first[i] += first[i - 1];
        std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
        for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
            for (int i = 0; i < 4; ++i) tets[fill[m.vert(Tet{t}, i).v]++] = t;
    }
    [[nodiscard]] std::span<const std::uint32_t> of(Vert v) const {
        return {tets.data() + first[v.v], tets.data() + first[v.v + 1]};
    }
};

bool same_cycle(const std::array<Vert, 3>& p, const std::array<Vert, 3>& q) {
    for (int r = 0; r < 3; ++r)
        if (p[0] == q[r] && p[1] == q[(r + 1) % 3] && p[2] == q[(r + 2) % 3]) return true;
    return false;
}

/// The half-face of face {a, b, c} whose cycle is (a, b, c) if that side's tet exists, else the other
/// side; NONE when {a, b, c} is not a face. Cost O(|star(a)|).
HalfFace find_face(const TetMesh& m, const Stars& s, const std::array<Vert, 3>& f) {
    for (const std::uint32_t t : s.of(f[0])) {
        const int lb = m.local_vert(Tet{t}, f[1]), lc = m.local_vert(Tet{t}, f[2]);
        if (lb < 0 || lc < 0) continue;
        const int la = m.local_vert(Tet{t}, f[0]);
        const HalfFace h = hf(Tet{t}, 6 - la - lb - lc);  // the local vertex off the face
        if (same_cycle(m.hf_verts(h), f) || m.is_boundary(h)) return h;
        return m.opp(h);
    }
    return HalfFace{};
}

Edge find_edge(const TetMesh& m, const Stars& s, Vert a, Vert b) {
    for (const std::uint32_t t : s.of(a)) {
        const int lb = m.local_vert(Tet{t}, b);
        if (lb >= 0) return m.edge(Tet{t}, local::edge_of[m.local_vert(Tet{t}, a)][lb]);
    }
    return Edge{};
}

/// The subject of an error message ("vertex 3", "tet 5 vertex 2", "wall 7 dist"), built only when an
/// error is reported: formatting it for every line would cost more than the parsing.
struct What {
    std::string_view kind;
    std::uint32_t i = NONE;  ///< NONE: no number
    std::string_view sub = {};
    std::uint32_t j = NONE;
};

std::ostream& operator<<(std::ostream& os, const What& w) {
    os << w.kind;
    if (w.i != NONE) os << ' ' << w.i;
    os << w.sub;
    if (w.j != NONE) os << w.j;
    return os;
}

/// Line-oriented tokenizer over the whole text, with 1-based line numbers.
class Parser {
public:
    static constexpr int max_tokens = 17;  // one more than the longest record, to detect excess
    struct Line {
        std::array<std::string_view, max_tokens> tok;
        int n = 0;              ///< number of tokens on the line (may exceed max_tokens)
        std::size_t no = 0;     ///< line number
        std::string_view text;  ///< the whole line
    };

    Parser(std::string_view text, const std::string& name) : text_(text), name_(name) {}

    /// The next non-blank line; false at the end of the text.
    bool next(Line& l) {
        while (pos_ < text_.size()) {
            const std::size_t nl = text_.find('\n', pos_);
            const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
            l.text = text_.substr(pos_, end - pos_);
            l.no = ++line_;
            pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
            tokenize(l);
            if (l.n > 0) return true;
        }
        return false;
    }
    static void tokenize(Line& l) {
        l.n = 0;
        const std::string_view s = l.text;
        std::size_t i = 0;
        const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
        while (i < s.size()) {
            while (i < s.size() && space(s[i])) ++i;
            if (i == s.size()) break;
            const std::size_t b = i;
            while (i < s.size() && !space(s[i])) ++i;
            if (l.n < max_tokens) l.tok[static_cast<std::size_t>(l.n)] = s.substr(b, i - b);
            ++l.n;
        }
    }
    /// The line number reported for an unexpected end of the text: the one after the last.
    [[nodiscard]] std::size_t eof_line() const { return line_ + 1; }
    [[nodiscard]] std::size_t remaining_bytes() const { return text_.size() - pos_; }

    [[noreturn]] void fail(std::size_t line, const std::string& msg) const { throw ParseError(name_, line, msg); }

    /// Pre: next() returned false.
    [[noreturn]] void fail_eof(const std::string& expected) const {
        fail(eof_line(), str("unexpected end of file: expected ", expected));
    }

    void arity(const Line& l, int n, std::string_view what, std::string_view hint = {}) const {
        if (l.n != n)
            fail(l.no, str("expected ", n, n == 1 ? " token (" : " tokens (", what, "), got ", l.n,
                           hint.empty() ? "" : "; ", hint));
    }

    /// A non-negative integer that fits in a 32-bit id (NONE excluded).
    std::uint32_t index(const Line& l, int i, const What& what) const {
        const std::string_view t = l.tok[static_cast<std::size_t>(i)];
        std::uint32_t x = 0;
        const auto r = std::from_chars(t.data(), t.data() + t.size(), x);
        if (r.ec == std::errc::result_out_of_range ||
            (r.ec == std::errc() && r.ptr == t.data() + t.size() && x == NONE))
            fail(l.no, str(what, ": '", t, "' is too large"));
        if (r.ec != std::errc() || r.ptr != t.data() + t.size())
            fail(l.no, str(what, ": '", t, "' is not a non-negative integer"));
        return x;
    }

    double decimal(const Line& l, int i, const What& what) const {
        const std::string_view t = l.tok[static_cast<std::size_t>(i)];
        double x = 0;
        if (const char* why = parse_decimal(t, x)) fail(l.no, str(what, ": '", t, "' ", why));
        return x;
    }

    /// A 1-token count line.
    std::uint32_t count(std::string_view what, std::string_view hint = {}) {
        Line l;
        if (!next(l)) fail_eof(std::string(what));
        arity(l, 1, what, hint);
        return index(l, 0, What{what});
    }

private:
    std::string_view text_;
    const std::string& name_;
    std::size_t pos_ = 0, line_ = 0;
};

/// Line number for a MeshError from from_arrays: the line of the first "tet N" / "tets N" it names.
std::size_t line_of_mesh_error(const std::string& msg, const std::vector<std::size_t>& tet_line) {
    for (std::size_t at = msg.find("tet"); at != std::string::npos; at = msg.find("tet", at + 3)) {
        std::size_t i = at + 3;
        if (i < msg.size() && msg[i] == 's') ++i;
        if (i < msg.size() && msg[i] == ' ') ++i;
        std::size_t t = 0;
        const auto r = std::from_chars(msg.data() + i, msg.data() + msg.size(), t);
        if (r.ec == std::errc() && t < tet_line.size()) return tet_line[t];
    }
    return 0;
}

/// Shape hints for a line whose token count is wrong: it looks like a record of the previous section.
constexpr std::string_view more_verts = "more vertex lines than the vertex count says?";
constexpr std::string_view more_tets = "more tet lines than the tet count says?";

}  // namespace

HexexModel parse_hexex(std::string_view text, const std::string& name, const ReadOptions& options) {
    Parser p(text, name);
    Parser::Line l;
    HexexModel model;
    std::string scratch;
    const auto reserve_cap = [&](std::size_t n) { return std::min<std::size_t>(n, p.remaining_bytes() / 2 + 1); };

    // ---- vertices ----
    const std::uint32_t nv = p.count("the vertex count");
    std::vector<Vec3> pos;
    std::vector<std::size_t> vert_line;
    pos.reserve(reserve_cap(nv));
    vert_line.reserve(reserve_cap(nv));
    for (std::uint32_t v = 0; v < nv; ++v) {
        if (!p.next(l)) p.fail_eof(str("vertex ", v, " of ", nv, " ('x y z')"));
        p.arity(l, 3, "x y z", l.n == 1 ? "fewer vertex lines than the vertex count says?" : "");
        const What what{"vertex", v};
        pos.emplace_back(p.decimal(l, 0, what), p.decimal(l, 1, what), p.decimal(l, 2, what));
        vert_line.push_back(l.no);
    }

    // ---- tets and their charts ----
    if (!p.next(l)) p.fail_eof("the tet count");
    p.arity(l, 1, "the tet count", l.n == 3 ? more_verts : std::string_view{});
    const std::uint32_t nt = p.index(l, 0, What{"the tet count"});
    if (nt > (NONE - 3) / 4) p.fail(l.no, str("tet count ", nt, " exceeds the 32-bit half-face ids"));
    std::vector<std::array<std::uint32_t, 4>> tets;
    std::vector<Vec3> uvw;
    std::vector<std::size_t> tet_line;
    tets.reserve(reserve_cap(nt));
    uvw.reserve(4 * reserve_cap(nt));
    tet_line.reserve(reserve_cap(nt));
    model.corner_rational.reserve(4 * reserve_cap(nt));
    const bool keep = options.keep_exact;
    if (keep) model.exact_uvw.reserve(4 * reserve_cap(nt));
    std::array<Vec3Q, 4> cq;  // without keep: the exact chart of a tet the filter cannot decide
    std::vector<char> used(nv, 0);
    for (std::uint32_t t = 0; t < nt; ++t) {
        if (!p.next(l)) p.fail_eof(str("tet ", t, " of ", nt, " (4 vertex ids and 12 parameters)"));
        p.arity(l, 16, "4 vertex ids and 12 parameters",
                l.n == 1 || l.n == 3 ? "fewer tet lines than the tet count says?" : "");
        std::array<std::uint32_t, 4> q;
        for (int i = 0; i < 4; ++i) {
            q[i] = p.index(l, i, What{"tet", t, " vertex ", static_cast<std::uint32_t>(i)});
            if (q[i] >= nv) p.fail(l.no, str("tet ", t, ": vertex index ", q[i], " out of range [0, ", nv, ")"));
            for (int j = 0; j < i; ++j)
                if (q[i] == q[j]) p.fail(l.no, str("tet ", t, ": vertex ", q[i], " repeated"));
            used[q[i]] = 1;
        }
        std::array<Vec3, 4> c;
        bool any_rational = false;
        const std::size_t first_corner = model.exact_uvw.size();
        for (int i = 0; i < 4; ++i) {
            std::uint8_t n_rat = 0;
            Vec3Q* q = keep ? &model.exact_uvw.emplace_back() : nullptr;
            for (int k = 0; k < 3; ++k) {
                const std::string_view tok = l.tok[static_cast<std::size_t>(4 + 3 * i + k)];
                bool rational = false;
                if (const char* why = parse_param(tok, c[i][k], rational, q ? &(*q)[k] : nullptr, scratch))
                    p.fail(l.no, str("tet ", t, " corner ", i, " parameter ", "uvw"[k], ": '", tok, "' ", why));
                n_rat = static_cast<std::uint8_t>(n_rat + rational);
            }
            model.corner_rational.push_back(n_rat);
            model.n_rational_tokens += n_rat;
            any_rational |= n_rat > 0;
        }
        const int ox = orient3d(pos[q[0]], pos[q[1]], pos[q[2]], pos[q[3]]);
        if (ox == 0) p.fail(l.no, str("tet ", t, ": zero volume in XYZ (degenerate)"));
        if (ox < 0) p.fail(l.no, str("tet ", t, ": negative volume in XYZ (inverted)"));
        // UVW orientation of the exact chart. Decimal tokens are their doubles, so orient3d decides; with
        // rationals the doubles are rounded, so a filter decides or GMP on the exact values (orient3d_chart).
        const int o = orient3d(c[0], c[1], c[2], c[3]);
        int ou = o;
        if (any_rational && keep) {
            const Vec3Q* e = &model.exact_uvw[first_corner];
            ou = orient3d_chart(c, {e, e + 1, e + 2, e + 3}, false);
        } else if (any_rational) {
            ou = orient_filter(c);
            if (ou == 0) {
                for (int i = 0; i < 4; ++i)
                    for (int k = 0; k < 3; ++k) {
                        const std::string_view tok = l.tok[static_cast<std::size_t>(4 + 3 * i + k)];
                        bool rational = false;
                        double d = 0;
                        static_cast<void>(parse_param(tok, d, rational, &cq[i][k], scratch));  // valid: parsed above
                    }
                ou = orient3d_exact_q({&cq[0], &cq[1], &cq[2], &cq[3]});
            }
        }
        if (ou == 0) p.fail(l.no, str("tet ", t, ": zero volume in UVW (degenerate chart)"));
        if (ou < 0) p.fail(l.no, str("tet ", t, ": negative volume in UVW (flipped chart)"));
        if (o <= 0) ++model.n_tets_uvw_rounding_flat;
        tets.push_back(q);
        for (const Vec3& x : c) uvw.push_back(x);
        tet_line.push_back(l.no);
    }
    // Look at the next line before judging the mesh: a surplus tet line (the count is too low) would
    // otherwise surface as a loose vertex.
    Parser::Line after_tets;
    bool more = p.next(after_tets);
    if (more && after_tets.n == 16)
        p.fail(after_tets.no,
               str("expected the wall count (1 integer) or the feature counts 'FV FE FF' (3 integers) after ", nt,
                   " tets, got 16 tokens; ", more_tets));
    for (std::uint32_t v = 0; v < nv; ++v)
        if (!used[v])
            p.fail(vert_line[v], str("vertex ", v, " is used by no tet (hexcollapse meshes have no loose vertices)"));
    try {
        model.mesh = TetMesh::from_arrays(pos, tets, uvw, OrientationPolicy::reject);
    } catch (const MeshError& e) {
        p.fail(line_of_mesh_error(e.what(), tet_line), e.what());
    }
    const TetMesh& m = model.mesh;
    const Stars stars(m);

    const auto read_triangle = [&](const Parser::Line& ln, const What& what) {
        std::array<Vert, 3> f;
        for (int i = 0; i < 3; ++i) {
            f[i] = Vert{p.index(ln, i, what)};
            if (f[i].v >= nv) p.fail(ln.no, str(what, ": vertex index ", f[i].v, " out of range [0, ", nv, ")"));
        }
        return f;
    };
    const auto face_of = [&](const Parser::Line& ln, const std::array<Vert, 3>& f, const What& what) {
        const HalfFace h = f[0] != f[1] && f[1] != f[2] && f[0] != f[2] ? find_face(m, stars, f) : HalfFace{};
        if (!h.valid())
            p.fail(ln.no, str(what, ": triangle (", f[0].v, " ", f[1].v, " ", f[2].v, ") is not a face of the mesh"));
        return h;
    };

    // ---- optional sections, told apart by the shape of the next line ----
    l = after_tets;
    if (more && l.n == 1) {
        model.has_walls = true;
        const std::uint32_t nw = p.index(l, 0, What{"the wall count"});
        model.walls.reserve(reserve_cap(nw));
        model.wall_hf.reserve(reserve_cap(nw));
        model.wall_dist.reserve(reserve_cap(nw));
        for (std::uint32_t w = 0; w < nw; ++w) {
            if (!p.next(l)) p.fail_eof(str("wall ", w, " of ", nw, " ('a b c dist')"));
            p.arity(l, 4, "a b c dist", l.n == 3 ? "no dist, or fewer wall lines than the wall count says?" : "");
            const What what{"wall", w};
            const std::array<Vert, 3> f = read_triangle(l, what);
            // The reference reads dist as float; a double beyond FLT_MAX (e.g. DBL_MAX) saturates.
            const double dd = p.decimal(l, 3, What{"wall", w, " dist"});
            float df = 0;
            const std::string_view tok = l.tok[3];
            const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), df);
            if (r.ec != std::errc() || !std::isfinite(df))
                df = std::abs(dd) > 1 ? std::copysign(std::numeric_limits<float>::max(), static_cast<float>(dd))
                                      : static_cast<float>(dd);
            model.walls.push_back(f);
            model.wall_hf.push_back(face_of(l, f, what));
            model.wall_dist.push_back(df);
        }
        more = p.next(l);
        if (more && l.n != 3)
            p.fail(l.no, str("expected the feature counts line 'FV FE FF' or the end of the file after ", nw,
                             " walls, got ", l.n, l.n == 1 ? " token" : " tokens",
                             l.n == 4 ? "; more wall lines than the wall count says?" : ""));
    }
    if (more) {
        if (l.n != 3)
            p.fail(l.no, str("expected the wall count (1 integer) or the feature counts 'FV FE FF' (3 integers) after ",
                             nt, " tets, got ", l.n, " tokens"));
        model.has_features = true;
        const std::uint32_t fv = p.index(l, 0, What{"the feature vertex count"});
        const std::uint32_t fe = p.index(l, 1, What{"the feature edge count"});
        const std::uint32_t ff = p.index(l, 2, What{"the feature face count"});
        model.feature_verts.reserve(reserve_cap(fv));
        for (std::uint32_t i = 0; i < fv; ++i) {
            if (!p.next(l)) p.fail_eof(str("feature vertex ", i, " of ", fv));
            p.arity(l, 1, "a feature vertex id");
            const Vert v{p.index(l, 0, What{"feature vertex", i})};
            if (v.v >= nv)
                p.fail(l.no, str("feature vertex ", i, ": vertex index ", v.v, " out of range [0, ", nv, ")"));
            model.feature_verts.push_back(v);
        }
        model.feature_edges.reserve(reserve_cap(fe));
        for (std::uint32_t i = 0; i < fe; ++i) {
            if (!p.next(l)) p.fail_eof(str("feature edge ", i, " of ", fe, " ('a b')"));
            p.arity(l, 2, "a b", l.n == 1 ? "more feature vertex lines than FV says?" : "");
            const What what{"feature edge", i};
            const Vert a{p.index(l, 0, what)}, b{p.index(l, 1, what)};
            for (const Vert v : {a, b})
                if (v.v >= nv) p.fail(l.no, str(what, ": vertex index ", v.v, " out of range [0, ", nv, ")"));
            const Edge e = a != b ? find_edge(m, stars, a, b) : Edge{};
            if (!e.valid()) p.fail(l.no, str(what, ": (", a.v, " ", b.v, ") is not an edge of the mesh"));
            model.feature_edges.push_back(e);
        }
        model.feature_faces.reserve(reserve_cap(ff));
        for (std::uint32_t i = 0; i < ff; ++i) {
            if (!p.next(l)) p.fail_eof(str("feature face ", i, " of ", ff, " ('a b c')"));
            p.arity(l, 3, "a b c", l.n == 2 ? "more feature edge lines than FE says?" : "");
            const What what{"feature face", i};
            model.feature_faces.push_back(face_of(l, read_triangle(l, what), what));
        }
        if (p.next(l))
            p.fail(l.no, str("trailing content after the feature block: '", l.text.substr(0, 40),
                             l.text.size() > 40 ? "...'" : "'"));
    }
    return model;
}

HexexModel read_hexex(const std::filesystem::path& path, const ReadOptions& options) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw ParseError(path.string(), 0, "is a directory, not a .hexex file");
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw ParseError(path.string(), 0,
                         str("cannot open for reading", errno ? ": " : "", errno ? std::strerror(errno) : ""));
    std::string text;
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(0, std::ios::beg);
    if (size > 0) {
        text.resize(static_cast<std::size_t>(size));
        in.read(text.data(), size);
    } else {
        std::ostringstream s;  // not seekable (a pipe): read to the end
        s << in.rdbuf();
        text = std::move(s).str();
    }
    if (in.bad()) throw ParseError(path.string(), 0, "read error");
    return parse_hexex(text, path.string(), options);
}

// ---------------------------------------------------------------------------------------------------
// Writer
// ---------------------------------------------------------------------------------------------------

namespace {

/// x in the shortest form that reads back to it (messages: the stream default of 6 digits would hide why).
std::string shortest(double x) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, r.ptr);
}

/// Throws std::invalid_argument for a model write_hexex cannot write faithfully.
void validate(const HexexModel& md) {
    const TetMesh& m = md.mesh;
    const auto bad = [](const std::string& s) { throw std::invalid_argument("write_hexex: " + s); };
    if (m.tet_capacity() != m.n_tets() || m.vert_capacity() != m.n_verts())
        bad(str("the mesh has dead tets or vertices (", m.n_tets(), " of ", m.tet_capacity(), " tets, ", m.n_verts(),
                " of ", m.vert_capacity(), " vertices alive); compact() it first"));
    if (m.tet_uvw.size() != 4 * std::size_t{m.n_tets()})
        bad(str("tet_uvw has ", m.tet_uvw.size(), " corners, expected 4 x ", m.n_tets()));
    for (std::uint32_t v = 0; v < m.n_verts(); ++v)
        if (!m.vert_pos[v].allFinite()) bad(str("vertex ", v, ": non-finite position"));
    for (std::size_t c = 0; c < m.tet_uvw.size(); ++c)
        if (!m.tet_uvw[c].allFinite()) bad(str("tet ", c / 4, " corner ", c % 4, ": non-finite parameter"));
    if (md.has_exact()) {
        if (md.exact_uvw.size() != m.tet_uvw.size())
            bad(str("exact_uvw has ", md.exact_uvw.size(), " corners, expected none or 4 x ", m.n_tets()));
        for (std::size_t c = 0; c < m.tet_uvw.size(); ++c)
            for (int k = 0; k < 3; ++k) {
                const mpq_class& q = md.exact_uvw[c][static_cast<std::size_t>(k)];
                const double d = m.tet_uvw[c][k];
                if (!equals_double(q, d) && nearest_double(q) != d)
                    bad(str("tet ", c / 4, " corner ", c % 4, " parameter ", "uvw"[k], ": tet_uvw holds ", shortest(d),
                            ", not the nearest double ", shortest(nearest_double(q)), " of the exact value ", q));
            }
    }
    if (md.has_walls) {
        if (md.walls.size() != md.wall_dist.size())
            bad(str(md.walls.size(), " walls but ", md.wall_dist.size(), " wall distances"));
        for (std::size_t w = 0; w < md.walls.size(); ++w) {
            for (const Vert v : md.walls[w])
                if (!m.alive(v)) bad(str("wall ", w, ": vertex ", v.v, " is not a vertex of the mesh"));
            if (!std::isfinite(md.wall_dist[w])) bad(str("wall ", w, ": non-finite dist"));
        }
    }
    for (const Vert v : md.feature_verts)
        if (!m.alive(v)) bad(str("feature vertex ", v.v, " is not alive"));
    for (const Edge e : md.feature_edges)
        if (!m.alive(e)) bad(str("feature edge ", e.v, " is not alive"));
    for (const HalfFace h : md.feature_faces)
        if (!h.valid() || !m.alive(tet_of(h))) bad(str("feature face (half-face ", h.v, ") is not on a live tet"));
}

/// z in decimal, through `buf` (no allocation once buf is large enough).
void put_mpz(TextOut& out, mpz_srcptr z, std::string& buf) {
    buf.resize(mpz_sizeinbase(z, 10) + 2);  // digits (maybe one too many), sign and NUL
    mpz_get_str(buf.data(), 10, z);
    out << std::string_view(buf.data());
}

/// Pre: validate(md) passed.
void write_valid(std::ostream& os, const HexexModel& md) {
    const TetMesh& m = md.mesh;
    TextOut out(os);
    out << m.n_verts() << '\n';
    for (const Vec3& x : m.vert_pos) {
        out.digits17(x[0]) << ' ';
        out.digits17(x[1]) << ' ';
        out.digits17(x[2]) << '\n';
    }
    out << m.n_tets() << '\n';
    const bool exact = md.has_exact();
    std::string buf;
    for (std::uint32_t t = 0; t < m.n_tets(); ++t) {
        for (int i = 0; i < 4; ++i) out << m.vert(Tet{t}, i).v << ' ';
        for (int i = 0; i < 4; ++i)
            for (int k = 0; k < 3; ++k) {
                const double d = m.tet_uvw[4 * t + i][k];
                const mpq_class* q = exact ? &md.exact_uvw[4 * t + i][static_cast<std::size_t>(k)] : nullptr;
                if (q && !equals_double(*q, d)) {
                    put_mpz(out, q->get_num_mpz_t(), buf);
                    out << '/';
                    put_mpz(out, q->get_den_mpz_t(), buf);
                } else {
                    out << d;
                }
                out << (i == 3 && k == 2 ? '\n' : ' ');
            }
    }
    if (md.has_walls) {
        out << md.walls.size() << '\n';
        for (std::size_t w = 0; w < md.walls.size(); ++w)
            out << md.walls[w][0].v << ' ' << md.walls[w][1].v << ' ' << md.walls[w][2].v << ' ' << md.wall_dist[w]
                << '\n';
    }
    out << md.feature_verts.size() << ' ' << md.feature_edges.size() << ' ' << md.feature_faces.size() << '\n';
    for (const Vert v : md.feature_verts) out << v.v << '\n';
    for (const Edge e : md.feature_edges) out << m.edge_v(e, 0).v << ' ' << m.edge_v(e, 1).v << '\n';
    for (const HalfFace h : md.feature_faces) {
        const auto f = m.hf_verts(h);
        out << f[0].v << ' ' << f[1].v << ' ' << f[2].v << '\n';
    }
    out.flush();
}

}  // namespace

void write_hexex(std::ostream& os, const HexexModel& model) {
    validate(model);
    write_valid(os, model);
}

void write_hexex(const std::filesystem::path& path, const HexexModel& model) {
    validate(model);  // before the file system is touched
    write_file_atomically(path, [&](std::ostream& os) { write_valid(os, model); });
}

}  // namespace hexc::io
