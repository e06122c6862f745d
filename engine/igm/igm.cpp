#include "igm/igm.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <memory>
#include <stdexcept>
#include <thread>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include "core/str.hpp"
#include "igm/untangle_impl.hpp"
#include "mesh/ops.hpp"
#include "quantize/block_geometry.hpp"

namespace hexc::igm {

namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Trip = Eigen::Triplet<double>;

/// The cell slot of a vertex inside an arc or a patch (NONE: not there).
struct Slot {
    std::uint32_t cell = NONE, index = NONE;
};

/// Everything computed before the blocks are solved: per-cell lists and maps, block frames and their
/// fixed boundary positions. Recomputed after refinement.
struct Prepared {
    std::vector<ArcMap> arcs;
    std::vector<PatchMap> patches;
    std::vector<BlockMap> blocks;
    std::vector<std::vector<Tet>> block_tets;
    std::vector<Slot> vert_arc, vert_patch;  ///< per mesh vertex: open arc / open patch slot
};

std::uint32_t local_index(const std::vector<Vert>& sorted, Vert v) {
    const auto it = std::lower_bound(sorted.begin(), sorted.end(), v);
    return it != sorted.end() && *it == v ? static_cast<std::uint32_t>(it - sorted.begin()) : NONE;
}

int orient2d(const Vec2& a, const Vec2& b, const Vec2& c) {
    // z-lift: det(b-a, c-a, e_z) is the 2D orientation, and a + e_z is exact
    return orient3d(Vec3(a.x(), a.y(), 0), Vec3(b.x(), b.y(), 0), Vec3(c.x(), c.y(), 0), Vec3(a.x(), a.y(), 1));
}

// ---------------------------------------------------------------- arcs

/// Vertices along each arc with fractions of cumulative XYZ length (REFERENCE-NOTES §5 step 4).
std::vector<ArcMap> map_arcs(const TetMesh& m, const Embedding& emb, const Complex& cx) {
    std::vector<ArcMap> out(cx.n_arcs());
    std::vector<Edge> edges;
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        ArcMap& am = out[a];
        if (!emb.arc_path(m, Arc{a}, edges, am.verts) || am.verts.size() < 2)
            throw std::runtime_error(str("igm: arc ", a, ": its edges do not form a path between its nodes"));
        double total = 0;
        am.frac.push_back(0);
        for (std::size_t i = 1; i < am.verts.size(); ++i) {
            total += (m.pos(am.verts[i]) - m.pos(am.verts[i - 1])).norm();
            am.frac.push_back(total);
        }
        for (double& f : am.frac) f = total > 0 ? f / total : 0;
        am.frac.back() = 1;
        for (const Vert v : am.verts) am.xyz.push_back(m.pos(v));
    }
    return out;
}

// ---------------------------------------------------------------- patches

/// Mean-value weights (tan(α/2)/|e|) of triangle (i, j, k) at corner i towards j and k. Positive
/// for any non-degenerate triangle; clamped away from zero for needles.
void mean_value_corner(const Vec3& xi, const Vec3& xj, const Vec3& xk, double& wj, double& wk) {
    const Vec3 a = xj - xi, b = xk - xi;
    const double la = a.norm(), lb = b.norm();
    const double sin_ab = a.cross(b).norm();  // |a||b| sin
    const double tan_half = sin_ab > 0 ? (la * lb - a.dot(b)) / sin_ab : 1.0;
    const double t = std::max(tan_half, 1e-12);
    wj = t / std::max(la, 1e-300);
    wk = t / std::max(lb, 1e-300);
}

/// The patch's boundary in (s, t): side k runs from corner k in direction k (s along side 0, t along side 1).
void place_patch_boundary(const Complex& cx, const std::vector<ArcMap>& arcs, Patch p, PatchMap& pm,
                          std::vector<std::uint8_t>& fixed) {
    const std::int64_t A = cx.patch_side_length(p, 0), B = cx.patch_side_length(p, 1);
    if (A != cx.patch_side_length(p, 2) || B != cx.patch_side_length(p, 3))
        throw std::runtime_error(str("igm: patch ", p.v, ": opposite sides have different lengths (", A, " vs ",
                                     cx.patch_side_length(p, 2), ", ", B, " vs ", cx.patch_side_length(p, 3),
                                     "): the quantization is invalid"));
    pm.len_s = A;
    pm.len_t = B;
    const std::array<Vec2, 4> corner{Vec2(0, 0), Vec2(double(A), 0), Vec2(double(A), double(B)), Vec2(0, double(B))};
    const std::array<Vec2, 4> dir{Vec2(1, 0), Vec2(0, 1), Vec2(-1, 0), Vec2(0, -1)};
    for (int k = 0; k < 4; ++k) {
        Vec2 at = corner[k];
        for (const HalfArc h : cx.patch_side(p, k)) {
            const ArcMap& am = arcs[h.arc().v];
            const double len = cx.arc_length[h.arc().v];
            for (std::size_t i = 0; i < am.verts.size(); ++i) {
                const double f = h.reversed() ? 1 - am.frac[i] : am.frac[i];
                const std::uint32_t li = local_index(pm.verts, am.verts[i]);
                if (li == NONE) throw std::runtime_error(str("igm: patch ", p.v, ": arc ", h.arc().v, " vertex ",
                                                             am.verts[i].v, " is not on the patch"));
                // the fixed coordinate stays exact: dir has one zero component
                pm.st[li] = at + (f * len) * dir[k];
                fixed[li] = 1;
            }
            at += len * dir[k];
        }
        // nodes exactly at the corners (rounding of at + f·len·dir at f = 1)
        const Vec2 end = corner[(k + 1) % 4];
        if ((at - end).norm() > 1e-9)
            throw std::runtime_error(str("igm: patch ", p.v, ": side ", k, " does not close up"));
    }
}

/// The patch's own shape in its block-0 chart, scaled per axis onto [0,A]×[0,B] (s along side 0's
/// direction, t along side 1's): where the quantization keeps the patch's proportions this is exactly the
/// integer map, and mean-value weights reproduce affine maps, so Tutte with weights from it returns it.
/// Third coordinate: the chart coordinate along the patch normal (see below).
std::vector<Vec3> patch_reference(const TetMesh& m, const Complex& cx, Patch p, const std::vector<HalfFace>& hfs,
                                  const PatchMap& pm) {
    const Dir ds = cx.patch_side_dir[p.v][0], dt = cx.patch_side_dir[p.v][1];
    const int an = 3 - axis(ds) - axis(dt);
    std::vector<Vec3> ref(pm.verts.size(), Vec3::Zero());
    for (const HalfFace h : hfs) {
        const Tet t = tet_of(h);
        for (const std::uint8_t c : local::face_vert[lf_of(h)]) {
            const Vec3& u = m.tet_uvw[4 * t.v + c];
            ref[local_index(pm.verts, m.vert(t, c))] = Vec3(negative(ds) ? -u[axis(ds)] : u[axis(ds)],
                                                            negative(dt) ? -u[axis(dt)] : u[axis(dt)], u[an]);
        }
    }
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (const Vec3& r : ref) lo = lo.cwiseMin(r), hi = hi.cwiseMax(r);
    const double len[2] = {double(cx.patch_side_length(p, 0)), double(cx.patch_side_length(p, 1))};
    double scale[2];
    for (int k = 0; k < 2; ++k) scale[k] = hi[k] > lo[k] ? len[k] / (hi[k] - lo[k]) : 0.0;
    // The normal coordinate is constant on a patch that is planar in the chart (then the weights are those
    // of the projected shape). Where it is not, it keeps the triangles their extent: after a collapse a
    // patch holds the faces of the zero patches it absorbed, which stand across the patch plane and would
    // project to slivers or folds, with weights ~ 1 / (projected length) that squash the map there.
    const double scale_n = std::sqrt(scale[0] * scale[1]);
    for (Vec3& r : ref) {
        for (int k = 0; k < 2; ++k) r[k] = (r[k] - lo[k]) * scale[k];
        r[2] = (r[2] - lo[2]) * scale_n;
    }
    return ref;
}

/// Triangle (a, b, c) laid flat, isometrically: a at the origin, b on the positive x axis, c above it
/// (counter-clockwise whatever its orientation in space). Pre: non-degenerate.
std::array<Vec2, 3> flatten(const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 u = b - a, w = c - a;
    const double lu = u.norm();
    return {Vec2(0, 0), Vec2(lu, 0), Vec2(u.dot(w) / lu, u.cross(w).norm() / lu)};
}

double area2(const std::array<Vec2, 3>& t) {
    const Vec2 u = t[1] - t[0], w = t[2] - t[0];
    return u.x() * w.y() - u.y() * w.x();
}

/// A reference shape whose area is below this share of its XYZ triangle's (or tet's, in blocks) scaled to
/// the same total is taken as collapsed: the chart no longer gives it room.
constexpr double kCollapsedShare = 1e-2;

/// Reference triangles of the patch untangler: each triangle's scaled chart shape (patch_reference, laid
/// flat) where it has at least kCollapsedShare of the area its XYZ triangle would have at the rectangle's
/// scale, else that XYZ triangle at that scale. Sets `collapsed` to the number of XYZ references; empty
/// when a triangle is degenerate in XYZ (no reference can be built).
std::vector<std::array<Vec2, 3>> patch_untangle_refs(const PatchMap& pm, const std::vector<Vec3>& chart,
                                                     std::uint32_t& collapsed) {
    collapsed = 0;
    double xyz_total = 0;
    std::vector<std::array<Vec2, 3>> xyz, ref;
    for (const auto& t : pm.tris) {
        const Vec3 &a = pm.xyz[t[0]], &b = pm.xyz[t[1]], &c = pm.xyz[t[2]];
        if (!((b - a).cross(c - a).norm() > 0)) return {};
        xyz.push_back(flatten(a, b, c));
        xyz_total += area2(xyz.back());
    }
    const double scale = std::sqrt(2.0 * double(pm.len_s) * double(pm.len_t) / xyz_total);
    for (std::size_t i = 0; i < pm.tris.size(); ++i) {
        const auto& t = pm.tris[i];
        std::array<Vec2, 3> x = xyz[i];
        for (Vec2& q : x) q *= scale;
        const Vec3 &a = chart[t[0]], &b = chart[t[1]], &c = chart[t[2]];
        const bool chart_ok = (b - a).norm() > 0 && (b - a).cross(c - a).norm() > kCollapsedShare * area2(x);
        if (chart_ok) {
            ref.push_back(flatten(a, b, c));
        } else {
            ref.push_back(x);
            ++collapsed;
        }
    }
    return ref;
}

/// The least ratio of mapped to reference area over the patch's triangles (negative where folded).
double least_area_ratio(const PatchMap& pm, const std::vector<Vec2>& st, const std::vector<std::array<Vec2, 3>>& ref) {
    double r = 1e300;
    for (std::size_t i = 0; i < pm.tris.size(); ++i) {
        const auto& t = pm.tris[i];
        r = std::min(r, area2({st[t[0]], st[t[1]], st[t[2]]}) / area2(ref[i]));
    }
    return r;
}

/// Gives a collapse's triangles room on the rectangle. After a collapse a patch holds triangles whose chart
/// is (nearly) degenerate while they keep real extent in XYZ; Tutte weights from the chart squeeze them to
/// ~1e-30 of the rectangle, below anything the block untangler can see (DESIGN, "The pipeline on collapsed
/// complexes"). Where the patch has such triangles or folds, the 2D untangler (Garanzha et al. 2021, the
/// boundary fixed) is run from the Tutte map against patch_untangle_refs; its map is kept only if it folds
/// fewer triangles, or as few and lifts the least mapped/reference area ratio. Patches of seamless inputs
/// have neither, and keep their Tutte map exactly.
void optimise_patch(const std::vector<Vec3>& chart, const std::vector<std::uint8_t>& fixed, PatchMap& pm) {
    std::uint32_t collapsed = 0;
    const std::vector<std::array<Vec2, 3>> ref = patch_untangle_refs(pm, chart, collapsed);
    if (ref.empty() || pm.inverted == 0) return;
    std::vector<Vec2> st = pm.st;
    detail::Untangler<2> u(st, pm.tris, ref, fixed, 0.1);
    detail::untangle_loop(u, 40, 1000, 5, 20);
    std::uint32_t inv = 0;
    for (const auto& t : pm.tris) inv += orient2d(st[t[0]], st[t[1]], st[t[2]]) > 0 ? 0 : 1;
    if (inv < pm.inverted || (inv == pm.inverted && least_area_ratio(pm, st, ref) > least_area_ratio(pm, pm.st, ref))) {
        pm.st = std::move(st);
        pm.inverted = inv;
        pm.optimised = 1;
    }
}

/// One patch: vertices of halfpatch 0's faces, boundary from the arcs, interior by 2D Tutte with
/// mean-value weights (positive; from the scaled chart shape, patch_reference) — a non-symmetric M-matrix:
/// SparseLU.
PatchMap map_patch(const TetMesh& m, const Complex& cx, const std::vector<ArcMap>& arcs, Patch p,
                   const std::vector<HalfFace>& hfs) {
    PatchMap pm;
    for (const HalfFace h : hfs)
        for (const Vert v : m.hf_verts(h)) pm.verts.push_back(v);
    std::sort(pm.verts.begin(), pm.verts.end());
    pm.verts.erase(std::unique(pm.verts.begin(), pm.verts.end()), pm.verts.end());
    const std::size_t n = pm.verts.size();
    pm.st.assign(n, Vec2::Zero());
    for (const Vert v : pm.verts) pm.xyz.push_back(m.pos(v));
    for (const HalfFace h : hfs) {
        const auto f = m.hf_verts(h);
        pm.tris.push_back({local_index(pm.verts, f[0]), local_index(pm.verts, f[1]), local_index(pm.verts, f[2])});
    }
    std::vector<std::uint8_t> fixed(n, 0);
    place_patch_boundary(cx, arcs, p, pm, fixed);

    std::vector<std::uint32_t> unknown(n, NONE);
    std::uint32_t n_free = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (!fixed[i]) unknown[i] = n_free++;
    auto solve = [&](bool mean_value) {
        std::vector<Trip> trips;
        Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(n_free, 2);
        auto add = [&](std::uint32_t i, std::uint32_t j, double w) {
            if (unknown[i] == NONE) return;
            trips.emplace_back(unknown[i], unknown[i], w);
            if (unknown[j] != NONE)
                trips.emplace_back(unknown[i], unknown[j], -w);
            else
                rhs.row(unknown[i]) += w * pm.st[j].transpose();
        };
        const std::vector<Vec3> ref = patch_reference(m, cx, p, hfs, pm);
        for (const auto& t : pm.tris)
            for (int c = 0; c < 3; ++c) {
                const std::uint32_t i = t[c], j = t[(c + 1) % 3], k = t[(c + 2) % 3];
                double wj = 1, wk = 1;
                if (mean_value) mean_value_corner(ref[i], ref[j], ref[k], wj, wk);
                add(i, j, wj);
                add(i, k, wk);
            }
        SpMat L(n_free, n_free);
        L.setFromTriplets(trips.begin(), trips.end());
        Eigen::SparseLU<SpMat> lu;
        lu.compute(L);
        if (lu.info() != Eigen::Success)
            throw std::runtime_error(str("igm: patch ", p.v, ": the Tutte system is singular"));
        const Eigen::MatrixX2d x = lu.solve(rhs);
        for (std::size_t i = 0; i < n; ++i)
            if (unknown[i] != NONE) pm.st[i] = x.row(unknown[i]).transpose();
    };
    auto inverted = [&] {
        std::uint32_t k = 0;
        for (const auto& t : pm.tris) k += orient2d(pm.st[t[0]], pm.st[t[1]], pm.st[t[2]]) > 0 ? 0 : 1;
        return k;
    };
    if (n_free > 0) {
        solve(true);
        // Positive weights make the map injective in exact arithmetic (Floater), but after a collapse the
        // chart triangles lie orders of magnitude apart (the blocks' chart tets span 1e-19 to 2e-2 in
        // volume on s09c_bridge) and the double solve folds the small ones (its patch 34: 105 of 639
        // triangles). Uniform weights are as positive and fold none there: keep the map that folds fewer.
        if (const std::uint32_t mv = inverted(); mv > 0) {
            std::vector<Vec2> mean_value = pm.st;
            solve(false);
            if (inverted() >= mv) pm.st = std::move(mean_value);
        }
    }
    pm.inverted = inverted();
    if (n_free > 0) optimise_patch(patch_reference(m, cx, p, hfs, pm), fixed, pm);
    return pm;
}

// ---------------------------------------------------------------- blocks: frame and boundary

Vec3 to_vec(const IVec3& a) { return Vec3(double(a[0]), double(a[1]), double(a[2])); }

const IVec3* find_node(const BlockMap& bm, Node n) {
    const auto it = std::lower_bound(bm.nodes.begin(), bm.nodes.end(), n,
                                     [](const std::pair<Node, IVec3>& x, Node y) { return x.first < y; });
    return it != bm.nodes.end() && it->first == n ? &it->second : nullptr;
}

/// Node positions of block b from the complex's frames (quantize/block_geometry.hpp: a BFS from corner 0
/// over the halfarcs of its patches, each arc along its patch side's direction in the block's frame).
/// The directions come from the frames, not from the chart: after a collapse an arc need not run along a
/// chart axis (a node shifted along a zero arc drags its arcs off the axes, and a block absorbs the
/// geometry of the zero elements it took over), so the dominant axis of a chord can be the wrong one.
void place_block_nodes(const Embedding& emb, const Complex& cx, Block b, BlockMap& bm) {
    const BlockNodes bn = block_nodes(cx, b);
    if (!bn.inconsistency.empty())
        throw std::runtime_error(str("igm: block ", b.v, ": ", bn.inconsistency, ": the quantization is invalid"));
    std::vector<std::pair<Node, IVec3>> found;
    for (std::size_t e = 0; e < bn.nodes.size(); ++e) {
        if (local_index(bm.verts, emb.node_vert(bn.nodes[e])) == NONE)
            throw std::runtime_error(str("igm: block ", b.v, ": node ", bn.nodes[e].v, " is outside the block"));
        found.push_back({bn.nodes[e], bn.pos[e]});
    }
    std::sort(found.begin(), found.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    bm.nodes = std::move(found);
    const BlockFrame& f = cx.block_frame[b.v];
    const IVec3* top = find_node(bm, f.corner[7]);
    if (!top) throw std::runtime_error(str("igm: block ", b.v, ": corner 7 is not reached from corner 0"));
    bm.size = *top;
    for (int c = 0; c < 8; ++c) {
        const IVec3* at = find_node(bm, f.corner[c]);
        const IVec3 want{(c & 1) ? bm.size[0] : 0, (c & 2) ? bm.size[1] : 0, (c & 4) ? bm.size[2] : 0};
        if (!at || *at != want)
            throw std::runtime_error(str("igm: block ", b.v, ": corner ", c, " (node ", f.corner[c].v,
                                         ") is not at its cuboid corner: the quantization is invalid"));
    }
    for (int k = 0; k < 3; ++k)
        if (bm.size[k] < 1)
            throw std::invalid_argument(str("igm: block ", b.v, " has extent ", bm.size[k], " along axis ", k,
                                            ": zero elements present"));
}

/// The affine maps of the block's patches: origin at the patch's corner 0, e_s and e_t from corners 1, 3.
void place_block_sides(const Complex& cx, Block b, BlockMap& bm) {
    for (const HalfPatch hp : cx.block_patches[b.v]) {
        const Patch p = hp.patch();
        const std::int64_t A = cx.patch_side_length(p, 0), B = cx.patch_side_length(p, 1);
        auto corner = [&](int k) {
            const Node n = cx.halfarc_from(cx.patch_side(p, k).front());
            const IVec3* at = find_node(bm, n);
            if (!at) throw std::runtime_error(str("igm: block ", b.v, ": patch ", p.v, " corner node ", n.v, " unplaced"));
            return *at;
        };
        SideMap sm;
        sm.patch = p;
        sm.origin = corner(0);
        const IVec3 c1 = corner(1), c3 = corner(3);
        for (int k = 0; k < 3; ++k) {
            const std::int64_t ds = c1[k] - sm.origin[k], dt = c3[k] - sm.origin[k];
            if (ds % A != 0 || dt % B != 0)
                throw std::runtime_error(str("igm: block ", b.v, ": patch ", p.v, " is not a rectangle of its side lengths"));
            sm.es[k] = ds / A;
            sm.et[k] = dt / B;
        }
        auto unit = [](const IVec3& e) { return std::abs(e[0]) + std::abs(e[1]) + std::abs(e[2]) == 1; };
        if (!unit(sm.es) || !unit(sm.et))
            throw std::runtime_error(str("igm: block ", b.v, ": patch ", p.v, " is not axis-aligned in the frame"));
        bm.sides.push_back(sm);
    }
    std::sort(bm.sides.begin(), bm.sides.end(), [](const SideMap& x, const SideMap& y) { return x.patch < y.patch; });
}

const SideMap* find_side(const BlockMap& bm, Patch p) {
    for (const SideMap& s : bm.sides)
        if (s.patch == p) return &s;
    return nullptr;
}

/// Frame, nodes, sides and every fixed (boundary) vertex's position of block b; free vertices start at 0.
BlockMap setup_block(const TetMesh& m, const Embedding& emb, const Complex& cx, Block b,
                     const std::vector<Tet>& tets, const Prepared& pr) {
    BlockMap bm;
    for (const Tet t : tets)
        for (int i = 0; i < 4; ++i) bm.verts.push_back(m.vert(t, i));
    std::sort(bm.verts.begin(), bm.verts.end());
    bm.verts.erase(std::unique(bm.verts.begin(), bm.verts.end()), bm.verts.end());
    const std::size_t n = bm.verts.size();
    for (const Tet t : tets) {
        std::array<std::uint32_t, 4> q{};
        for (int i = 0; i < 4; ++i) q[i] = local_index(bm.verts, m.vert(t, i));
        bm.tets.push_back(q);
    }
    for (const Vert v : bm.verts) bm.xyz.push_back(m.pos(v));
    place_block_nodes(emb, cx, b, bm);
    place_block_sides(cx, b, bm);
    bm.igm.assign(n, Vec3::Zero());
    bm.fixed.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const Vert v = bm.verts[i];
        if (const Node nd = emb.node_of(v); nd.valid()) {
            const IVec3* at = find_node(bm, nd);
            if (!at) throw std::runtime_error(str("igm: block ", b.v, ": node ", nd.v, " is not on its boundary"));
            bm.igm[i] = to_vec(*at);
            bm.fixed[i] = 1;
        } else if (const Slot sa = pr.vert_arc[v.v]; sa.cell != NONE) {
            const Arc a{sa.cell};
            const IVec3 *p0 = find_node(bm, cx.arc_node[a.v][0]), *p1 = find_node(bm, cx.arc_node[a.v][1]);
            if (!p0 || !p1) throw std::runtime_error(str("igm: block ", b.v, ": arc ", a.v, " is not on its boundary"));
            const double f = pr.arcs[a.v].frac[sa.index];
            const Vec3 x0 = to_vec(*p0), x1 = to_vec(*p1);
            bm.igm[i] = x0 + f * (x1 - x0);  // exact on the two constant axes
            bm.fixed[i] = 1;
        } else if (const Slot sp = pr.vert_patch[v.v]; sp.cell != NONE) {
            const SideMap* sm = find_side(bm, Patch{sp.cell});
            if (!sm) throw std::runtime_error(str("igm: block ", b.v, ": patch ", sp.cell, " does not face it"));
            const Vec2& st = pr.patches[sp.cell].st[sp.index];
            bm.igm[i] = to_vec(sm->origin) + st.x() * to_vec(sm->es) + st.y() * to_vec(sm->et);
            bm.fixed[i] = 1;
        }
    }
    return bm;
}

Prepared prepare(const TetMesh& m, const Embedding& emb, const Complex& cx) {
    Prepared pr;
    pr.arcs = map_arcs(m, emb, cx);
    pr.vert_arc.assign(m.vert_capacity(), Slot{});
    pr.vert_patch.assign(m.vert_capacity(), Slot{});
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a)
        for (std::size_t i = 1; i + 1 < pr.arcs[a].verts.size(); ++i)
            pr.vert_arc[pr.arcs[a].verts[i].v] = {a, static_cast<std::uint32_t>(i)};
    // one pass over the half-faces and tets (deterministic, id order) instead of per-cell floods
    std::vector<std::vector<HalfFace>> patch_hfs(cx.n_patches());
    pr.block_tets.assign(cx.n_blocks(), {});
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        if (!m.alive(Tet{t})) continue;
        const Block b = emb.block_of(Tet{t});
        if (b.valid()) pr.block_tets[b.v].push_back(Tet{t});
        for (int lf = 0; lf < 4; ++lf) {
            const HalfPatch hp = emb.halfpatch_of(hf(Tet{t}, lf));
            if (hp.valid() && hp.side() == 0) patch_hfs[hp.patch().v].push_back(hf(Tet{t}, lf));
        }
    }
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
        pr.patches.push_back(map_patch(m, cx, pr.arcs, Patch{p}, patch_hfs[p]));
        const PatchMap& pm = pr.patches.back();
        for (std::size_t i = 0; i < pm.verts.size(); ++i)
            if (!emb.on_arc(pm.verts[i]) && !emb.node_of(pm.verts[i]).valid())
                pr.vert_patch[pm.verts[i].v] = {p, static_cast<std::uint32_t>(i)};
    }
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b)
        pr.blocks.push_back(setup_block(m, emb, cx, Block{b}, pr.block_tets[b], pr));
    return pr;
}

/// Bit k (0..3) set when st lies on patch side k.
std::uint8_t patch_side_mask(const PatchMap& pm, const Vec2& st) {
    return static_cast<std::uint8_t>((st.y() == 0 ? 1 : 0) | (st.x() == double(pm.len_s) ? 2 : 0) |
                                     (st.y() == double(pm.len_t) ? 4 : 0) | (st.x() == 0 ? 8 : 0));
}

/// Bit 2k / 2k+1 set when x lies on the low / high side plane of axis k.
std::uint8_t block_side_mask(const BlockMap& bm, const Vec3& x) {
    std::uint8_t mask = 0;
    for (int k = 0; k < 3; ++k) {
        if (x[k] == 0) mask |= static_cast<std::uint8_t>(1u << (2 * k));
        if (x[k] == double(bm.size[k])) mask |= static_cast<std::uint8_t>(1u << (2 * k + 1));
    }
    return mask;
}

Degeneracies find_degeneracies(const TetMesh& m, const Embedding& emb, const Complex& cx, const Prepared& pr) {
    Degeneracies d;
    // patch edges off the arcs with both ends on one patch side
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
        const PatchMap& pm = pr.patches[p];
        for (const auto& t : pm.tris)
            for (int c = 0; c < 3; ++c) {
                const std::uint32_t i = t[c], j = t[(c + 1) % 3];
                if ((patch_side_mask(pm, pm.st[i]) & patch_side_mask(pm, pm.st[j])) == 0) continue;
                const Edge e = m.find_edge(pm.verts[i], pm.verts[j]);
                if (!emb.arc_of(e).valid()) d.edges.push_back(e);
            }
    }
    // block edges off the patches with both ends on one side plane; tets fixed flat or inverted
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) {
        const BlockMap& bm = pr.blocks[b];
        const auto& tets = pr.block_tets[b];
        for (std::size_t ti = 0; ti < tets.size(); ++ti) {
            const auto& q = bm.tets[ti];
            bool interior_edge = false;
            for (int k = 0; k < 6; ++k) {
                const std::uint32_t i = q[local::edge_vert[k][0]], j = q[local::edge_vert[k][1]];
                const Edge e = m.edge(tets[ti], k);
                if (emb.on_patch(e)) continue;
                interior_edge = true;
                if (bm.fixed[i] && bm.fixed[j] &&
                    (block_side_mask(bm, bm.igm[i]) & block_side_mask(bm, bm.igm[j])) != 0)
                    d.edges.push_back(e);
            }
            // an interior face with its three corners fixed on one side plane: the tets on its two sides
            // need their apexes on opposite sides of that plane, one outside the cuboid. Its edges off the
            // patches are split above; a face whose three edges lie on patches needs its own split.
            for (int lf = 0; lf < 4; ++lf) {
                const auto& fv = local::face_vert[lf];
                if (emb.halfpatch_of(hf(tets[ti], lf)).valid()) continue;
                if (!bm.fixed[q[fv[0]]] || !bm.fixed[q[fv[1]]] || !bm.fixed[q[fv[2]]]) continue;
                if ((block_side_mask(bm, bm.igm[q[fv[0]]]) & block_side_mask(bm, bm.igm[q[fv[1]]]) &
                     block_side_mask(bm, bm.igm[q[fv[2]]])) == 0) continue;
                bool edges_on_patches = true;
                for (int k = 0; k < 6; ++k)
                    if (local::edge_vert[k][0] != lf && local::edge_vert[k][1] != lf && !emb.on_patch(m.edge(tets[ti], k)))
                        edges_on_patches = false;
                if (edges_on_patches) d.faces.push_back(hf(tets[ti], lf));
            }
            if (bm.fixed[q[0]] && bm.fixed[q[1]] && bm.fixed[q[2]] && bm.fixed[q[3]] &&
                orient3d(bm.igm[q[0]], bm.igm[q[1]], bm.igm[q[2]], bm.igm[q[3]]) <= 0) {
                // split the longest interior edge (its midpoint becomes free), else the tet itself
                int best = -1;
                double best_len = -1;
                for (int k = 0; k < 6 && interior_edge; ++k) {
                    const Edge e = m.edge(tets[ti], k);
                    if (emb.on_patch(e)) continue;
                    const double len = (m.pos(m.edge_v(e, 0)) - m.pos(m.edge_v(e, 1))).squaredNorm();
                    if (len > best_len) best = k, best_len = len;
                }
                if (best >= 0)
                    d.edges.push_back(m.edge(tets[ti], best));
                else
                    d.tets.push_back(tets[ti]);
            }
        }
    }
    std::sort(d.edges.begin(), d.edges.end());
    d.edges.erase(std::unique(d.edges.begin(), d.edges.end()), d.edges.end());
    std::sort(d.faces.begin(), d.faces.end());
    std::sort(d.tets.begin(), d.tets.end());
    return d;
}

// ---------------------------------------------------------------- blocks: Tutte and untangling

/// Interior vertices by a uniform-weight Tutte embedding (the graph Laplacian is SPD with the boundary fixed).
void tutte_3d(BlockMap& bm, Block b) {
    const std::size_t n = bm.verts.size();
    std::vector<std::uint32_t> unknown(n, NONE);
    std::uint32_t n_free = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (!bm.fixed[i]) unknown[i] = n_free++;
    bm.free_verts = n_free;
    if (n_free == 0) return;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (const auto& q : bm.tets)
        for (const auto& ev : local::edge_vert) {
            const std::uint32_t i = q[ev[0]], j = q[ev[1]];
            edges.emplace_back(std::min(i, j), std::max(i, j));
        }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    std::vector<Trip> trips;
    Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(n_free, 3);
    auto add = [&](std::uint32_t i, std::uint32_t j) {
        if (unknown[i] == NONE) return;
        trips.emplace_back(unknown[i], unknown[i], 1.0);
        if (unknown[j] != NONE)
            trips.emplace_back(unknown[i], unknown[j], -1.0);
        else
            rhs.row(unknown[i]) += bm.igm[j].transpose();
    };
    for (const auto& [i, j] : edges) {
        add(i, j);
        add(j, i);
    }
    SpMat L(n_free, n_free);
    L.setFromTriplets(trips.begin(), trips.end());
    Eigen::SimplicialLDLT<SpMat> ldlt;
    ldlt.compute(L);
    if (ldlt.info() != Eigen::Success)
        throw std::runtime_error(str("igm: block ", b.v, ": the Tutte system is singular (an interior vertex "
                                     "without a path to the boundary)"));
    const Eigen::MatrixX3d x = ldlt.solve(rhs);
    for (std::size_t i = 0; i < n; ++i)
        if (unknown[i] != NONE) bm.igm[i] = x.row(unknown[i]).transpose();
}

/// The reference shape of each tet: its block-chart corners scaled per axis onto the cuboid, or (with
/// `xyz_where_flat`), where that
/// shape has under kCollapsedShare of the tet's XYZ volume at the cuboid's scale (a collapse left it flat in
/// the chart while it keeps its extent in XYZ), the XYZ corners at that scale: a flat reference gives the
/// tet neither weight nor room (coarsest, without → with: s15c_cylinder 3/5 → 5/5 blocks bijective,
/// n04c_transition_prism 3/4 → 4/4).
std::vector<std::array<Vec3, 4>> reference_shapes(const TetMesh& m, const std::vector<Tet>& tets, const BlockMap& bm,
                                                  bool xyz_where_flat) {
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (const Tet t : tets)
        for (int i = 0; i < 4; ++i) {
            lo = lo.cwiseMin(m.tet_uvw[4 * t.v + i]);
            hi = hi.cwiseMax(m.tet_uvw[4 * t.v + i]);
        }
    Vec3 scale;
    for (int k = 0; k < 3; ++k) scale[k] = hi[k] > lo[k] ? double(bm.size[k]) / (hi[k] - lo[k]) : 1.0;
    auto vol = [](const std::array<Vec3, 4>& r) { return (r[1] - r[0]).cross(r[2] - r[0]).dot(r[3] - r[0]); };
    // XYZ shapes at the cuboid's scale, for the tets a collapse left flat in the chart
    double xyz_total = 0;
    for (const Tet t : tets) xyz_total += vol({m.pos(m.vert(t, 0)), m.pos(m.vert(t, 1)), m.pos(m.vert(t, 2)), m.pos(m.vert(t, 3))});
    const double xyz_scale =
        std::cbrt(6.0 * double(bm.size[0]) * double(bm.size[1]) * double(bm.size[2]) / std::max(xyz_total, 1e-300));
    std::vector<std::array<Vec3, 4>> ref;
    ref.reserve(tets.size());
    for (const Tet t : tets) {
        std::array<Vec3, 4> r, x;
        for (int i = 0; i < 4; ++i) {
            r[i] = (m.tet_uvw[4 * t.v + i] - lo).cwiseProduct(scale);
            x[i] = m.pos(m.vert(t, i)) * xyz_scale;
        }
        ref.push_back(!xyz_where_flat || vol(r) > kCollapsedShare * vol(x) ? r : x);
    }
    return ref;
}

/// Untangles bm from its current map against `ref` with `opt`; keeps the result where it leaves fewer tets
/// inverted (exact).
void untangle_if_better(BlockMap& bm, const std::vector<std::array<Vec3, 4>>& ref, const IgmOptions& opt) {
    std::vector<Vec3> x = bm.igm;
    const std::uint32_t rounds = untangle(x, bm.tets, ref, bm.fixed, opt);
    if (const std::uint32_t inv = count_inverted(x, bm.tets); inv < bm.inverted_final) {
        bm.igm = std::move(x);
        bm.inverted_final = inv;
    }
    bm.untangle_rounds += rounds;
}

}  // namespace

/// The block-local stage for a block the untanglers leave with a few tets inverted
/// (IgmOptions::local_max_inverted): projected Newton (Untangler::newton_region) on the free vertices
/// within IgmOptions::newton_rings rings of the inverted tets, every reference the regular tet of the mean
/// volume (equal weights); while tets stay inverted, the longest edge (in the map) off the block's boundary of each is split
/// at its midpoint in the block's own tet list (in the map and in XYZ, so the map stays piecewise linear
/// over a refinement of the block's tets) and Newton runs again, up to IgmOptions::local_passes times.
/// Why: those tets are stuck with every free vertex's star kernel empty (no single move helps) and,
/// with the boundary as it is, no joint move either — Newton drives their det J to 0 from below as ε
/// shrinks (s09c_bridge coarsest block 5 after two refinement rounds: 2 tets at det J → −3e-9). A split
/// gives the fold a free vertex to bend around. Unlike the mesh refinement rounds it keeps the map it
/// starts from, so it does not restart from Tutte. Where it fails bm is left exactly as it came, so the
/// mesh refinement rounds see main's block (keeping Newton's fewer-inverted positions there changed which
/// tets those rounds split: cylinder coarsest 5/5 -> 4/5 bijective).
bool refine_block_locally(BlockMap& bm, const IgmOptions& opt) {
    std::vector<Vec3> x = bm.igm, xyz = bm.xyz;
    std::vector<std::uint8_t> fixed = bm.fixed;
    std::vector<std::array<std::uint32_t, 4>> tets = bm.tets;
    const double vol = double(bm.size[0]) * double(bm.size[1]) * double(bm.size[2]) / double(tets.size());
    const double a = std::cbrt(6.0 * std::sqrt(2.0) * vol);  // edge of the regular tet of volume vol
    const std::array<Vec3, 4> regular{Vec3(0, 0, 0), Vec3(a, 0, 0), Vec3(a / 2, a * std::sqrt(3.0) / 2, 0),
                                      Vec3(a / 2, a * std::sqrt(3.0) / 6, a * std::sqrt(2.0 / 3.0))};
    std::vector<std::array<Vec3, 4>> ref(tets.size(), regular);
    // edges on the block's boundary: those of faces in one tet only
    std::vector<std::pair<std::uint32_t, std::uint32_t>> boundary;
    {
        std::vector<std::array<std::uint32_t, 3>> faces;
        for (const auto& q : tets)
            for (const auto& fv : local::face_vert) {
                std::array<std::uint32_t, 3> f{q[fv[0]], q[fv[1]], q[fv[2]]};
                std::sort(f.begin(), f.end());
                faces.push_back(f);
            }
        std::sort(faces.begin(), faces.end());
        for (std::size_t k = 0; k < faces.size();) {
            std::size_t e = k;
            while (e < faces.size() && faces[e] == faces[k]) ++e;
            if (e - k == 1) {
                const auto& f = faces[k];
                boundary.insert(boundary.end(), {{f[0], f[1]}, {f[0], f[2]}, {f[1], f[2]}});
            }
            k = e;
        }
        std::sort(boundary.begin(), boundary.end());
        boundary.erase(std::unique(boundary.begin(), boundary.end()), boundary.end());
    }
    std::uint32_t splits = 0;
    for (std::uint32_t pass = 0;; ++pass) {
        {
            detail::Untangler<3> u(x, tets, ref, fixed, opt.theta);
            Eigen::VectorXd X = u.pack();
            u.newton_region(X, opt.newton_rings, opt.newton_rounds, opt.newton_iters);
            u.unpack(X);
        }
        std::vector<std::pair<std::uint32_t, std::uint32_t>> split;
        bool inverted = false;
        for (const auto& q : tets) {
            if (orient3d(x[q[0]], x[q[1]], x[q[2]], x[q[3]]) > 0) continue;
            inverted = true;
            // its longest edge (in the map) off the boundary: splitting all six of them grew the tets
            // ~50% a pass and took longer (block 6 of the bridge: 1636 vs 1368 tets after, 2.0 vs 0.5 s)
            double longest = -1;
            std::pair<std::uint32_t, std::uint32_t> pick{NONE, NONE};
            for (const auto& ev : local::edge_vert) {
                const std::pair<std::uint32_t, std::uint32_t> e{std::min(q[ev[0]], q[ev[1]]), std::max(q[ev[0]], q[ev[1]])};
                if (std::binary_search(boundary.begin(), boundary.end(), e)) continue;
                if (const double l = (x[e.first] - x[e.second]).squaredNorm(); l > longest) longest = l, pick = e;
            }
            if (pick.first != NONE) split.push_back(pick);
        }
        if (!inverted) {
            bm.igm = std::move(x);
            bm.xyz = std::move(xyz);
            bm.fixed = std::move(fixed);
            bm.tets = std::move(tets);
            bm.verts.resize(bm.igm.size(), Vert{});
            bm.free_verts += splits;
            bm.inverted_final = 0;
            bm.local_splits = splits;
            return true;
        }
        if (pass == opt.local_passes || split.empty()) return false;
        std::sort(split.begin(), split.end());
        split.erase(std::unique(split.begin(), split.end()), split.end());
        // the tets around each edge, found once per pass (tets appended by this pass's earlier splits are
        // searched too: an edge of a split tet's child is looked up in the current list)
        for (const auto& [i, j] : split) {
            const auto mid = static_cast<std::uint32_t>(x.size());
            x.push_back(0.5 * (x[i] + x[j]));
            xyz.push_back(0.5 * (xyz[i] + xyz[j]));
            fixed.push_back(0);
            const std::size_t n0 = tets.size();
            for (std::size_t t = 0; t < n0; ++t) {
                int ci = -1, cj = -1;
                for (int k = 0; k < 4; ++k) {
                    if (tets[t][k] == i) ci = k;
                    if (tets[t][k] == j) cj = k;
                }
                if (ci < 0 || cj < 0) continue;
                std::array<std::uint32_t, 4> q2 = tets[t];
                std::array<Vec3, 4> r2 = ref[t];
                const Vec3 rm = 0.5 * (ref[t][ci] + ref[t][cj]);
                tets[t][cj] = mid, ref[t][cj] = rm;  // the child with i
                q2[ci] = mid, r2[ci] = rm;            // the child with j
                tets.push_back(q2);
                ref.push_back(r2);
            }
            ++splits;
        }
    }
}

namespace {

void map_block(const TetMesh& m, const std::vector<Tet>& tets, BlockMap& bm, Block b, const IgmOptions& opt) {
    tutte_3d(bm, b);
    bm.inverted_tutte = count_inverted(bm.igm, bm.tets);
    bm.inverted_final = bm.inverted_tutte;
    if (!opt.untangle || bm.free_verts == 0) return;
    // First the map that needs no collapse handling — chart references, L-BFGS only — so a block it makes
    // bijective keeps exactly that map (every zero-free sample); the rest only where it leaves tets inverted.
    IgmOptions plain = opt;
    plain.vertex_rounds = 0;
    bm.untangle_rounds = untangle(bm.igm, bm.tets, reference_shapes(m, tets, bm, false), bm.fixed, plain);
    bm.inverted_final = count_inverted(bm.igm, bm.tets);
    if (bm.inverted_final > 0) {
        // The chart shapes weight each tet by its chart volume: after a collapse the refinement it left
        // has tets many orders of magnitude smaller than the rest, whose inversions the energy then barely
        // sees. Retry with every tet's reference the regular tet of the mean volume (equal weights).
        const double vol = double(bm.size[0]) * double(bm.size[1]) * double(bm.size[2]) / double(bm.tets.size());
        const double a = std::cbrt(6.0 * std::sqrt(2.0) * vol);  // edge of the regular tet of volume vol
        const std::array<Vec3, 4> regular{Vec3(0, 0, 0), Vec3(a, 0, 0), Vec3(a / 2, a * std::sqrt(3.0) / 2, 0),
                                          Vec3(a / 2, a * std::sqrt(3.0) / 6, a * std::sqrt(2.0 / 3.0))};
        untangle_if_better(bm, std::vector<std::array<Vec3, 4>>(bm.tets.size(), regular), plain);
    }
    // Around a collapse: XYZ references for the tets flat in the chart, and the vertex sweeps
    if (bm.inverted_final > 0 && opt.vertex_rounds > 0) untangle_if_better(bm, reference_shapes(m, tets, bm, true), opt);
    if (bm.inverted_final > 0 && bm.inverted_final <= opt.local_max_inverted) (void)refine_block_locally(bm, opt);
}

/// Runs f(0..n-1) on up to `threads` threads; f writes only its own slot. Rethrows the lowest index's
/// exception, so errors are deterministic too.
template <class F>
void parallel_for(std::size_t n, unsigned threads, F&& f) {
    std::vector<std::exception_ptr> err(n);
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (std::size_t i; (i = next.fetch_add(1)) < n;) {
            try {
                f(i);
            } catch (...) {
                err[i] = std::current_exception();
            }
        }
    };
    const unsigned k = std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(n)));
    std::vector<std::thread> pool;
    for (unsigned i = 1; i < k; ++i) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    for (const auto& e : err)
        if (e) std::rethrow_exception(e);
}

/// A mutable copy of the mesh with a copy of the embedding listening, for refinement.
struct Work {
    TetMesh mesh;
    Embedding emb;
    Work(const TetMesh& m, const Embedding& e) : mesh(m), emb(e) { mesh.listener = &emb; }
    Work(const Work&) = delete;
    Work& operator=(const Work&) = delete;
};

}  // namespace

// ---------------------------------------------------------------- untangling (Garanzha et al. 2021)

std::uint32_t untangle(std::vector<Vec3>& x, const std::vector<std::array<std::uint32_t, 4>>& tets,
                       const std::vector<std::array<Vec3, 4>>& ref, const std::vector<std::uint8_t>& fixed,
                       const IgmOptions& opt) {
    detail::Untangler<3> u(x, tets, ref, fixed, opt.theta);
    return detail::untangle_loop(u, opt.max_rounds, opt.max_lbfgs, opt.stall_rounds, opt.vertex_rounds);
}

std::uint32_t count_inverted(const std::vector<Vec3>& x, const std::vector<std::array<std::uint32_t, 4>>& tets) {
    std::uint32_t n = 0;
    for (const auto& q : tets) n += orient3d(x[q[0]], x[q[1]], x[q[2]], x[q[3]]) > 0 ? 0 : 1;
    return n;
}

std::uint32_t zero_arcs(const Complex& cx) {
    std::uint32_t n = 0;
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        if (cx.arc_length[a] == Complex::kUnset || cx.arc_length[a] < 0)
            throw std::invalid_argument(str("igm: arc ", a, " has no length: a quantization is needed"));
        n += cx.arc_length[a] == 0 ? 1 : 0;
    }
    return n;
}

Degeneracies forced_degeneracies(const TetMesh& m, const Embedding& emb, const Complex& cx) {
    return find_degeneracies(m, emb, cx, prepare(m, emb, cx));
}

namespace {


/// Splits that give the untangler room in the given blocks: every edge off the patches with both ends
/// fixed (in every tet of the block); then per inverted tet without such an edge every face off the patches
/// with three fixed corners, else the longest edge off the patches, else the tet (REFERENCE-NOTES §5 step 9.4).
Degeneracies refinement_for_inverted(const TetMesh& m, const Embedding& emb, const Prepared& pr,
                                     const std::vector<std::size_t>& blocks, bool whole_block) {
    Degeneracies d;
    for (const std::size_t b : blocks) {
        const BlockMap& bm = pr.blocks[b];
        const auto& tets = pr.block_tets[b];
        for (std::size_t ti = 0; ti < tets.size(); ++ti) {
            const auto& q = bm.tets[ti];
            const Tet t = tets[ti];
            const std::size_t before = d.edges.size() + d.faces.size();
            // with whole_block, every edge off the patches between two fixed vertices in the block: such an
            // edge pins its tets between boundary points, and around a collapse nearly every tet has one
            // (s09c_bridge coarsest block 5: 43 free vertices in 1083 tets). Splitting only the inverted
            // tets' edges left the next round as stuck (s09c 6/8 blocks bijective; the whole block: 7/8)
            const bool positive = orient3d(bm.igm[q[0]], bm.igm[q[1]], bm.igm[q[2]], bm.igm[q[3]]) > 0;
            if (positive && !whole_block) continue;
            for (int k = 0; k < 6; ++k) {
                const Edge e = m.edge(t, k);
                if (!emb.on_patch(e) && bm.fixed[q[local::edge_vert[k][0]]] && bm.fixed[q[local::edge_vert[k][1]]])
                    d.edges.push_back(e);
            }
            if (positive) continue;
            for (int lf = 0; lf < 4 && d.edges.size() + d.faces.size() == before; ++lf) {
                const auto& fv = local::face_vert[lf];
                if (!emb.halfpatch_of(hf(t, lf)).valid() && bm.fixed[q[fv[0]]] && bm.fixed[q[fv[1]]] && bm.fixed[q[fv[2]]])
                    d.faces.push_back(hf(t, lf));
            }
            if (d.edges.size() + d.faces.size() != before) continue;
            int best = -1;
            double best_len = -1;
            for (int k = 0; k < 6; ++k) {
                const Edge e = m.edge(t, k);
                if (emb.on_patch(e)) continue;
                const double len = (m.pos(m.edge_v(e, 0)) - m.pos(m.edge_v(e, 1))).squaredNorm();
                if (len > best_len) best = k, best_len = len;
            }
            if (best >= 0)
                d.edges.push_back(m.edge(t, best));
            else
                d.tets.push_back(t);
        }
    }
    std::sort(d.edges.begin(), d.edges.end());
    d.edges.erase(std::unique(d.edges.begin(), d.edges.end()), d.edges.end());
    std::sort(d.faces.begin(), d.faces.end());
    std::sort(d.tets.begin(), d.tets.end());
    return d;
}

/// Applies the splits to the work copy (skipping elements an earlier split of this batch replaced or
/// refused); returns how many were made. Faces and tets go first: their ids are stable under edge splits
/// of other elements only as long as they are alive, which is checked.
std::uint32_t apply_splits(Work& w, const Degeneracies& d) {
    std::uint32_t n = 0;
    for (const HalfFace h : d.faces)
        if (w.mesh.alive(tet_of(h)) && split_face(w.mesh, h, Eigen::Vector3d::Constant(1.0 / 3)).ok()) ++n;
    for (const Tet t : d.tets)
        if (w.mesh.alive(t) && split_tet(w.mesh, t, Eigen::Vector4d::Constant(0.25)).ok()) ++n;
    for (const Edge e : d.edges)
        if (w.mesh.alive(e) && split_edge(w.mesh, e, 0.5).ok()) ++n;
    return n;
}

}  // namespace

IntegerGridMap compute_igm(const TetMesh& m, const Embedding& emb, const Complex& cx, const IgmOptions& opt) {
    if (const std::uint32_t z = zero_arcs(cx); z > 0)
        throw std::invalid_argument(str("igm: ", z, " arcs of length 0: zero elements present: collapse is needed"));
    IntegerGridMap out;
    std::unique_ptr<Work> work;
    const TetMesh* mp = &m;
    const Embedding* ep = &emb;
    auto working_copy = [&]() -> Work& {
        if (!work) {
            work = std::make_unique<Work>(m, emb);
            mp = &work->mesh;
            ep = &work->emb;
        }
        return *work;
    };
    Prepared pr = prepare(m, emb, cx);
    for (int round = 0; round < 6; ++round) {
        const Degeneracies d = find_degeneracies(*mp, *ep, cx, pr);
        if (d.empty()) break;
        out.splits += apply_splits(working_copy(), d);
        pr = prepare(*mp, *ep, cx);
    }
    const unsigned threads = opt.threads ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::size_t> todo(pr.blocks.size());
    for (std::size_t b = 0; b < todo.size(); ++b) todo[b] = b;
    for (std::uint32_t attempt = 0;; ++attempt) {
        parallel_for(todo.size(), threads, [&](std::size_t i) {
            const std::size_t b = todo[i];
            map_block(*mp, pr.block_tets[b], pr.blocks[b], Block{static_cast<std::uint32_t>(b)}, opt);
            pr.blocks[b].refinements = attempt;
        });
        std::vector<std::size_t> bad;
        for (const std::size_t b : todo)
            if (!pr.blocks[b].bijective()) bad.push_back(b);
        if (bad.empty() || attempt == opt.max_refinements) break;
        // refine where the map stayed inverted and map those blocks again; the other blocks' tets are
        // untouched by splits inside these blocks (interior elements), so their maps stay valid
        // the first round as before (inverted tets only), so a block it repairs keeps that map; the
        // whole block from the second on (cutsphere --block-structured: 3 inverted hexes, 10 when the first
        // round splits the whole block)
        const Degeneracies d = refinement_for_inverted(*mp, *ep, pr, bad, attempt > 0);
        const std::uint32_t made = apply_splits(working_copy(), d);
        if (made == 0) break;
        out.splits += made;
        Prepared next = prepare(*mp, *ep, cx);
        for (std::size_t b = 0; b < next.blocks.size(); ++b)
            if (!std::binary_search(bad.begin(), bad.end(), b)) next.blocks[b] = std::move(pr.blocks[b]);
        pr = std::move(next);
        todo = std::move(bad);
    }
    out.arcs = std::move(pr.arcs);
    out.patches = std::move(pr.patches);
    out.blocks = std::move(pr.blocks);
    return out;
}

std::uint32_t IntegerGridMap::bijective_blocks() const {
    std::uint32_t n = 0;
    for (const auto& b : blocks) n += b.bijective() ? 1 : 0;
    return n;
}

std::uint32_t IntegerGridMap::bijective_blocks_after_tutte() const {
    std::uint32_t n = 0;
    for (const auto& b : blocks) n += b.inverted_tutte == 0 ? 1 : 0;
    return n;
}

double IntegerGridMap::bijective_blocks_percent() const {
    return blocks.empty() ? 100.0 : 100.0 * bijective_blocks() / static_cast<double>(blocks.size());
}

}  // namespace hexc::igm
