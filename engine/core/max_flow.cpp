#include "core/max_flow.hpp"

#include <algorithm>
#include <cassert>
#include <limits>

namespace hexc {

void MaxFlow::add_edge(std::uint32_t a, std::uint32_t b, std::int64_t cap_ab, std::int64_t cap_ba) {
    assert(a < nodes() && b < nodes() && cap_ab >= 0 && cap_ba >= 0);
    const auto i = static_cast<std::uint32_t>(to_.size());
    to_.push_back(b);
    cap_.push_back(cap_ab);
    next_.push_back(first_[a]);
    first_[a] = i;
    to_.push_back(a);
    cap_.push_back(cap_ba);
    next_.push_back(first_[b]);
    first_[b] = i + 1;
}

/// Levels by BFS over arcs with residual capacity; true when t is reached. Unreached nodes get -1, so
/// after the last (failing) BFS, level >= 0 marks the source side of the minimum cut.
bool MaxFlow::bfs(std::uint32_t s, std::uint32_t t) {
    std::fill(level_.begin(), level_.end(), -1);
    std::vector<std::uint32_t> queue{s};
    level_[s] = 0;
    for (std::size_t q = 0; q < queue.size(); ++q) {
        const std::uint32_t v = queue[q];
        for (std::uint32_t i = first_[v]; i != kNone; i = next_[i])
            if (cap_[i] > 0 && level_[to_[i]] < 0) {
                level_[to_[i]] = level_[v] + 1;
                queue.push_back(to_[i]);
            }
    }
    return level_[t] >= 0;
}

/// One blocking flow in the level graph, by iterative depth-first search (paths can be thousands of
/// arcs long: no recursion). Dead ends are cut off by advancing it_ past them.
std::int64_t MaxFlow::augment(std::uint32_t s, std::uint32_t t) {
    std::int64_t total = 0;
    std::vector<std::uint32_t> path;  // arcs from s
    std::uint32_t v = s;
    while (true) {
        if (v == t) {
            std::int64_t push = std::numeric_limits<std::int64_t>::max();
            for (const std::uint32_t i : path) push = std::min(push, cap_[i]);
            std::size_t cut = path.size();
            for (std::size_t k = 0; k < path.size(); ++k) {
                cap_[path[k]] -= push;
                cap_[path[k] ^ 1] += push;
                if (cap_[path[k]] == 0 && cut == path.size()) cut = k;
            }
            total += push;
            path.resize(cut);  // back to the tail of the first saturated arc
            v = path.empty() ? s : to_[path.back()];
            continue;
        }
        std::uint32_t& i = it_[v];
        while (i != kNone && (cap_[i] == 0 || level_[to_[i]] != level_[v] + 1)) i = next_[i];
        if (i != kNone) {
            path.push_back(i);
            v = to_[i];
            continue;
        }
        if (v == s) return total;
        level_[v] = -2;  // a dead end in this phase (any value no neighbour's level + 1 can match)
        path.pop_back();
        v = path.empty() ? s : to_[path.back()];
        it_[v] = next_[it_[v]];
    }
}

std::int64_t MaxFlow::run(std::uint32_t s, std::uint32_t t) {
    assert(s != t);
    std::int64_t flow = 0;
    while (bfs(s, t)) {
        it_ = first_;
        flow += augment(s, t);
    }
    return flow;
}

}  // namespace hexc
