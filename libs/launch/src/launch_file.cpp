#include "harbour/launch/launch_file.hpp"

#include "harbour/common/error.hpp"
#include "harbour/config/ship_file.hpp"

#include <toml++/toml.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <unistd.h>

namespace harbour::launch {

namespace {

int line_of(const toml::node& n)
{
    return static_cast<int>(n.source().begin.line);
}

class expander {
public:
    expander(std::string file, std::string bin_dir)
        : file_(std::move(file))
        , bin_dir_(std::move(bin_dir))
    {
    }

    // Replaces every ${...} of a string value found at `line`, key `key`.
    std::string operator()(const std::string& in, int line, const std::string& key) const
    {
        std::string out;
        std::size_t pos = 0;
        while (true) {
            const auto open = in.find("${", pos);
            if (open == std::string::npos) {
                out.append(in, pos, std::string::npos);
                return out;
            }
            out.append(in, pos, open - pos);
            const auto close = in.find('}', open);
            if (close == std::string::npos) {
                throw common::config_error(file_, line, key, "unterminated ${ in \"" + in + "\"");
            }
            out += value(in.substr(open + 2, close - open - 2), line, key);
            pos = close + 1;
        }
    }

private:
    std::string value(const std::string& var, int line, const std::string& key) const
    {
        if (var == "bin") {
            return bin_dir_;
        }
        if (var == "pid") {
            return std::to_string(::getpid());
        }
        if (var.rfind("env:", 0) == 0) {
            const char* v = std::getenv(var.substr(4).c_str());
            return v ? v : "";
        }
        if (var.rfind("share:", 0) == 0) {
            try {
                return config::find_share_file(var.substr(6), bin_dir_);
            } catch (const common::input_error& e) {
                throw common::config_error(file_, line, key, e.what());
            }
        }
        throw common::config_error(file_, line, key,
            "unknown variable ${" + var + "} (known: ${bin}, ${pid}, ${env:NAME}, ${share:PATH})");
    }

    std::string file_;
    std::string bin_dir_;
};

std::vector<std::pair<std::string, std::string>> read_env(
    const toml::table& t, const std::string& file, const std::string& path, const expander& expand)
{
    std::vector<std::pair<std::string, std::string>> env;
    for (const auto& [k, v] : t) {
        const std::string key = path + "." + std::string(k.str());
        const auto* s = v.as_string();
        if (!s) {
            throw common::config_error(file, line_of(v), key, "must be a string");
        }
        env.emplace_back(std::string(k.str()), expand(s->get(), line_of(v), key));
    }
    return env;
}

} // namespace

launch_file parse_launch_file(
    std::string_view text, const std::string& name, const std::string& bin_dir)
{
    toml::table root;
    try {
        root = toml::parse(text, name);
    } catch (const toml::parse_error& e) {
        throw common::config_error(
            name, static_cast<int>(e.source().begin.line), "", std::string(e.description()));
    }
    const expander expand(name, bin_dir);
    launch_file out;
    out.path = name;

    std::vector<std::pair<std::string, std::string>> common_env;
    for (const auto& [k, v] : root) {
        const std::string key(k.str());
        if (key == "env") {
            const auto* t = v.as_table();
            if (!t) {
                throw common::config_error(name, line_of(v), key, "must be a table");
            }
            common_env = read_env(*t, name, key, expand);
        } else if (key != "process") {
            throw common::config_error(
                name, line_of(v), key, "unknown key (expected [env] or [[process]])");
        }
    }

    const auto* procs = root["process"].as_array();
    if (!procs || procs->empty()) {
        throw common::config_error(name, 0, "process", "no [[process]] tables: nothing to launch");
    }
    std::set<std::string> names;
    for (std::size_t i = 0; i < procs->size(); ++i) {
        const auto& node = *procs->get(i);
        const std::string path = "process[" + std::to_string(i) + "]";
        const auto* t = node.as_table();
        if (!t) {
            throw common::config_error(name, line_of(node), path, "must be a table");
        }
        process_spec spec;
        spec.env = common_env;
        bool have_name = false, have_exe = false;
        for (const auto& [k, v] : *t) {
            const std::string key(k.str());
            const std::string where = path + "." + key;
            if (key == "name" || key == "executable") {
                const auto* s = v.as_string();
                if (!s || s->get().empty()) {
                    throw common::config_error(
                        name, line_of(v), where, "must be a non-empty string");
                }
                const std::string value = expand(s->get(), line_of(v), where);
                if (key == "name") {
                    spec.name = value;
                    have_name = true;
                    if (!names.insert(value).second) {
                        throw common::config_error(
                            name, line_of(v), where, "duplicate process name '" + value + "'");
                    }
                } else {
                    spec.executable = resolve_executable(value, bin_dir);
                    have_exe = true;
                }
            } else if (key == "args") {
                const auto* a = v.as_array();
                if (!a) {
                    throw common::config_error(
                        name, line_of(v), where, "must be an array of strings");
                }
                for (const auto& item : *a) {
                    const auto* s = item.as_string();
                    if (!s) {
                        throw common::config_error(
                            name, line_of(item), where, "must be an array of strings");
                    }
                    spec.args.push_back(expand(s->get(), line_of(item), where));
                }
            } else if (key == "nice") {
                const auto* n = v.as_integer();
                if (!n || n->get() < 0 || n->get() > 19) {
                    throw common::config_error(
                        name, line_of(v), where, "must be an integer in 0..19");
                }
                spec.nice = static_cast<int>(n->get());
            } else if (key == "cpus") {
                const auto* a = v.as_array();
                if (!a) {
                    throw common::config_error(
                        name, line_of(v), where, "must be an array of CPU numbers");
                }
                for (const auto& item : *a) {
                    const auto* n = item.as_integer();
                    if (!n || n->get() < 0 || n->get() >= 1024) {
                        throw common::config_error(
                            name, line_of(item), where, "must be an array of CPU numbers 0..1023");
                    }
                    spec.cpus.push_back(static_cast<int>(n->get()));
                }
            } else if (key == "env") {
                const auto* e = v.as_table();
                if (!e) {
                    throw common::config_error(name, line_of(v), where, "must be a table");
                }
                for (auto& kv : read_env(*e, name, where, expand)) {
                    spec.env.push_back(std::move(kv));
                }
            } else {
                throw common::config_error(name, line_of(v), where,
                    "unknown key (expected name, executable, args, env, nice, cpus)");
            }
        }
        if (!have_name) {
            throw common::config_error(name, line_of(node), path + ".name", "missing");
        }
        if (!have_exe) {
            throw common::config_error(name, line_of(node), path + ".executable", "missing");
        }
        out.processes.push_back(std::move(spec));
    }
    return out;
}

launch_file load_launch_file(const std::string& path, const std::string& bin_dir)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw common::input_error(path + ": cannot read launch file");
    }
    std::ostringstream text;
    text << in.rdbuf();
    return parse_launch_file(text.str(), path, bin_dir);
}

} // namespace harbour::launch
