#pragma once
/// Where the benchmarks find the shared MC3D samples: $HEXCOLLAPSE_DATA, else <repo>/../shared/data.
#include <cstdlib>
#include <filesystem>

namespace hexc::bench {

inline std::filesystem::path data_root() {
    if (const char* e = std::getenv("HEXCOLLAPSE_DATA"); e && *e) return e;
    return std::filesystem::path(HEXC_REPO_ROOT) / ".." / "shared" / "data";
}

}  // namespace hexc::bench
