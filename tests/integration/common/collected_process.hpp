#pragma once
// A harbour::launch::process whose output lines (already prefixed by the launcher) are kept in
// memory, for tests that run a harbour executable through the launcher and read what it said.
// Its users link harbour::launch.

#include "harbour/launch/process.hpp"

#include <cstddef>
#include <mutex>
#include <string>
#include <utility>

namespace harbour::test {

class collected_process {
public:
    explicit collected_process(launch::process_spec spec)
        : process_(std::move(spec), [this](const std::string&, bool, const std::string& line) {
            std::lock_guard lock(m_);
            out_ += line + "\n";
        })
    {
    }
    launch::process& process() { return process_; }
    // Everything it printed so far.
    std::string output()
    {
        std::lock_guard lock(m_);
        return out_;
    }
    // How often `needle` occurs in the output so far.
    std::size_t count(const std::string& needle)
    {
        const std::string out = output();
        std::size_t n = 0;
        for (auto at = out.find(needle); at != std::string::npos; at = out.find(needle, at + 1)) {
            ++n;
        }
        return n;
    }

private:
    std::mutex m_;
    std::string out_;
    launch::process process_; // last: stopped (and its reader joined) before the buffer goes
};

} // namespace harbour::test
