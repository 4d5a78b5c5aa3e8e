// `harbour`: the project's CLI. Dispatches to the subcommand named by the first argument.

#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/version.hpp"

#include <cstring>
#include <filesystem>
#include <iostream>
#include <unistd.h>
#include <vector>

namespace harbour::cli {

std::map<std::string, subcommand>& registry()
{
    static std::map<std::string, subcommand> commands;
    return commands;
}

std::string executable_dir()
{
    std::error_code ec;
    auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) {
        return ".";
    }
    return self.parent_path().string();
}

} // namespace harbour::cli

namespace {

void print_usage(std::ostream& out)
{
    out << "harbour — co-simulation of a docking planing boat\n\n"
           "usage: harbour <command> [options]\n"
           "       harbour <command> --help   (every flag of a command, with its unit)\n\n"
           "commands:\n";
    for (const auto& [name, cmd] : harbour::cli::registry()) {
        out << "  " << name << std::string(name.size() < 12 ? 12 - name.size() : 1, ' ')
            << cmd.summary << '\n';
    }
}

} // namespace

int main(int argc, char** argv)
{
    if (argc < 2) {
        print_usage(std::cerr);
        return harbour::common::exit_usage;
    }
    const std::string name = argv[1];
    if (name == "--help" || name == "-h" || name == "help") {
        print_usage(std::cout);
        return harbour::common::exit_ok;
    }
    if (name == "--version") {
        std::cout << "harbour " << harbour::common::version << '\n';
        return harbour::common::exit_ok;
    }
    auto& commands = harbour::cli::registry();
    auto it = commands.find(name);
    if (it == commands.end()) {
        std::cerr << "harbour: unknown command '" << name << "' (see harbour --help)\n";
        return harbour::common::exit_usage;
    }
    // The subcommand sees "harbour <name>" as its program name, then its own flags.
    std::string prog = "harbour " + name;
    std::vector<char*> args;
    args.push_back(prog.data());
    for (int i = 2; i < argc; ++i) {
        args.push_back(argv[i]);
    }
    args.push_back(nullptr);
    try {
        return it->second.run(static_cast<int>(args.size() - 1), args.data());
    } catch (const harbour::common::input_error& e) {
        std::cerr << prog << ": " << e.what() << '\n';
        return harbour::common::exit_usage;
    } catch (const std::exception& e) {
        std::cerr << prog << ": error: " << e.what() << '\n';
        return harbour::common::exit_failure;
    }
}
