// `harbour security`: the DDS-Security directory (docs/security.md) — init makes the CA, an
// identity and signed permissions per role and the governance; renew issues them again with new
// validity; config prints the Cyclone configuration a program uses to join as one role; roles
// lists what each role may publish and subscribe to.

#include "cli_flags.hpp"
#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/security/security.hpp"

#include <cxxopts.hpp>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace {

namespace hs = harbour::security;
using harbour::common::input_error;

constexpr const char* usage = "usage: harbour security init DIR [--vessel ID ...] [--days N] "
                              "[--domains LO-HI] | renew DIR [--days N | --until TIME] | config "
                              "DIR ROLE | roles";

std::vector<std::string> positionals(const cxxopts::ParseResult& args)
{
    return args.count("args") ? args["args"].as<std::vector<std::string>>()
                              : std::vector<std::string>{};
}

int run_security(int argc, char** argv)
{
    cxxopts::Options opts(argv[0],
        "DDS-Security for a harbour deployment: make a CA, an identity and permissions per role "
        "(plant, nav, wave, controller, pilot, logger, dashboard, trainer, operator) and the "
        "governance, all signed with OpenSSL; renew them; print a role's Cyclone configuration.");
    opts.add_options()("vessel", "init: a vessel the deployment serves (repeatable; recorded)",
        cxxopts::value<std::vector<std::string>>())("days",
        "init, renew: validity of certificates and permissions (days)",
        cxxopts::value<std::string>())("until",
        "renew: valid until this UTC time (2027-12-16T03:52:50) instead of --days",
        cxxopts::value<std::string>())("domains",
        "init: the DDS domain ids the permissions cover, LO-HI",
        cxxopts::value<std::string>()->default_value("0-230"))(
        "args", "", cxxopts::value<std::vector<std::string>>())("h,help", "this help");
    opts.parse_positional({"args"});
    opts.positional_help("init DIR | renew DIR | config DIR ROLE | roles");
    const auto parsed = harbour::cli::parse_or_help(opts, argc, argv,
        "Keep DIR/ca.key away from the boat: only renew needs it. Exit status: 0, 1 (an "
        "openssl step failed), 2 (bad input).\n");
    if (!parsed) {
        return harbour::common::exit_ok;
    }
    const auto& args = *parsed;
    const auto pos = positionals(args);
    if (pos.empty()) {
        throw input_error(usage);
    }
    const std::string& verb = pos[0];
    const auto days = [&](int fallback) {
        return args.count("days") ? static_cast<int>(harbour::common::parse_integer(
                   harbour::cli::single_flag(args, "days"), "--days", 1, 3650))
                                  : fallback;
    };
    if (verb == "roles" && pos.size() == 1) {
        for (const auto& r : hs::roles()) {
            std::printf("%-10s %s\n", r.role.c_str(), r.what.c_str());
            std::string pub, sub;
            for (const auto& t : r.publish) {
                pub += " " + t;
            }
            for (const auto& t : r.subscribe) {
                sub += " " + t;
            }
            std::printf(
                "%-10s   publishes:%s\n%-10s   reads:%s\n", "", pub.c_str(), "", sub.c_str());
        }
        return harbour::common::exit_ok;
    }
    if (verb == "init" && pos.size() == 2) {
        hs::init_options o;
        if (args.count("vessel")) {
            o.vessels = args["vessel"].as<std::vector<std::string>>();
        }
        o.days = days(365);
        const std::string d = harbour::cli::single_flag(args, "domains");
        const auto dash = d.find('-');
        if (dash == std::string::npos) {
            throw input_error("--domains: '" + d + "' is not LO-HI");
        }
        o.domain_lo = static_cast<int>(
            harbour::common::parse_integer(d.substr(0, dash), "--domains", 0, 230));
        o.domain_hi = static_cast<int>(
            harbour::common::parse_integer(d.substr(dash + 1), "--domains", 0, 230));
        hs::init(pos[1], o);
        std::printf("harbour security: %s: a CA, %zu roles (identity, signed permissions for %d "
                    "days), the signed governance for domains %d-%d\n",
            pos[1].c_str(), hs::roles().size(), o.days, o.domain_lo, o.domain_hi);
        return harbour::common::exit_ok;
    }
    if (verb == "renew" && pos.size() == 2) {
        if (args.count("until") && args.count("days")) {
            throw input_error("renew: --days or --until, not both");
        }
        const auto until = args.count("until")
            ? hs::parse_dds_time(harbour::cli::single_flag(args, "until"), "--until")
            : std::chrono::system_clock::now() + std::chrono::hours(24) * days(365);
        hs::renew(pos[1], until);
        std::printf("harbour security: %s: every role's certificate and permissions issued "
                    "again, valid until %s UTC\n",
            pos[1].c_str(), hs::to_dds_time(until).c_str());
        return harbour::common::exit_ok;
    }
    if (verb == "config" && pos.size() == 3) {
        std::fputs(hs::cyclone_config(pos[1], pos[2]).c_str(), stdout);
        return harbour::common::exit_ok;
    }
    throw input_error(usage);
}

const harbour::cli::registrar reg("security",
    "DDS-Security: init a CA, identities and permissions per role; renew; print a role's config",
    run_security);

} // namespace
