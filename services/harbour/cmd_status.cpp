// `harbour status`: who is on a DDS domain, from every process's Presence — name, roles, vessel,
// alive or not. With --expect it is a health check (compose, scripts): exit 0 once every
// expected process is there and alive, 1 when one is not within --timeout.

#include "cli_flags.hpp"
#include "command.hpp"
#include "harbour/client/client_node.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/security/security.hpp"

#include <cxxopts.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace hp = harbour::protocol;

std::string roles_of(std::uint32_t bits)
{
    std::string out;
    for (const auto r : {hp::role::plant, hp::role::commander, hp::role::wave, hp::role::logger,
             hp::role::client, hp::role::monitor, hp::role::nav, hp::role::trainer}) {
        if ((bits & hp::role_bit(r)) != 0) {
            out += (out.empty() ? "" : ",") + std::string(hp::name_of(r));
        }
    }
    return out.empty() ? "-" : out;
}

// "plant,pilot" → {"plant", "pilot"}; each a Presence name, or a role (any process playing it).
std::vector<std::string> split(const std::string& list)
{
    std::vector<std::string> out;
    std::stringstream in(list);
    for (std::string item; std::getline(in, item, ',');) {
        if (item.empty()) {
            throw harbour::common::input_error("--expect: an empty name in '" + list + "'");
        }
        out.push_back(item);
    }
    return out;
}

int run_status(int argc, char** argv)
{
    cxxopts::Options opts(argv[0],
        "List the harbour processes on a DDS domain (from their Presence), or check that some "
        "are there and alive.");
    opts.add_options()("domain", "DDS domain id 0..232", cxxopts::value<std::string>())("expect",
        "NAME[,NAME…]: Presence names (plant, pilot, logger, …) or roles (plant, commander, "
        "wave, logger, nav, monitor, trainer) that must be there and alive",
        cxxopts::value<std::string>())("timeout",
        "how long to listen (s): without --expect the list is printed after it; with --expect "
        "the check fails after it",
        cxxopts::value<std::string>()->default_value("3"))("h,help", "this help");
    harbour::cli::add_security_flag(opts);
    const auto parsed = harbour::cli::parse_or_help(opts, argc, argv,
        "Its participant uses $CYCLONEDDS_URI, else the shipped loopback configuration. Exit "
        "status: 0 (every expected process "
        "alive), 1 (one missing or not alive), 2 (bad flags).\n");
    if (!parsed) {
        return harbour::common::exit_ok;
    }
    const auto& args = *parsed;
    if (!args.count("domain")) {
        throw harbour::common::input_error("--domain is required");
    }
    const auto domain = static_cast<dds_domainid_t>(harbour::common::parse_integer(
        harbour::cli::single_flag(args, "domain"), "--domain", 0, 232));
    const double timeout_s = harbour::cli::number_flag(args, "timeout", 3.0);
    if (!(timeout_s > 0.0 && timeout_s <= 3600.0)) {
        throw harbour::common::input_error("--timeout: must be in (0, 3600] s");
    }
    const std::vector<std::string> expected = args.count("expect")
        ? split(harbour::cli::single_flag(args, "expect"))
        : std::vector<std::string>{};
    for (const auto& e : expected) {
        if (e.size() > 31) {
            throw harbour::common::input_error(
                "--expect: '" + e + "' is longer than 31 characters");
        }
    }

    harbour::client::client_options co;
    co.domain = domain;
    co.name = "status";
    co.roles = hp::role_bit(hp::role::monitor); // nobody waits for it or obeys it
    // The deployment's configuration when given, else the one every harbour launch uses.
    const char* uri = std::getenv("CYCLONEDDS_URI");
    co.dds_config = uri != nullptr && *uri != '\0' ? std::string(uri)
                                                   : "file://"
            + harbour::config::find_share_file(
                "dds/cyclonedds-loopback.xml", harbour::cli::executable_dir());
    if (const auto dir = harbour::cli::read_security_flag(args); !dir.empty()) {
        co.dds_config = harbour::security::participant_config(co.dds_config, dir, "operator");
    }
    harbour::client::client_node client(co);
    client.start();
    auto& peers = client.presence().peers();
    // Every process is judged by its Presence alone: some share no endpoint with ours (a trainer
    // reads RunEvents and writes models), so peer_table::status would call them gone.
    const auto alive_match = [&](const std::string& want) {
        hp::role r{};
        const bool is_role = hp::role_from_name(want, r);
        for (const auto& p : peers.peers()) {
            const bool named = p.name == want || (is_role && (p.roles & hp::role_bit(r)) != 0);
            if (named && peers.presence_status(p.id) == hp::liveness::alive) {
                return true;
            }
        }
        return false;
    };
    const auto all_there = [&] {
        if (expected.empty()) {
            return false; // listen for the whole timeout
        }
        for (const auto& e : expected) {
            if (!alive_match(e)) {
                return false;
            }
        }
        return true;
    };
    const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(timeout_s));
    const bool ok = client.pump_until(all_there, wait);

    std::printf("domain %d: %zu processes\n", static_cast<int>(domain), peers.peers().size());
    for (const auto& p : peers.peers()) {
        const auto l = peers.presence_status(p.id);
        // A commander with a network: the model in force, so a published update can be seen taken.
        const std::string model = p.model_id.empty()
            ? std::string()
            : "  model " + p.model_id + " v" + std::to_string(p.model_version);
        std::printf("  %-14s %-18s vessel %-8s %s%s\n", p.name.c_str(), roles_of(p.roles).c_str(),
            p.vessel.empty() ? "*" : p.vessel.c_str(),
            l == hp::liveness::alive           ? "alive"
                : l == hp::liveness::not_alive ? "not alive"
                                               : "gone",
            model.c_str());
    }
    if (expected.empty()) {
        return harbour::common::exit_ok;
    }
    if (ok) {
        return harbour::common::exit_ok;
    }
    std::string missing;
    for (const auto& e : expected) {
        if (!alive_match(e)) {
            missing += (missing.empty() ? "" : ", ") + e;
        }
    }
    std::fprintf(stderr, "harbour status: not there or not alive within %.0f s: %s\n", timeout_s,
        missing.c_str());
    return harbour::common::exit_failure;
}

const harbour::cli::registrar reg(
    "status", "who is on a DDS domain (Presence); --expect makes it a health check", run_status);

} // namespace
