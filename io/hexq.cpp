#include "hexq.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "atomic_file.hpp"
#include "core/str.hpp"
#include "text_out.hpp"

namespace hexc::io {

namespace {

// ---------------------------------------------------------------------------------------------------
// Lines and tokens
// ---------------------------------------------------------------------------------------------------

struct Line {
    std::size_t no = 0;
    std::string_view text;
    std::vector<std::string_view> tok;
};

/// Non-blank lines of a text, one at a time, with their 1-based numbers.
class Lines {
public:
    Lines(std::string_view text, const std::string& name) : text_(text), name_(name) {}

    /// Post: false at the end of the text (l untouched); else l is the next non-blank line, tokenized.
    bool next(Line& l) {
        while (pos_ < text_.size()) {
            const std::size_t nl = text_.find('\n', pos_);
            const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
            const std::string_view s = text_.substr(pos_, end - pos_);
            pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
            ++line_;
            tokenize(s, l.tok);
            if (l.tok.empty()) continue;
            l.no = line_;
            l.text = s;
            return true;
        }
        return false;
    }
    /// The line reported for an unexpected end of the text: the one after the last.
    [[nodiscard]] std::size_t eof_line() const { return line_ + 1; }
    [[noreturn]] void fail(std::size_t line, const std::string& msg) const { throw ParseError(name_, line, msg); }

private:
    static void tokenize(std::string_view s, std::vector<std::string_view>& out) {
        out.clear();
        const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
        std::size_t i = 0;
        while (i < s.size()) {
            while (i < s.size() && space(s[i])) ++i;
            const std::size_t b = i;
            while (i < s.size() && !space(s[i])) ++i;
            if (i > b) out.push_back(s.substr(b, i - b));
        }
    }

    std::string_view text_;
    const std::string& name_;
    std::size_t pos_ = 0, line_ = 0;
};

/// The whole token as an integer of type T, or false.
template <class T>
[[nodiscard]] bool integer(std::string_view t, T& x) {
    const auto r = std::from_chars(t.data(), t.data() + t.size(), x);
    return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

[[nodiscard]] std::string quoted(std::string_view s) {
    return str("'", s.substr(0, 40), s.size() > 40 ? "...'" : "'");
}

void parse_header(Lines& in) {
    Line l;
    if (!in.next(l)) in.fail(in.eof_line(), "unexpected end of file: expected the header 'hexq 1'");
    if (l.tok.size() != 2 || l.tok[0] != "hexq")
        in.fail(l.no, str("bad header: expected 'hexq 1', got ", quoted(l.text)));
    if (l.tok[1] != "1") in.fail(l.no, str("unsupported hexq version ", quoted(l.tok[1]), " (this reader knows 1)"));
}

std::size_t parse_count(Lines& in, std::size_t& line) {
    Line l;
    if (!in.next(l)) in.fail(in.eof_line(), "unexpected end of file: expected the number of arcs");
    std::uint32_t n = 0;
    if (l.tok.size() != 1 || !integer(l.tok[0], n))
        in.fail(l.no, str("arc count: expected one non-negative integer, got ", quoted(l.text)));
    line = l.no;
    return n;
}

HexqRecord parse_record(const Lines& in, const Line& l) {
    HexqRecord r;
    r.line = l.no;
    std::int64_t len = 0;
    if (!integer(l.tok[0], len)) in.fail(l.no, str("length ", quoted(l.tok[0]), " is not an integer"));
    if (len < 0) in.fail(l.no, str("negative length ", len));
    if (len > std::numeric_limits<std::int32_t>::max()) in.fail(l.no, str("length ", len, " is too large"));
    r.length = static_cast<std::int32_t>(len);
    std::uint64_t n = 0;
    if (l.tok.size() < 2 || !integer(l.tok[1], n))
        in.fail(l.no,
                str("expected '<length> <n> <v0> ... <v(n-1)>': vertex count ",
                    l.tok.size() < 2 ? std::string("missing") : quoted(l.tok[1]), " is not a non-negative integer"));
    if (n < 2) in.fail(l.no, str("a path of ", n, " vertices: an arc has at least one edge (2 vertices)"));
    if (l.tok.size() - 2 != n)
        in.fail(l.no, str("expected ", n, " vertices after the count ", n, ", got ", l.tok.size() - 2));
    for (std::size_t i = 2; i < l.tok.size(); ++i) {
        std::uint32_t v = 0;
        if (!integer(l.tok[i], v) || v == NONE)
            in.fail(l.no, str("vertex ", quoted(l.tok[i]), " (position ", i - 2, ") is not a vertex id"));
        r.path.push_back(Vert{v});
    }
    return r;
}

// ---------------------------------------------------------------------------------------------------
// Matching records to arcs
// ---------------------------------------------------------------------------------------------------

[[noreturn]] void fail(const HexqFile& f, std::size_t line, const std::string& msg) {
    throw ParseError(f.name, line, msg);
}

/// Live edges of each arc, counted once over the mesh.
std::vector<std::uint32_t> arc_edge_counts(const TetMesh& m, const Embedding& emb, std::uint32_t n_arcs) {
    std::vector<std::uint32_t> n(n_arcs, 0);
    for (std::uint32_t e = 0; e < m.edge_capacity(); ++e)
        if (m.alive(Edge{e}) && emb.arc_of(Edge{e}).v < n_arcs) ++n[emb.arc_of(Edge{e}).v];
    return n;
}

/// The arc whose every edge the record's path runs on. Pre: check_hexq_paths passed.
Arc path_arc(const HexqFile& f, const HexqRecord& r, const TetMesh& m, const Embedding& emb, std::vector<Edge>& edges) {
    edges.clear();
    Arc a;
    for (std::size_t i = 0; i + 1 < r.path.size(); ++i) {
        const Edge e = m.find_edge(r.path[i], r.path[i + 1]);
        const Arc b = emb.arc_of(e);
        if (!b.valid() || b.v >= emb.complex().n_arcs())
            fail(f, r.line,
                 str("not an arc: edge ", r.path[i].v, "-", r.path[i + 1].v, " (positions ", i, " and ", i + 1,
                     ") is on no arc"));
        if (i > 0 && b != a)
            fail(f, r.line,
                 str("not an arc: edge ", r.path[i].v, "-", r.path[i + 1].v, " (positions ", i, " and ", i + 1,
                     ") is on arc ", b.v, ", the path started on arc ", a.v));
        a = b;
        edges.push_back(e);
    }
    return a;
}

/// Throws "partial arc" unless the path is all of arc a: distinct edges, as many as the arc has, from one
/// end node's vertex to the other's.
void check_whole(const HexqFile& f, const HexqRecord& r, Arc a, std::vector<Edge>& edges, std::uint32_t arc_edges,
                 const Embedding& emb) {
    std::sort(edges.begin(), edges.end());
    if (std::adjacent_find(edges.begin(), edges.end()) != edges.end())
        fail(f, r.line, str("partial arc ", a.v, ": the path runs over an edge twice"));
    if (edges.size() != arc_edges)
        fail(f, r.line, str("partial arc ", a.v, ": the path has ", edges.size(), " edges, the arc ", arc_edges));
    const Complex& cx = emb.complex();
    const Node n0 = cx.arc_node[a.v][0], n1 = cx.arc_node[a.v][1];
    const Vert v0 = n0.valid() ? emb.node_vert(n0) : Vert{}, v1 = n1.valid() ? emb.node_vert(n1) : Vert{};
    const Vert s = r.path.front(), t = r.path.back();
    if (!((s == v0 && t == v1) || (s == v1 && t == v0)))
        fail(f, r.line,
             str("partial arc ", a.v, ": the path runs from vertex ", s.v, " to vertex ", t.v,
                 ", the arc between vertices ", v0.valid() ? str(v0.v) : "NONE", " (node ", n0.v, ") and ",
                 v1.valid() ? str(v1.v) : "NONE", " (node ", n1.v, ")"));
}

[[nodiscard]] std::string read_text(const std::filesystem::path& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw ParseError(path.string(), 0, "is a directory, not a .hexq file");
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw ParseError(path.string(), 0,
                         str("cannot open for reading", errno ? ": " : "", errno ? std::strerror(errno) : ""));
    std::ostringstream s;
    s << in.rdbuf();
    if (in.bad()) throw ParseError(path.string(), 0, "read error");
    return std::move(s).str();
}

/// The vertex path of every arc. Throws std::invalid_argument for anything write_hexq cannot write.
std::vector<std::vector<Vert>> arc_paths(const TetMesh& m, const Embedding& emb, const Complex& cx) {
    if (&emb.complex() != &cx) throw std::invalid_argument("write_hexq: the embedding does not embed this complex");
    if (cx.arc_length.size() != cx.n_arcs()) throw std::invalid_argument("write_hexq: arc_length has the wrong size");
    std::vector<std::vector<Vert>> paths(cx.n_arcs());
    std::vector<Edge> edges;
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        const std::int32_t l = cx.arc_length[a];
        if (l < 0)
            throw std::invalid_argument(
                str("write_hexq: arc ", a, l == Complex::kUnset ? " has no length" : str(" has negative length ", l)));
        if (!emb.arc_path(m, Arc{a}, edges, paths[a]))
            throw std::invalid_argument(str("write_hexq: arc ", a, ": its path cannot be walked (invalid embedding)"));
    }
    return paths;
}

void write_paths(std::ostream& os, const Complex& cx, const std::vector<std::vector<Vert>>& paths) {
    TextOut out(os);
    out << "hexq 1\n" << cx.n_arcs() << "\n";
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        out << cx.arc_length[a] << " " << paths[a].size();
        for (const Vert v : paths[a]) out << " " << v.v;
        out << "\n";
    }
    out.flush();
}

}  // namespace

HexqFile parse_hexq(std::string_view text, const std::string& name) {
    Lines in(text, name);
    HexqFile f;
    f.name = name;
    parse_header(in);
    const std::size_t n = parse_count(in, f.count_line);
    f.arcs.reserve(std::min<std::size_t>(n, text.size() / 4 + 1));  // NB: a huge bogus count must not allocate
    Line l;
    for (std::size_t i = 0; i < n; ++i) {
        if (!in.next(l)) in.fail(in.eof_line(), str("unexpected end of file: expected arc record ", i + 1, " of ", n));
        f.arcs.push_back(parse_record(in, l));
    }
    if (in.next(l)) in.fail(l.no, str("trailing content after the last of ", n, " arc records: ", quoted(l.text)));
    return f;
}

void check_hexq_paths(const HexqFile& f, const TetMesh& m) {
    for (const HexqRecord& r : f.arcs) {
        for (std::size_t i = 0; i < r.path.size(); ++i)
            if (!m.alive(r.path[i]))
                fail(f, r.line,
                     str("vertex ", r.path[i].v, " (position ", i, ") is out of range: ",
                         r.path[i].v < m.vert_capacity() ? "not a live vertex"
                                                         : str("the mesh has ", m.vert_capacity(), " vertices")));
        for (std::size_t i = 0; i + 1 < r.path.size(); ++i)
            if (!m.find_edge(r.path[i], r.path[i + 1]).valid())
                fail(f, r.line,
                     str("not an edge: vertices ", r.path[i].v, " and ", r.path[i + 1].v, " (positions ", i, " and ",
                         i + 1, ") are not joined by a mesh edge"));
    }
}

void apply_hexq(const HexqFile& f, const TetMesh& m, const Embedding& emb, Complex& cx) {
    if (&emb.complex() != &cx) throw std::invalid_argument("apply_hexq: the embedding does not embed this complex");
    check_hexq_paths(f, m);
    if (f.arcs.size() != cx.n_arcs())
        fail(f, f.count_line, str("wrong count: the file has ", f.arcs.size(), " arcs, the complex ", cx.n_arcs()));
    const std::vector<std::uint32_t> n_edges = arc_edge_counts(m, emb, cx.n_arcs());
    std::vector<std::int32_t> length(cx.n_arcs(), Complex::kUnset);
    std::vector<std::size_t> given_on(cx.n_arcs(), 0);
    std::vector<Edge> edges;
    for (const HexqRecord& r : f.arcs) {
        const Arc a = path_arc(f, r, m, emb, edges);
        check_whole(f, r, a, edges, n_edges[a.v], emb);
        if (given_on[a.v]) fail(f, r.line, str("duplicate arc ", a.v, ": already given on line ", given_on[a.v]));
        given_on[a.v] = r.line;
        length[a.v] = r.length;
    }
    cx.arc_length = std::move(length);  // count == n_arcs and no duplicate: every arc is set
}

void read_hexq(const std::filesystem::path& path, const TetMesh& m, const Embedding& emb, Complex& cx) {
    apply_hexq(parse_hexq(read_text(path), path.string()), m, emb, cx);
}

void write_hexq(std::ostream& os, const TetMesh& m, const Embedding& emb, const Complex& cx) {
    write_paths(os, cx, arc_paths(m, emb, cx));
}

void write_hexq(const std::filesystem::path& path, const TetMesh& m, const Embedding& emb, const Complex& cx) {
    const auto paths = arc_paths(m, emb, cx);  // validate before the file system is touched
    write_file_atomically(path, [&](std::ostream& os) { write_paths(os, cx, paths); });
}

}  // namespace hexc::io
