#pragma once
/// The clock of the manual-time benchmarks. Default: this thread's CPU time, so that other processes on
/// a shared machine (this one has 2 cores and parallel builds) do not inflate the figures; cache and
/// memory-bandwidth contention still show. `--hexc_wall_clock` switches to steady_clock wall time.
#include <chrono>
#include <ctime>

namespace hexc::bench {

inline bool& use_wall_clock() {
    static bool wall = false;
    return wall;
}

/// Seconds on the chosen clock, for differences only.
inline double now_seconds() {
    if (use_wall_clock())
        return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace hexc::bench
