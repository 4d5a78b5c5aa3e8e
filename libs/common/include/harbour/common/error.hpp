#pragma once
// The error types every harbour library throws. Executables map them to exit codes:
// input_error (bad flag, file or config) → one line and exit status 2; anything else → non-zero.

#include <stdexcept>
#include <string>

namespace harbour::common {

// Bad user input: a flag, a file, a config key. The message is the one line a user sees, and it
// names the problem and where it is (flag name, or file:line and key).
class input_error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A config file problem at a known place; what() is "FILE:LINE: KEY: PROBLEM".
class config_error : public input_error {
public:
    config_error(const std::string& file, int line, const std::string& key,
                 const std::string& problem);
    const std::string& file() const { return file_; }
    int line() const { return line_; }
    const std::string& key() const { return key_; }

private:
    std::string file_;
    int line_;
    std::string key_;
};

// Non-finite or out-of-domain numbers reaching a model (a NaN state, an infinite command).
class domain_error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Exit statuses shared by every executable.
inline constexpr int exit_ok = 0;
inline constexpr int exit_failure = 1;
inline constexpr int exit_usage = 2;

} // namespace harbour::common
