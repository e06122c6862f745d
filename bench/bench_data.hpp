#pragma once
/// Where the benchmarks find the shared MC3D samples: $HEXCOLLAPSE_DATA, else <repo>/../shared/data.
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

namespace hexc::bench {

inline std::filesystem::path data_root() {
    if (const char* e = std::getenv("HEXCOLLAPSE_DATA"); e && *e) return e;
    return std::filesystem::path(HEXC_REPO_ROOT) / ".." / "shared" / "data";
}

inline std::filesystem::path samples_dir() { return data_root() / "mc3d-samples"; }

/// Every MC3D sample, by model name (file stem without "_MC"), sorted; empty when there are none.
inline std::map<std::string, std::filesystem::path> samples() {
    namespace fs = std::filesystem;
    std::map<std::string, fs::path> out;
    std::error_code ec;
    if (!fs::is_directory(samples_dir(), ec)) return out;
    for (const auto& e : fs::recursive_directory_iterator(samples_dir()))
        if (e.is_regular_file() && e.path().extension() == ".hexex") {
            std::string n = e.path().stem().string();
            if (n.ends_with("_MC")) n.resize(n.size() - 3);
            out[n] = e.path();
        }
    return out;
}

}  // namespace hexc::bench
