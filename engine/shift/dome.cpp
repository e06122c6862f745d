// The dome lift-off shared by NODEARCPATCHSHIFT and the two-edge ARCPATCHSHIFT: a patch leaves a vertex v
// through the tets of one block at v between its faces there and the rest of the star (see detail.hpp).
#include <algorithm>

#include "core/epoch_set.hpp"
#include "mesh/ops.hpp"
#include "shift/detail.hpp"

namespace hexc::shift_detail {

using local::edge_of;

namespace {

/// Whether local face lf of t (a face through v, lv = v's local index) is the wall (v, wall[0], wall[1]).
bool is_wall(const TetMesh& m, Tet t, int lv, int lf, const DomeLimits& lim) {
    if (!lim.wall[0].valid()) return false;
    for (int i = 0; i < 4; ++i) {
        if (i == lv || i == lf) continue;
        const Vert x = m.vert(t, i);
        if (x != lim.wall[0] && x != lim.wall[1]) return false;
    }
    return true;
}

}  // namespace

void dome_of(const TetMesh& m, const Embedding& emb, Vert v, const DomeLimits& lim, Tet t0, std::vector<Tet>& dome) {
    // the refinement loop of dome_shift floods again after every split: membership by hash, not by scan
    thread_local EpochSet in_dome;
    in_dome.begin();
    in_dome.insert(t0.v);
    dome.assign(1, t0);
    for (std::size_t i = 0; i < dome.size(); ++i) {
        const Tet t = dome[i];
        const int lv = m.local_vert(t, v);
        for (int lf = 0; lf < 4; ++lf) {
            if (lf == lv || emb.patch_of(hf(t, lf)).valid() || is_wall(m, t, lv, lf, lim)) continue;
            const HalfFace o = m.opp(hf(t, lf));
            if (o.valid() && in_dome.insert(tet_of(o).v)) dome.push_back(tet_of(o));
        }
    }
}

int analyse_dome(const TetMesh& m, const Embedding& emb, Patch p, Vert v, const DomeLimits& lim, Tet t0,
                 std::vector<Tet>& dome, std::vector<Vert>& rim, DomeFix* first) {
    dome_of(m, emb, v, lim, t0, dome);
    thread_local EpochSet rim_set;
    rim_set.begin();
    rim.clear();
    for (const Tet t : dome) {
        const int lv = m.local_vert(t, v);
        for (int lf = 0; lf < 4; ++lf) {
            if (lf == lv) continue;
            const Patch q = emb.patch_of(hf(t, lf));
            if (!q.valid()) continue;
            if (q != p) return -1;
            for (int i = 0; i < 4; ++i) {
                if (i == lf || i == lv) continue;
                if (emb.arc_of(m.edge(t, edge_of[lv][i])).valid()) return -1;
                if (rim_set.insert(m.vert(t, i).v)) rim.push_back(m.vert(t, i));
            }
        }
    }
    auto on_rim = [&](Vert x) { return rim_set.contains(x.v); };
    int bad = 0;
    auto note = [&](DomeFix::Kind k, Tet t, int local) {
        if (first && bad == 0) *first = DomeFix{k, t, local};
        ++bad;
    };
    if (first) *first = DomeFix{};
    for (const Tet t : dome) {
        const int lv = m.local_vert(t, v);
        // ceiling vertices off the rim: must be free
        for (int i = 0; i < 4; ++i) {
            const Vert x = m.vert(t, i);
            if (i == lv || on_rim(x) || free_vertex(emb, x)) continue;
            if (x == lim.keep) return -1;
            note(DomeFix::spoke, t, i);
        }
        // ceiling edges between rim vertices whose face through v is inside the dome: must be free
        for (int lf = 0; lf < 4; ++lf) {
            // the wall's outer edge is the arc the lifted patch attaches to: never refined away
            if (lf == lv || emb.patch_of(hf(t, lf)).valid() || is_wall(m, t, lv, lf, lim)) continue;
            int a = -1, b = -1;
            for (int i = 0; i < 4; ++i)
                if (i != lf && i != lv) (a < 0 ? a : b) = i;
            const Edge ce = m.edge(t, edge_of[a][b]);
            if (on_rim(m.vert(t, a)) && on_rim(m.vert(t, b)) && (emb.arc_of(ce).valid() || emb.patch_faces_at(ce) > 0))
                note(DomeFix::face, t, lf);
        }
        // the ceiling face itself already in a patch
        if (emb.patch_of(hf(t, lv)).valid()) note(DomeFix::tet, t, lv);
    }
    return bad;
}

Tet seed_at(const TetMesh& m, const Embedding& emb, Vert v, Patch p, int side) {
    std::vector<Tet> star;
    m.vert_star(v, star);
    for (const Tet t : star)
        for (int lf = 0; lf < 4; ++lf)
            if (m.vert(t, lf) != v && emb.halfpatch_of(hf(t, lf)) == HalfPatch(p, side)) return t;
    return {};
}

ShiftRefusal dome_shift(TetMesh& m, Embedding& emb, Patch p, Vert v, const DomeLimits& lim, Tet t0, ShiftStats& st,
                        DirtyVerts& dirty, const char*& stage) {
    int side = -1;
    for (int lf = 0; lf < 4 && side < 0; ++lf)
        if (emb.patch_of(hf(t0, lf)) == p && m.vert(t0, lf) != v) side = emb.halfpatch_of(hf(t0, lf)).side();
    if (side < 0) return ShiftRefusal::not_incident;
    std::vector<Tet> dome;
    std::vector<Vert> rim;
    for (int guard = 0;; ++guard) {
        DomeFix fix;
        if (analyse_dome(m, emb, p, v, lim, t0, dome, rim, &fix) < 0) return ShiftRefusal::not_supported;
        if (fix.kind == DomeFix::none) break;
        // each split turns one element of the ceiling free, so the count is bounded by the ceiling's size
        if (guard > 4 * static_cast<int>(dome.size()) + 64) return failed(stage, "dome: refinement does not end");
        const int lv = m.local_vert(fix.t, v);
        if (fix.kind == DomeFix::spoke) {
            const SplitEdgeResult r = split_edge(m, m.edge(fix.t, edge_of[lv][fix.local]), 0.5);
            if (!r.ok()) return failed(stage, "dome: a spoke split was refused");
            ++st.edge_splits, ++st.by_rule[0], dirty.push_back(r.v);
        } else if (fix.kind == DomeFix::face) {
            const SplitFaceResult r = split_face(m, hf(fix.t, fix.local), Eigen::Vector3d::Constant(1.0 / 3.0));
            if (!r.ok()) return failed(stage, "dome: a face split was refused");
            ++st.face_splits, ++st.by_rule[1], dirty.push_back(r.v);
        } else {
            const SplitTetResult r = split_tet(m, fix.t, Eigen::Vector4d::Constant(0.25));
            if (!r.ok()) return failed(stage, "dome: a tet split was refused");
            ++st.tet_splits, ++st.by_rule[3], dirty.push_back(r.v);
        }
        // splits renumber tets: seed again at a tet with a face of p through v seen from the same side
        t0 = seed_at(m, emb, v, p, side);
        if (!t0.valid()) return failed(stage, "dome: no seed after refinement");
    }
    // the shift: all dome tets at once
    const Complex& cx = emb.complex();
    const int s = side;
    const Block from = cx.patch_block[p.v][s], to = cx.patch_block[p.v][1 - s];
    // charts first, in flood order from the floor, each tet against a neighbour already in `to`'s chart
    // (a dome is connected through its tets, so every pass that is not the last transports at least one)
    thread_local EpochSet moved;
    moved.begin();
    std::vector<char> done(dome.size(), 0);
    for (std::size_t left = dome.size(), before = 0; left > 0 && left != before;) {
        before = left;
        for (std::size_t i = 0; i < dome.size(); ++i) {
            if (done[i]) continue;
            const Tet t = dome[i];
            for (int lf = 0; lf < 4 && !done[i]; ++lf) {
                const HalfFace o = m.opp(hf(t, lf));
                if (!o.valid()) continue;
                if (emb.patch_of(hf(t, lf)) != p && !moved.contains(tet_of(o).v)) continue;
                shift_detail::transport_chart_from(m, emb, p, s, t, lf);
                done[i] = 1;
                moved.insert(t.v);
                --left;
            }
        }
    }
    HalfFace new_side0;
    Tet outside;
    for (const Tet t : dome) {
        const int lv = m.local_vert(t, v);
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(t, lf);
            if (emb.patch_of(h) == p) emb.assign_face(m, h, HalfPatch{});
            else if (lf == lv) {
                emb.assign_face(m, h, HalfPatch(p, 1 - s));
                new_side0 = s == 1 ? h : m.opp(h);
                if (m.opp(h).valid()) outside = tet_of(m.opp(h));
            }
        }
        emb.move_tet(t, to);
        ++st.patch_shifts;
    }
    if (std::find(dome.begin(), dome.end(), emb.block_anchor(from)) != dome.end() && outside.valid())
        emb.set_block_anchor(from, outside);
    if (new_side0.valid()) emb.set_patch_anchor(p, new_side0);
    return ShiftRefusal::none;
}

}  // namespace hexc::shift_detail
