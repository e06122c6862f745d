#pragma once
/// CheckingListener: runs check_topology after every committed mesh operation and throws on the
/// first violation, naming the operation. It sits between the mesh and the real listener (if any), so
/// operators stay free of checker calls (design doc: checkers are separate).
///
/// Installed by whoever drives operators: by default in debug and fuzz builds (HEXC_EXPENSIVE_CHECKS),
/// and on request (`--check every`) in release builds.
#include <cstdint>
#include <stdexcept>

#include "check/check_topology.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc {

struct InvariantViolation : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// How often the checker runs.
enum class CheckPolicy : std::uint8_t { off, end, every };

/// every when built with HEXC_EXPENSIVE_CHECKS, else end.
[[nodiscard]] constexpr CheckPolicy default_check_policy() {
#ifdef HEXC_EXPENSIVE_CHECKS
    return CheckPolicy::every;
#else
    return CheckPolicy::end;
#endif
}

class CheckingListener final : public MeshListener {
public:
    /// Pre: `inner` (may be null) outlives this listener.
    explicit CheckingListener(MeshListener* inner = nullptr) : inner_(inner) {}
    void on_change(const TetMesh& m, const MeshDelta& d) override;
    void on_compact(const TetMesh& m, const Compaction& c) override;
    bool allow_collapse(const TetMesh& m, Edge e, Vert from, Vert to) override {
        return inner_ ? inner_->allow_collapse(m, e, from, to) : true;
    }
    bool allow_flip(const TetMesh& m, std::span<const Tet> tets, Edge removed) override {
        return inner_ ? inner_->allow_flip(m, tets, removed) : true;
    }
    [[nodiscard]] std::uint64_t checks_run() const { return checks_; }

private:
    void check(const TetMesh& m, const char* what);
    MeshListener* inner_;
    std::uint64_t checks_ = 0;
};

[[nodiscard]] const char* to_string(MeshOp op);

}  // namespace hexc
