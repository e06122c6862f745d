/// hexcollapse: the program. Everything but argv handling lives in cli/cli.cpp, where tests reach it.
#include <iostream>
#include <string_view>
#include <vector>

#include "cli/cli.hpp"

int main(int argc, char** argv) {
    const std::vector<std::string_view> args(argv + 1, argv + argc);
    return hexc::cli::run_cli(args, std::cout, std::cerr);
}
