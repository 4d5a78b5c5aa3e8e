#include "harbour/security/security.hpp"

#include "harbour/common/error.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <spawn.h>
#include <sstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace harbour::security {

namespace {

namespace fs = std::filesystem;
using common::input_error;

// Topic names, as harbour's DDS layer names them.
constexpr const char* state = "harbour_ShipState";
constexpr const char* state_view = "harbour_ShipStateView";
constexpr const char* state_truth = "harbour_ShipStateTruth";
constexpr const char* command = "harbour_ShipCommand";
constexpr const char* command_shadow = "harbour_ShipCommandShadow";
constexpr const char* wave = "harbour_WaveForce";
constexpr const char* control = "harbour_RunControl";
constexpr const char* goal = "harbour_DockingGoal";
constexpr const char* event = "harbour_RunEvent";
constexpr const char* model = "harbour_ModelUpdate";
constexpr const char* presence = "harbour_Presence";

const std::vector<role_rights> table = {
    {"plant", "the simulated boat: publishes states, obeys commands and wave forces",
        {state, state_view, state_truth, event, presence},
        {command, wave, control, event, presence}},
    {"nav", "the boat's positioning feed: publishes states from the receiver",
        {state, state_view, event, presence}, {control, event, presence}},
    {"wave", "the wave provider: wave forces for the states it hears", {wave, event, presence},
        {state, control, event, presence}},
    {"controller", "the ANN controller: commands the boat, takes model updates",
        {command, command_shadow, event, presence}, {state, control, goal, event, model, presence}},
    {"pilot", "the guidance pilot: commands the boat", {command, command_shadow, event, presence},
        {state, control, goal, event, presence}},
    {"logger", "the logger: reads every stream, writes only its verdicts", {event, presence},
        {state, state_truth, command, command_shadow, wave, control, goal, event, model, presence}},
    {"dashboard", "the dashboard: a person's manual commands and runs",
        {command, control, goal, presence},
        {state, state_view, command, command_shadow, control, goal, event, presence}},
    {"trainer", "the trainer: publishes models", {model, presence}, {event, presence}},
    {"operator", "the CLI's run client and harbour status: starts runs, reads their events",
        {control, goal, presence}, {event, presence}},
};

std::string read_file(const fs::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void write_file(const fs::path& p, const std::string& text, bool secret = false)
{
    {
        std::ofstream out(p, std::ios::binary | std::ios::trunc);
        out << text;
        if (!out) {
            throw std::runtime_error("cannot write " + p.string());
        }
    }
    if (secret) {
        ::chmod(p.c_str(), 0600);
    }
}

// Runs `openssl ARGS` with its output in DIR/.openssl.log; returns its stdout+stderr. Throws
// std::runtime_error with openssl's last line when it fails.
std::string openssl(const fs::path& dir, const std::vector<std::string>& args, const char* what)
{
    const fs::path log = dir / ".openssl.log";
    std::vector<std::string> argv{"openssl"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> c;
    for (auto& a : argv) {
        c.push_back(a.data());
    }
    c.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    pid_t pid = -1;
    const int rc = ::posix_spawnp(&pid, "openssl", &fa, nullptr, c.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
        throw std::runtime_error(std::string("cannot run openssl (") + std::strerror(rc)
            + "): install Debian's openssl package");
    }
    int st = 0;
    while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) { }
    std::string out = read_file(log);
    std::error_code ec;
    fs::remove(log, ec);
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
        std::string last;
        std::istringstream lines(out);
        for (std::string l; std::getline(lines, l);) {
            if (!l.empty()) {
                last = l;
            }
        }
        throw std::runtime_error(std::string("openssl ") + what + " failed: " + last);
    }
    return out;
}

std::string xml_escape(std::string_view s)
{
    std::string out;
    for (const char ch : s) {
        switch (ch) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        default:
            out += ch;
        }
    }
    return out;
}

std::string domains_xml(int lo, int hi, const char* indent)
{
    return std::string(indent) + "<domains><id_range><min>" + std::to_string(lo) + "</min><max>"
        + std::to_string(hi) + "</max></id_range></domains>\n";
}

// The text between <tag> and </tag> in `xml`, or "".
std::string element(const std::string& xml, const std::string& tag)
{
    const auto a = xml.find("<" + tag + ">");
    const auto b = xml.find("</" + tag + ">");
    if (a == std::string::npos || b == std::string::npos || b < a) {
        return {};
    }
    const auto from = a + tag.size() + 2;
    return xml.substr(from, b - from);
}

fs::path role_dir(const fs::path& dir, std::string_view role)
{
    return dir / std::string(role);
}

// Issues the role's certificate from its key and signs its permissions, valid [from, until].
void issue_role(const fs::path& dir, const role_rights& r, sys_time from, sys_time until,
    int domain_lo, int domain_hi, int serial)
{
    const fs::path rd = role_dir(dir, r.role);
    fs::create_directories(rd);
    const fs::path key = rd / "key.pem", csr = rd / "cert.csr", cert = rd / "cert.pem";
    if (!fs::exists(key)) {
        openssl(dir, {"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", key.string()},
            "ecparam (role key)");
        ::chmod(key.c_str(), 0600);
    }
    const auto days = std::max<long long>(
        1, std::chrono::duration_cast<std::chrono::hours>(until - from).count() / 24 + 1);
    openssl(dir,
        {"req", "-new", "-key", key.string(), "-subj", "/O=harbour/CN=harbour-" + r.role, "-out",
            csr.string()},
        "req (role certificate request)");
    openssl(dir,
        {"x509", "-req", "-in", csr.string(), "-CA", (dir / "ca.pem").string(), "-CAkey",
            (dir / "ca.key").string(), "-set_serial", std::to_string(serial), "-days",
            std::to_string(days), "-sha256", "-out", cert.string()},
        "x509 (role certificate)");
    std::error_code ec;
    fs::remove(csr, ec);
    std::string subject
        = openssl(dir, {"x509", "-noout", "-subject", "-nameopt", "RFC2253", "-in", cert.string()},
            "x509 -subject");
    // "subject=CN=harbour-plant,O=harbour\n"
    if (const auto eq = subject.find('='); eq != std::string::npos) {
        subject = subject.substr(eq + 1);
    }
    while (!subject.empty() && (subject.back() == '\n' || subject.back() == '\r')) {
        subject.pop_back();
    }
    const fs::path xml = rd / "permissions.xml", p7s = rd / "permissions.p7s";
    write_file(xml, permissions_xml(r, subject, from, until, domain_lo, domain_hi));
    openssl(dir,
        {"smime", "-sign", "-text", "-in", xml.string(), "-out", p7s.string(), "-signer",
            (dir / "ca.pem").string(), "-inkey", (dir / "ca.key").string()},
        "smime -sign (permissions)");
}

void sign_governance(const fs::path& dir)
{
    openssl(dir,
        {"smime", "-sign", "-text", "-in", (dir / "governance.xml").string(), "-out",
            (dir / "governance.p7s").string(), "-signer", (dir / "ca.pem").string(), "-inkey",
            (dir / "ca.key").string()},
        "smime -sign (governance)");
}

fs::path checked_dir(const std::string& dir)
{
    if (dir.empty()) {
        throw input_error("--security: give the directory `harbour security init` made");
    }
    if (dir.find(',') != std::string::npos) {
        // A Cyclone configuration is a comma-separated list: a path with a comma would split it.
        throw input_error("--security: " + dir + ": the path must not contain ','");
    }
    return fs::absolute(dir).lexically_normal();
}

} // namespace

const std::vector<role_rights>& roles()
{
    return table;
}

const role_rights& rights_of(std::string_view role)
{
    for (const auto& r : table) {
        if (r.role == role) {
            return r;
        }
    }
    std::string known;
    for (const auto& r : table) {
        known += (known.empty() ? "" : ", ") + r.role;
    }
    throw input_error("security role '" + std::string(role) + "' is not one of " + known);
}

std::string to_dds_time(sys_time t)
{
    const std::time_t tt = std::chrono::system_clock::to_time_t(t);
    std::tm tm{};
    ::gmtime_r(&tt, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
    return buf;
}

sys_time parse_dds_time(std::string_view text, std::string_view what)
{
    std::tm tm{};
    const std::string s(text);
    const char* end = ::strptime(s.c_str(), "%Y-%m-%dT%H:%M:%S", &tm);
    if (end == nullptr || *end != '\0') {
        throw input_error(
            std::string(what) + ": '" + s + "' is not a UTC time of the form 2027-12-16T03:52:50");
    }
    return std::chrono::system_clock::from_time_t(::timegm(&tm));
}

std::string governance_xml(int domain_lo, int domain_hi)
{
    std::string x;
    x += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    x += "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_governance.xsd\">\n";
    x += "  <domain_access_rules>\n    <domain_rule>\n";
    x += domains_xml(domain_lo, domain_hi, "      ");
    x += "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n";
    x += "      <enable_join_access_control>true</enable_join_access_control>\n";
    x += "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n";
    x += "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n";
    // Whole-message protection would encrypt twice what data protection already does.
    x += "      <rtps_protection_kind>NONE</rtps_protection_kind>\n";
    x += "      <topic_access_rules>\n        <topic_rule>\n";
    x += "          <topic_expression>*</topic_expression>\n";
    x += "          <enable_discovery_protection>true</enable_discovery_protection>\n";
    x += "          <enable_liveliness_protection>true</enable_liveliness_protection>\n";
    x += "          <enable_read_access_control>true</enable_read_access_control>\n";
    x += "          <enable_write_access_control>true</enable_write_access_control>\n";
    // Payload encryption alone: the submessage headers (sequence numbers) stay readable, which
    // costs an eavesdropper nothing of the data and saves a second AES-GCM pass per sample.
    x += "          <metadata_protection_kind>NONE</metadata_protection_kind>\n";
    x += "          <data_protection_kind>ENCRYPT</data_protection_kind>\n";
    x += "        </topic_rule>\n      </topic_access_rules>\n";
    x += "    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
    return x;
}

std::string permissions_xml(const role_rights& r, const std::string& subject, sys_time not_before,
    sys_time not_after, int domain_lo, int domain_hi)
{
    const auto topics = [](const std::vector<std::string>& names) {
        std::string t = "          <topics>\n";
        for (const auto& n : names) {
            t += "            <topic>" + xml_escape(n) + "</topic>\n";
        }
        return t + "          </topics>\n";
    };
    std::string x;
    x += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    x += "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_permissions.xsd\">\n";
    x += "  <permissions>\n    <grant name=\"harbour-" + xml_escape(r.role) + "\">\n";
    x += "      <subject_name>" + xml_escape(subject) + "</subject_name>\n";
    x += "      <validity>\n        <not_before>" + to_dds_time(not_before)
        + "</not_before>\n        <not_after>" + to_dds_time(not_after)
        + "</not_after>\n      </validity>\n";
    x += "      <allow_rule>\n";
    x += domains_xml(domain_lo, domain_hi, "        ");
    x += "        <publish>\n" + topics(r.publish) + "        </publish>\n";
    x += "        <subscribe>\n" + topics(r.subscribe) + "        </subscribe>\n";
    x += "      </allow_rule>\n";
    x += "      <default>DENY</default>\n";
    x += "    </grant>\n  </permissions>\n</dds>\n";
    return x;
}

void init(const std::string& dir_arg, const init_options& o)
{
    const fs::path dir = checked_dir(dir_arg);
    if (!(o.days >= 1 && o.days <= 3650)) {
        throw input_error("--days: must be 1..3650");
    }
    if (!(0 <= o.domain_lo && o.domain_lo <= o.domain_hi && o.domain_hi <= 230)) {
        throw input_error("--domains: must be LO-HI within 0..230 (the most Cyclone's security "
                          "documents take)");
    }
    if (fs::exists(dir / "ca.key")) {
        throw input_error(dir.string()
            + ": already holds a CA (ca.key); `harbour security renew` extends it, or choose "
              "another directory");
    }
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) {
        throw input_error(dir.string() + ": cannot make the directory (" + ec.message() + ")");
    }
    ::chmod(dir.c_str(), 0700);
    const auto now = std::chrono::system_clock::now();
    const auto until = now + std::chrono::hours(24) * o.days;
    openssl(dir,
        {"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", (dir / "ca.key").string()},
        "ecparam (CA key)");
    ::chmod((dir / "ca.key").c_str(), 0600);
    openssl(dir,
        {"req", "-x509", "-new", "-key", (dir / "ca.key").string(), "-sha256", "-days",
            std::to_string(o.days + 1), "-subj", "/O=harbour/CN=harbour CA", "-out",
            (dir / "ca.pem").string()},
        "req -x509 (CA certificate)");
    write_file(dir / "governance.xml", governance_xml(o.domain_lo, o.domain_hi));
    sign_governance(dir);
    int serial = 1;
    for (const auto& r : table) {
        issue_role(dir, r, now, until, o.domain_lo, o.domain_hi, ++serial);
    }
    std::string readme = "harbour security directory (docs/security.md)\n";
    readme += "domains " + std::to_string(o.domain_lo) + "-" + std::to_string(o.domain_hi)
        + "; valid until " + to_dds_time(until) + " UTC\n";
    if (!o.vessels.empty()) {
        readme += "vessels:";
        for (const auto& v : o.vessels) {
            readme += " " + v;
        }
        readme += "\n";
    }
    readme += "roles:";
    for (const auto& r : table) {
        readme += " " + r.role;
    }
    readme += "\nKeep ca.key off the boat: only `harbour security renew` needs it.\n";
    write_file(dir / "README", readme);
}

void renew(const std::string& dir_arg, sys_time until)
{
    const fs::path dir = checked_dir(dir_arg);
    if (!fs::exists(dir / "ca.key") || !fs::exists(dir / "ca.pem")) {
        throw input_error(
            dir.string() + ": no CA here (ca.pem, ca.key): `harbour security init` it first");
    }
    const std::string gov = read_file(dir / "governance.xml");
    const auto lo_text = element(gov, "min"), hi_text = element(gov, "max");
    const int lo = lo_text.empty() ? 0 : std::stoi(lo_text);
    const int hi = hi_text.empty() ? 230 : std::stoi(hi_text);
    const auto now = std::chrono::system_clock::now();
    sign_governance(dir);
    int serial = 100 + static_cast<int>(std::chrono::system_clock::to_time_t(now) % 100000) * 16;
    for (const auto& r : table) {
        issue_role(dir, r, now, until, lo, hi, ++serial);
    }
}

std::string cyclone_fragment(const std::string& dir_arg, std::string_view role)
{
    const fs::path dir = checked_dir(dir_arg);
    rights_of(role); // a known role
    const fs::path rd = role_dir(dir, role);
    for (const fs::path& f : {dir / "ca.pem", dir / "governance.p7s", rd / "cert.pem",
             rd / "key.pem", rd / "permissions.p7s", rd / "permissions.xml"}) {
        if (!fs::exists(f)) {
            throw input_error("--security: " + f.string()
                + " is missing (make the directory with `harbour security init DIR`)");
        }
    }
    const std::string perms = read_file(rd / "permissions.xml");
    const auto now = std::chrono::system_clock::now();
    const std::string nb = element(perms, "not_before"), na = element(perms, "not_after");
    const std::string where = (rd / "permissions.xml").string();
    if (na.empty() || nb.empty()) {
        throw input_error("--security: " + where + ": no validity");
    }
    if (parse_dds_time(na, where) <= now) {
        throw input_error("--security: the permissions of role '" + std::string(role) + "' in "
            + dir.string() + " expired at " + na + " UTC (harbour security renew " + dir.string()
            + ")");
    }
    if (parse_dds_time(nb, where) > now) {
        throw input_error("--security: the permissions of role '" + std::string(role) + "' in "
            + dir.string() + " are valid only from " + nb + " UTC");
    }
    const auto uri = [](const fs::path& p) { return "file:" + p.string(); };
    std::string x = "<Security><Authentication>";
    x += "<IdentityCA>" + uri(dir / "ca.pem") + "</IdentityCA>";
    x += "<IdentityCertificate>" + uri(rd / "cert.pem") + "</IdentityCertificate>";
    x += "<PrivateKey>" + uri(rd / "key.pem") + "</PrivateKey>";
    x += "</Authentication><AccessControl>";
    x += "<PermissionsCA>" + uri(dir / "ca.pem") + "</PermissionsCA>";
    x += "<Governance>" + uri(dir / "governance.p7s") + "</Governance>";
    x += "<Permissions>" + uri(rd / "permissions.p7s") + "</Permissions>";
    x += "</AccessControl></Security>";
    return x;
}

std::string cyclone_config(const std::string& dir, std::string_view role)
{
    const std::string fragment = cyclone_fragment(dir, role);
    std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    x += "<!-- harbour role '" + std::string(role) + "': " + rights_of(role).what
        + ". Loopback only; for two hosts take the interface and peers of two-host.xml. -->\n";
    x += "<CycloneDDS xmlns=\"https://cdds.io/config\">\n  <Domain Id=\"any\">\n";
    x += "    <General>\n      <Interfaces><NetworkInterface name=\"lo\"/></Interfaces>\n";
    x += "      <AllowMulticast>false</AllowMulticast>\n    </General>\n";
    // As deploy/dds/cyclonedds-loopback.xml: a dead reader must not fill a writer's history
    // before its lease runs out.
    x += "    <Internal><Watermarks><WhcHigh>8MB</WhcHigh><WhcHighInit>8MB</WhcHighInit>"
         "</Watermarks></Internal>\n";
    x += "    <Discovery>\n      <ParticipantIndex>auto</ParticipantIndex>\n";
    x += "      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>\n";
    x += "      <Peers><Peer address=\"127.0.0.1\"/></Peers>\n    </Discovery>\n";
    x += "    " + fragment + "\n";
    x += "  </Domain>\n</CycloneDDS>\n";
    return x;
}

std::string participant_config(
    const std::string& base, const std::string& dir, std::string_view role)
{
    const std::string fragment = cyclone_fragment(dir, role);
    return base.empty() ? fragment : base + "," + fragment;
}

} // namespace harbour::security
