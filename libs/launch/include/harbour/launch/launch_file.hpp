#pragma once
// Launch files (deploy/launch/*.toml): the processes `harbour up` starts together.
//
//   [env]                                   # optional: added to every process's environment
//   CYCLONEDDS_URI = "file://${share:dds/cyclonedds-loopback.xml}"
//
//   [[process]]                             # one table per process, started in file order
//   name = "plant"                          # required: the output prefix "[plant] "
//   executable = "harbour-plant"            # required: a bare name is a sibling of `harbour`
//   args = ["--domain", "42"]               # optional, strings
//   env = { HARBOUR_X = "1" }               # optional, added after [env]
//   nice = 10                               # optional, 0..19: lower CPU priority (a logger)
//   cpus = [0]                              # optional: CPUs it may run on (affinity)
//
// Strings may use ${bin} (the directory of the running harbour), ${share:RELATIVE} (a file
// shipped under deploy/, found as the ship files are, or $HARBOUR_SHARE_DIR), ${env:NAME} (our
// environment, empty when unset) and ${pid} (the launcher's pid, e.g. for a private domain).

#include "harbour/launch/process.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace harbour::launch {

struct launch_file {
    std::string path;
    std::vector<process_spec> processes; // executables resolved, variables expanded
};

// Loads and checks a launch file. Throws common::config_error "FILE:LINE: KEY: PROBLEM" on a
// syntax error, a missing or mistyped key, an unknown key, a duplicate process name or an
// unknown ${...} variable.
launch_file load_launch_file(const std::string& path, const std::string& bin_dir);

// The same from text; `name` stands for the file in messages.
launch_file parse_launch_file(
    std::string_view text, const std::string& name, const std::string& bin_dir);

} // namespace harbour::launch
