#pragma once
/// Runs the hexcollapse program in-process (cli::run_cli) and captures what it prints.
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "cli/cli.hpp"

namespace hexc::test_files {

/// Returns the exit code; `out` and `err` get the program's standard output and error.
inline int run(const std::vector<std::string>& args, std::string& out, std::string& err) {
    const std::vector<std::string_view> views(args.begin(), args.end());
    std::ostringstream o, e;
    const int rc = cli::run_cli(views, o, e);
    out = o.str();
    err = e.str();
    return rc;
}

}  // namespace hexc::test_files
