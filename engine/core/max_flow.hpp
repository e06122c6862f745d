#pragma once
/// MaxFlow: maximum s-t flow and the minimum cut by Dinic's algorithm, integer capacities.
/// Used for discrete minimal surfaces: nodes are tets, arcs are faces weighted by area, and the minimum
/// cut between the tets that must stay on one side and those that must go to the other is the
/// smallest surface separating them (Boykov–Kolmogorov / Grady-style). Integer capacities keep the
/// result exact and deterministic; the cut returned is the source side closest to the source.
#include <cstdint>
#include <vector>

namespace hexc {

class MaxFlow {
public:
    explicit MaxFlow(std::uint32_t nodes) : first_(nodes, kNone), level_(nodes), it_(nodes) {}

    /// Adds the arc a -> b with capacity cap_ab and its reverse with cap_ba (both >= 0).
    void add_edge(std::uint32_t a, std::uint32_t b, std::int64_t cap_ab, std::int64_t cap_ba);

    /// The maximum flow from s to t (s != t). Pre: no path of infinite arcs joins s to t, and the finite
    /// capacities sum to less than 2^62 (the caller's "infinite" is that sum plus one).
    std::int64_t run(std::uint32_t s, std::uint32_t t);

    /// After run(): whether v is on the source side of the minimum cut (reachable from s in the residual
    /// graph). The smallest source side of all minimum cuts.
    [[nodiscard]] bool source_side(std::uint32_t v) const { return level_[v] >= 0; }

    [[nodiscard]] std::uint32_t nodes() const { return static_cast<std::uint32_t>(first_.size()); }

private:
    static constexpr std::uint32_t kNone = 0xffffffffu;
    bool bfs(std::uint32_t s, std::uint32_t t);
    std::int64_t augment(std::uint32_t s, std::uint32_t t);

    // arc i: to_[i], cap_[i] (residual), next_[i] in the list of its tail; arc i ^ 1 is its reverse
    std::vector<std::uint32_t> first_, to_, next_;
    std::vector<std::int64_t> cap_;
    std::vector<std::int32_t> level_;
    std::vector<std::uint32_t> it_;
};

}  // namespace hexc
