#pragma once
// Subcommands of the `harbour` CLI register themselves here, one source file each, so adding a
// subcommand never edits a shared file. Each gets the arguments after its name (argv[0] is
// "harbour <name>") and returns the process exit status.

#include <functional>
#include <map>
#include <string>

namespace harbour::cli {

struct subcommand {
    std::string summary; // one line for `harbour --help`
    std::function<int(int argc, char** argv)> run;
};

std::map<std::string, subcommand>& registry();

struct registrar {
    registrar(const std::string& name, std::string summary, std::function<int(int, char**)> run)
    {
        registry()[name] = subcommand{std::move(summary), std::move(run)};
    }
};

// Path of the running `harbour` executable's directory: the sibling processes live there.
std::string executable_dir();

} // namespace harbour::cli
