#include "check/checking_listener.hpp"

#include "core/str.hpp"

namespace hexc {

const char* to_string(MeshOp op) {
    switch (op) {
        case MeshOp::none: return "none";
        case MeshOp::split_tet: return "split_tet";
        case MeshOp::split_face: return "split_face";
        case MeshOp::split_edge: return "split_edge";
        case MeshOp::collapse_edge: return "collapse_edge";
        case MeshOp::flip_23: return "flip_23";
        case MeshOp::flip_32: return "flip_32";
    }
    return "?";
}

void CheckingListener::check(const TetMesh& m, const char* what) {
    ++checks_;
    const auto v = check_topology(m);
    if (!v.empty()) throw InvariantViolation(str("after ", what, " (check #", checks_, "): ", first_violation(v)));
}

void CheckingListener::on_change(const TetMesh& m, const MeshDelta& d) {
    if (inner_) inner_->on_change(m, d);
    check(m, to_string(d.op));
}

void CheckingListener::on_compact(const TetMesh& m, const Compaction& c) {
    if (inner_) inner_->on_compact(m, c);
    check(m, "compact");
}

}  // namespace hexc
