#pragma once
/// Reporter: how every checker records violations — collect all, or stop at the first.
#include <vector>

#include "check/check_topology.hpp"
#include "core/str.hpp"

namespace hexc::check_detail {

struct Reporter {
    std::vector<Violation>& out;
    bool all;
    bool stopped = false;
    /// Records a violation "rule: detail" (detail concatenated from a...); returns true when the caller
    /// should stop (not collecting all).
    template <class... A>
    bool operator()(const char* rule, const A&... a) {
        out.push_back({rule, str(a...)});
        stopped = !all;
        return stopped;
    }
};

}  // namespace hexc::check_detail
