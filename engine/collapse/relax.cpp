#include "collapse/relax.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <set>
#include <utility>
#include <vector>

#include "check/check_embedding.hpp"
#include "check/check_tmesh.hpp"
#include "core/str.hpp"

namespace hexc::collapse {

namespace {

constexpr std::uint8_t kFixed = flag_feature | flag_singular | flag_critical;
constexpr int kMaxRollbacks = 3;

/// Parametric length of e in the chart of a tet holding it (the same in every such tet: rigid transitions).
double param_length(const TetMesh& m, Edge e) {
    const Tet t = tet_of(m.edge_hf[e.v]);
    const int a = m.local_vert(t, m.edge_v(e, 0)), b = m.local_vert(t, m.edge_v(e, 1));
    return (m.tet_uvw[4 * t.v + a] - m.tet_uvw[4 * t.v + b]).norm();
}

/// Parametric area of the face of h in h's tet's chart.
double param_area(const TetMesh& m, HalfFace h) {
    const Tet t = tet_of(h);
    const auto& f = local::face_vert[lf_of(h)];
    const Vec3& p0 = m.tet_uvw[4 * t.v + f[0]];
    return 0.5 * (m.tet_uvw[4 * t.v + f[1]] - p0).cross(m.tet_uvw[4 * t.v + f[2]] - p0).norm();
}

/// A half-face of the face (u, v, w), found around edge uv; invalid when the face does not exist. A
/// boundary face has one half-face, an interior one is returned from the first ring tet holding w.
HalfFace face_of(const TetMesh& m, Edge uv, Vert w, std::vector<RingTet>& ring) {
    m.edge_ring(uv, ring);
    for (const RingTet& r : ring) {
        if (m.vert(r.t, r.lc) == w) return hf(r.t, r.ld);
        if (m.vert(r.t, r.ld) == w) return hf(r.t, r.lc);
    }
    return {};
}

/// A PATCHSHIFT candidate of patch p through tet c: c's faces in p (all seen from one side), and whether
/// the toggle keeps the embedding valid without refinement (patch_shift_is_clean, shift.hpp).
struct PatchCandidate {
    int k = 0;              ///< faces of c in p
    double gain = 0;        ///< area of those faces minus the area of the others
    double in_area = 0;
    bool clean = false;
};

PatchCandidate patch_candidate(const TetMesh& m, const Embedding& emb, Patch p, Tet c) {
    PatchCandidate pc;
    int side = -1;
    double out_area = 0;
    for (int lf = 0; lf < 4; ++lf) {
        const HalfPatch hp = emb.halfpatch_of(hf(c, lf));
        if (hp.valid() && hp.patch() == p) {
            if (side >= 0 && hp.side() != side) return {};  // c sees p from both sides
            side = hp.side();
            ++pc.k;
            pc.in_area += param_area(m, hf(c, lf));
        } else {
            if (hp.valid()) return {};  // a face on another patch: the base operator's overlap
            out_area += param_area(m, hf(c, lf));
        }
    }
    pc.gain = pc.in_area - out_area;
    pc.clean = pc.k >= 2 && patch_shift_is_clean(m, emb, p, c);
    return pc;
}

/// One run of the pass; `skip` holds the ordinals of attempted shifts to leave out (after rollbacks).
class Relaxer {
public:
    Relaxer(const Complex& cx, TetMesh& m, Embedding& emb, const RelaxOptions& opt, RelaxStats& st,
            const std::set<std::uint64_t>& skip)
        : cx_(cx), m_(m), emb_(emb), opt_(opt), st_(st), skip_(skip) {}

    /// 1: done; 0: a shift failed mid-way (its ordinal in failed_ordinal); -1: a check failed (error).
    int run() {
        std::vector<Arc> arcs;
        for (std::uint32_t a = 0; a < cx_.n_arcs(); ++a) arcs.push_back(Arc{a});
        const int did = drain(arcs, [&](Arc a) { return relax_arc(a); }, [&](Arc a, std::vector<Arc>& out) {
            // its patches' other arcs may have been blocked by it
            for (const Patch p : cx_.arc_patches[a.v])
                for (const HalfArc h : cx_.patch_arcs[p.v]) out.push_back(h.arc());
        });
        if (did <= 0) return did;
        std::vector<Patch> patches;
        for (std::uint32_t p = 0; p < cx_.n_patches(); ++p) patches.push_back(Patch{p});
        return drain(patches, [&](Patch p) { return relax_patch(p); }, [&](Patch p, std::vector<Patch>& out) {
            // the edge counters along its arcs changed for the patches beyond them
            for (const HalfArc h : cx_.patch_arcs[p.v])
                for (const Patch q : cx_.arc_patches[h.arc().v]) out.push_back(q);
        });
    }

    std::uint64_t failed_ordinal = 0;
    std::string error;
    std::vector<Vert> refined;  ///< every refinement vertex of the run (ids may repeat or have died)

private:
    [[nodiscard]] bool budget_left() const { return st_.arc_shifts + st_.patch_shifts < opt_.max_shifts; }
    [[nodiscard]] bool movable(Arc a) const { return cx_.alive(a) && !(cx_.arc_flags[a.v] & kFixed); }
    [[nodiscard]] bool movable(Patch p) const {
        return cx_.alive(p) && !cx_.is_boundary(p) && !(cx_.patch_flags[p.v] & (kFixed | flag_boundary));
    }

    /// Runs `relax` on each movable cell of `cells` (in order) and on the movable `neighbours` of each cell it
    /// moved (relax returns 2), each cell at most once in the queue at a time, while the budget lasts.
    /// Returns relax's first result <= 0, else 1.
    template <class Cell, class Relax, class Neighbours>
    int drain(const std::vector<Cell>& cells, Relax relax, Neighbours neighbours) {
        std::deque<Cell> queue;
        std::vector<bool> queued(cells.size(), false);
        const auto push = [&](Cell c) {
            if (c.v < queued.size() && !queued[c.v] && movable(c)) queue.push_back(c), queued[c.v] = true;
        };
        for (const Cell c : cells) push(c);
        std::vector<Cell> around;
        while (!queue.empty() && budget_left()) {
            const Cell c = queue.front();
            queue.pop_front();
            queued[c.v] = false;
            const int did = relax(c);
            if (did <= 0) return did;
            if (did != 2) continue;
            around.clear();
            neighbours(c, around);
            for (const Cell x : around)
                if (x != c) push(x);
        }
        return 1;
    }

    /// What an operator's answer means here: 0 failed mid-way (the embedding may be invalid: its ordinal is
    /// kept for the rerun), 1 refused before changing anything (counted), 2 done.
    int outcome(ShiftRefusal why) {
        if (why == ShiftRefusal::refinement_failed) {
            failed_ordinal = ordinal_;
            return 0;
        }
        if (why != ShiftRefusal::none) {
            ++st_.refused;
            return 1;
        }
        return 2;
    }

    /// Whether the next attempted shift is to be left out (an earlier run failed on it).
    bool next_skipped() { return skip_.count(++ordinal_) > 0; }

    /// After a completed shift: de-refinement, then the checks under check_every. false: a check failed.
    bool after_shift(const std::string& what) {
        refined.insert(refined.end(), dirty_.verts.begin(), dirty_.verts.end());
        if (opt_.derefine && !dirty_.empty()) derefine(m_, dirty_, st_.shift);
        if (!opt_.check_every) return true;
        ++st_.checks_run;
        TMeshCheckOptions topt;
        topt.after_collapse = true;
        if (const auto tv = check_tmesh(cx_, topt); !tv.empty()) {
            error = str("after ", what, ": check_tmesh: ", tv.front().rule, ": ", tv.front().detail);
            return false;
        }
        if (const auto ev = check_embedding(m_, emb_); !ev.empty()) {
            error = str("after ", what, ": check_embedding: ", ev.front().rule, ": ", ev.front().detail);
            return false;
        }
        return true;
    }

    /// Shortens arc a by ARCPATCHSHIFTs over its inner vertices, largest gain first, until no shift
    /// with enough gain is accepted. 2: moved, 1: unchanged, 0/-1 as run().
    int relax_arc(Arc a) {
        bool moved = false;
        std::set<std::uint32_t> refused;  // inner vertices whose shift was refused (this arc, this visit)
        while (budget_left()) {
            if (!emb_.arc_path(m_, a, edges_, verts_)) return moved ? 2 : 1;  // not walkable: leave it
            // candidates: (gain, index of the inner vertex), best first, ties by position along the arc
            cands_.clear();
            for (std::size_t i = 1; i + 1 < verts_.size(); ++i) {
                const Vert u = verts_[i - 1], v = verts_[i], w = verts_[i + 1];
                if (emb_.node_of(v).valid() || refused.count(v.v)) continue;
                const Edge uw = m_.find_edge(u, w);
                if (!uw.valid()) continue;
                const double l1 = param_length(m_, edges_[i - 1]), l2 = param_length(m_, edges_[i]);
                const double gain = l1 + l2 - param_length(m_, uw);
                if (gain > opt_.min_gain * (l1 + l2)) cands_.emplace_back(-gain, static_cast<std::uint32_t>(i));
            }
            std::sort(cands_.begin(), cands_.end());
            bool shifted = false;
            for (const auto& [neg_gain, i] : cands_) {
                const Vert v = verts_[i];
                const HalfFace f = face_of(m_, edges_[i - 1], verts_[i + 1], ring_);
                if (!f.valid()) continue;
                if (next_skipped()) {
                    refused.insert(v.v);
                    continue;
                }
                const int out = outcome(arc_patch_shift(m_, emb_, a, f, st_.shift, dirty_).why);
                if (out == 0) return 0;
                if (out == 1) {
                    refused.insert(v.v);
                    continue;
                }
                ++st_.arc_shifts;
                if (!after_shift(str("the arc shift of arc ", a.v, " over vertex ", v.v))) return -1;
                shifted = moved = true;
                break;
            }
            if (!shifted) break;
        }
        return moved ? 2 : 1;
    }

    /// Shrinks patch p by clean PATCHSHIFTs through tets with 2 or 3 faces on it, flooding from the
    /// tets at its faces (by id) to the face neighbours of each tet that moved. 2/1/0/-1 as relax_arc.
    int relax_patch(Patch p) {
        emb_.patch_halffaces(m_, p, faces_);
        std::vector<Tet> seed;
        for (const HalfFace h : faces_) {
            seed.push_back(tet_of(h));
            if (m_.opp(h).valid()) seed.push_back(tet_of(m_.opp(h)));
        }
        std::sort(seed.begin(), seed.end());
        seed.erase(std::unique(seed.begin(), seed.end()), seed.end());
        std::deque<Tet> queue(seed.begin(), seed.end());
        bool moved = false;
        while (!queue.empty() && budget_left()) {
            const Tet c = queue.front();
            queue.pop_front();
            if (!m_.alive(c)) continue;
            const PatchCandidate pc = patch_candidate(m_, emb_, p, c);
            if (pc.k < 2 || !pc.clean || pc.gain <= opt_.min_gain * pc.in_area) continue;
            if (next_skipped()) continue;
            const PatchShiftResult r = patch_shift(m_, emb_, p, c, st_.shift, dirty_);
            if (const int out = outcome(r.why); out != 2) {
                if (out == 0) return 0;
                continue;
            }
            ++st_.patch_shifts;
            if (!after_shift(str("the patch shift of patch ", p.v, " through tet ", c.v))) return -1;
            moved = true;
            for (int lf = 0; lf < 4; ++lf)
                if (const HalfFace o = m_.opp(hf(r.shifted, lf)); o.valid()) queue.push_back(tet_of(o));
        }
        return moved ? 2 : 1;
    }

    const Complex& cx_;
    TetMesh& m_;
    Embedding& emb_;
    const RelaxOptions& opt_;
    RelaxStats& st_;
    const std::set<std::uint64_t>& skip_;
    std::uint64_t ordinal_ = 0;  ///< attempted shifts so far (the identity of a shift across reruns)
    DirtyVerts dirty_;
    std::vector<Edge> edges_;
    std::vector<Vert> verts_;
    std::vector<HalfFace> faces_;
    std::vector<RingTet> ring_;
    std::vector<std::pair<double, std::uint32_t>> cands_;
};

}  // namespace

double total_arc_length(const TetMesh& m, const Embedding& emb) {
    double s = 0;
    for (std::uint32_t e = 0; e < m.edge_capacity(); ++e)
        if (m.alive(Edge{e}) && emb.arc_of(Edge{e}).valid()) s += param_length(m, Edge{e});
    return s;
}

double total_patch_area(const TetMesh& m, const Embedding& emb) {
    double s = 0;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        if (!m.alive(Tet{t})) continue;
        for (int lf = 0; lf < 4; ++lf) {
            const HalfPatch hp = emb.halfpatch_of(hf(Tet{t}, lf));
            if (hp.valid() && hp.side() == 0) s += param_area(m, hf(Tet{t}, lf));
        }
    }
    return s;
}

RelaxResult relax_geometry(const Complex& cx, TetMesh& m, Embedding& emb, const RelaxOptions& opt, RelaxStats& st) {
    const auto t0 = std::chrono::steady_clock::now();
    st.ran = true;
    st.length_before = total_arc_length(m, emb);
    st.area_before = total_patch_area(m, emb);
    // the state to restore when a shift fails mid-way (the operators cannot undo a partial shift)
    const TetMesh mesh0 = m;
    const Embedding emb0 = emb;
    MeshListener* const listener = m.listener;
    std::set<std::uint64_t> skip;
    RelaxResult res;
    for (;;) {
        RelaxStats run_st;
        run_st.rollbacks = st.rollbacks;
        Relaxer r(cx, m, emb, opt, run_st, skip);
        const int did = r.run();
        if (did == 0) {
            m = mesh0;
            m.listener = listener;
            emb = emb0;
            ++st.rollbacks;
            if (st.rollbacks <= kMaxRollbacks) {
                skip.insert(r.failed_ordinal);
                continue;
            }
            // out of retries: the input geometry is kept
        } else {
            st.arc_shifts = run_st.arc_shifts;
            st.patch_shifts = run_st.patch_shifts;
            st.refused = run_st.refused;
            st.checks_run = run_st.checks_run;
            st.shift = run_st.shift;
            if (did < 0) res = {false, r.error};
            else if (opt.derefine) derefine_listed(m, r.refined, st.shift, 1);
        }
        break;
    }
    st.length_after = total_arc_length(m, emb);
    st.area_after = total_patch_area(m, emb);
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

}  // namespace hexc::collapse
