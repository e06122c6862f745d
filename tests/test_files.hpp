#pragma once
/// File helpers shared by the suites that write or read files: a self-removing temporary directory,
/// reading a whole file, and where the real inputs live ($HEXCOLLAPSE_DATA, else ../shared/data next to
/// the repository; a suite whose data is absent says so with MESSAGE and skips).
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace hexc::test_files {

namespace fs = std::filesystem;

/// A fresh empty directory, removed with its content at scope exit.
struct TempDir {
    fs::path path;
    TempDir() {
        static int n = 0;
        path = fs::temp_directory_path() / ("hexc_test." + std::to_string(::getpid()) + "." + std::to_string(n++));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    /// Writes `content` to the file `name` in the directory; returns its path.
    [[nodiscard]] fs::path file(const std::string& name, const std::string& content) const {
        const fs::path p = path / name;
        std::ofstream(p, std::ios::binary) << content;
        return p;
    }
    /// Names of the entries, sorted.
    [[nodiscard]] std::vector<std::string> entries() const {
        std::vector<std::string> out;
        for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename().string());
        std::sort(out.begin(), out.end());
        return out;
    }
};

inline std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

#ifdef HEXC_REPO_ROOT
/// The data directory: $HEXCOLLAPSE_DATA, else <repo>/../shared/data.
inline fs::path data_root() {
    if (const char* e = std::getenv("HEXCOLLAPSE_DATA"); e && *e) return e;
    return fs::path(HEXC_REPO_ROOT) / ".." / "shared" / "data";
}
#endif

/// Every regular file under `dir` (recursively) with extension `ext`, sorted by path; empty if none.
inline std::vector<fs::path> files_under(const fs::path& dir, const std::string& ext) {
    std::vector<fs::path> files;
    std::error_code ec;
    if (fs::is_directory(dir, ec))
        for (const auto& e : fs::recursive_directory_iterator(dir))
            if (e.is_regular_file() && e.path().extension() == ext) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

}  // namespace hexc::test_files
