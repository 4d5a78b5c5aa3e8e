// `harbour nav-decode` on the real receiver logs. The expected rows are made here from the log's
// text with the test's own field splitting, checksum and degree conversion, and x/y with
// GeographicLib directly: positions must agree to 1e-7°, x/y to 1 cm, speed, course, heading and
// rate as sent (to rounding of the unit conversion). The JSON counts are checked against a count
// of the log's lines.

#include "cli_run.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using harbour::test::lines;
using harbour::test::run_argv;
using harbour::test::slurp;

const fs::path logs_dir = HARBOUR_NAV_LOGS;
const std::string bin = HARBOUR_BIN;

const std::set<std::string> decoded_types{
    "RMC", "GGA", "GNS", "GLL", "VTG", "ZDA", "HDT", "HDG", "HDM", "THS", "ROT", "PASHR"};

std::vector<std::string> split(const std::string& s, char sep)
{
    std::vector<std::string> out;
    std::string cur;
    for (char c : s) {
        if (c == sep) {
            out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

// The fields of a line that is one sentence with a good checksum ([0] the address), or empty.
std::vector<std::string> checked_fields(std::string line)
{
    if (!line.empty() && line.back() == '\r') {
        line.pop_back();
    }
    if (line.size() < 4 || (line[0] != '$' && line[0] != '!') || line[line.size() - 3] != '*') {
        return {};
    }
    const std::string body = line.substr(1, line.size() - 4);
    if (body.find_first_of("$!*") != std::string::npos) {
        return {};
    }
    unsigned x = 0;
    for (unsigned char c : body) {
        x ^= c;
    }
    if (x != std::stoul(line.substr(line.size() - 2), nullptr, 16)) {
        return {};
    }
    return split(body, ',');
}

std::optional<double> num(const std::vector<std::string>& f, std::size_t i)
{
    if (i >= f.size() || f[i].empty()) {
        return std::nullopt;
    }
    return std::stod(f[i]);
}

// ddmm.mmmm at f[i], hemisphere at f[i+1]: another way round than the reader's (the whole value
// divided by 100).
std::optional<double> coordinate(const std::vector<std::string>& f, std::size_t i)
{
    const auto v = num(f, i);
    if (!v || i + 1 >= f.size()) {
        return std::nullopt;
    }
    const double deg = std::floor(*v / 100.0);
    const double d = deg + (*v - deg * 100.0) / 60.0;
    return f[i + 1] == "S" || f[i + 1] == "W" ? -d : d;
}

struct expected_row {
    std::string sentence;
    std::optional<double> lat, lon, sog, cog, heading, rot;
    std::optional<int> quality;
};

struct expectation {
    std::vector<expected_row> rows;
    std::map<std::string, std::size_t> accepted;
    std::map<std::string, std::size_t> rejected;
};

expectation expect_from(const std::string& text)
{
    expectation e;
    std::optional<double> variation;
    for (const auto& line : lines(text)) {
        const auto f = checked_fields(line);
        if (f.empty()) {
            const std::string l
                = !line.empty() && line.back() == '\r' ? line.substr(0, line.size() - 1) : line;
            ++e.rejected[l.empty() ? "empty" : l[0] == '#' ? "no_start" : "unexplained"];
            continue;
        }
        const std::string& a = f[0];
        const std::string type = line[0] == '$' && a[0] == 'P' ? a : a.substr(2);
        if (line[0] != '$' || decoded_types.count(type) == 0) {
            ++e.rejected["unsupported"];
            continue;
        }
        ++e.accepted[type];
        expected_row r;
        r.sentence = a;
        const auto field = [&](std::size_t i) { return i < f.size() ? f[i] : std::string{}; };
        if (type == "RMC") {
            if (!field(10).empty()) {
                variation = *num(f, 10) * (field(11) == "W" ? -1.0 : 1.0);
            }
            if (field(2) == "A") {
                r.lat = coordinate(f, 3);
                r.lon = coordinate(f, 5);
                if (const auto kn = num(f, 7)) {
                    r.sog = *kn * 1852.0 / 3600.0;
                }
                r.cog = num(f, 8);
            }
        } else if (type == "GGA") {
            if (!field(6).empty()) {
                r.quality = std::stoi(field(6));
            }
            if (field(6) != "0") {
                r.lat = coordinate(f, 2);
                r.lon = coordinate(f, 4);
            }
        } else if (type == "GLL") {
            if (field(6) != "V") {
                r.lat = coordinate(f, 1);
                r.lon = coordinate(f, 3);
            }
        } else if (type == "VTG") {
            if (field(9) != "N") {
                r.cog = num(f, 1);
                if (const auto kn = num(f, 5)) {
                    r.sog = *kn * 1852.0 / 3600.0;
                }
            }
        } else if (type == "HDT") {
            r.heading = num(f, 1);
        } else if (type == "HDG") {
            if (!field(4).empty()) {
                variation = *num(f, 4) * (field(5) == "W" ? -1.0 : 1.0);
            }
            const double dev = num(f, 2).value_or(0.0) * (field(3) == "W" ? -1.0 : 1.0);
            if (num(f, 1) && variation) {
                r.heading = std::fmod(*num(f, 1) + dev + *variation + 360.0, 360.0);
            }
        } else if (type == "HDM") {
            if (num(f, 1) && variation) {
                r.heading = std::fmod(*num(f, 1) + *variation + 360.0, 360.0);
            }
        } else if (type == "ROT") {
            if (field(2) != "V" && num(f, 1)) {
                r.rot = *num(f, 1) / 60.0;
            }
        } else if (type == "PASHR") {
            if (field(3) == "T") {
                r.heading = num(f, 2);
            }
            if (!field(10).empty()) {
                r.quality = std::stoi(field(10));
            }
        }
        if (r.lat || r.sog || r.cog || r.heading || r.rot) {
            e.rows.push_back(r);
        }
    }
    return e;
}

std::optional<double> cell(const std::vector<std::string>& c, std::size_t i)
{
    return c[i].empty() ? std::nullopt : std::optional(std::stod(c[i]));
}

void expect_near(const std::optional<double>& got, const std::optional<double>& want, double tol,
    const std::string& what)
{
    ASSERT_EQ(got.has_value(), want.has_value()) << what;
    if (got) {
        EXPECT_NEAR(*got, *want, tol) << what;
    }
}

class NavDecode : public ::testing::TestWithParam<std::string> {
protected:
    void SetUp() override
    {
        if (!fs::is_directory(logs_dir)) {
            GTEST_SKIP() << "the receiver logs are not at " << logs_dir;
        }
        dir_ = fs::temp_directory_path()
            / ("harbour_nav_decode_" + std::to_string(::getpid()) + "_" + name());
        fs::create_directories(dir_);
    }
    void TearDown() override
    {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    std::string name() const
    {
        std::string n = GetParam();
        for (auto& c : n) {
            c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
        }
        return n;
    }

    // Runs nav-decode on the log and checks every row; `origin` empty: the first fix.
    void check(const std::vector<std::string>& origin_args,
        std::optional<std::pair<double, double>> origin)
    {
        const fs::path log = logs_dir / GetParam();
        const fs::path csv = dir_ / "out.csv";
        std::vector<std::string> args{
            "nav-decode", "--nmea", log.string(), "--csv", csv.string(), "--json"};
        args.insert(args.end(), origin_args.begin(), origin_args.end());
        const auto res = run_argv(bin, args, dir_ / "stdout", dir_ / "stderr");
        ASSERT_EQ(res.status, 0) << res.err;
        const auto expected = expect_from(slurp(log));
        EXPECT_EQ(expected.rejected.count("unexplained"), 0u);

        const auto out_lines = lines(res.out);
        ASSERT_FALSE(out_lines.empty());
        const auto j = nlohmann::json::parse(out_lines.back());
        std::map<std::string, std::size_t> accepted, rejected;
        for (const auto& [k, v] : j.at("accepted").items()) {
            accepted[k] = v.get<std::size_t>();
        }
        for (const auto& [k, v] : j.at("rejected").items()) {
            rejected[k] = v.get<std::size_t>();
        }
        EXPECT_EQ(accepted, expected.accepted);
        EXPECT_EQ(rejected, expected.rejected);

        const auto rows = lines(slurp(csv));
        ASSERT_FALSE(rows.empty());
        EXPECT_EQ(rows[0],
            "utc,sentence,lat_deg,lon_deg,x,y,sog_mps,cog_deg,heading_true_deg,rot_deg_s,"
            "fix_quality");
        ASSERT_EQ(rows.size() - 1, expected.rows.size());
        std::optional<GeographicLib::LocalCartesian> frame;
        if (origin) {
            frame.emplace(origin->first, origin->second, 0.0);
        }
        std::size_t positions = 0;
        for (std::size_t i = 1; i < rows.size(); ++i) {
            const auto c = split(rows[i], ',');
            ASSERT_EQ(c.size(), 11u) << rows[i];
            const auto& want = expected.rows[i - 1];
            const std::string at = GetParam() + " row " + std::to_string(i) + ": " + rows[i];
            EXPECT_EQ(c[1], want.sentence) << at;
            expect_near(cell(c, 2), want.lat, 1e-7, at + " lat");
            expect_near(cell(c, 3), want.lon, 1e-7, at + " lon");
            if (want.lat) {
                if (!frame) {
                    frame.emplace(*want.lat, *want.lon, 0.0);
                }
                double e = 0, n = 0, u = 0;
                frame->Forward(*want.lat, *want.lon, 0.0, e, n, u);
                expect_near(cell(c, 4), n, 0.01, at + " x");
                expect_near(cell(c, 5), e, 0.01, at + " y");
                ++positions;
            } else {
                EXPECT_TRUE(c[4].empty() && c[5].empty()) << at;
            }
            expect_near(cell(c, 6), want.sog, 1e-12, at + " sog");
            expect_near(cell(c, 7), want.cog, 0.0, at + " cog");
            expect_near(cell(c, 8), want.heading, 1e-9, at + " heading");
            expect_near(cell(c, 9), want.rot, 1e-12, at + " rot");
            EXPECT_EQ(c[10], want.quality ? std::to_string(*want.quality) : "") << at;
        }
        EXPECT_GT(positions, 0u);
    }

    fs::path dir_;
};

TEST_P(NavDecode, RowsAndCountsMatchAnIndependentDecoding)
{
    check({}, std::nullopt);
}

TEST_P(NavDecode, AGivenOrigin)
{
    // An origin about 1 km from the first fix, so that no x/y is 0 by construction.
    const auto e = expect_from(slurp(logs_dir / GetParam()));
    for (const auto& r : e.rows) {
        if (r.lat) {
            const double lat0 = *r.lat + 0.007, lon0 = *r.lon - 0.011;
            char arg[64];
            std::snprintf(arg, sizeof arg, "%.9f,%.9f", lat0, lon0);
            check({"--origin", arg},
                std::pair{std::stod(split(arg, ',')[0]), std::stod(split(arg, ',')[1])});
            return;
        }
    }
    GTEST_SKIP() << GetParam() << " has no position";
}

INSTANTIATE_TEST_SUITE_P(RealLogs, NavDecode,
    ::testing::Values("gpsd_bundg_zeus_9.log", "gpsd_saab-r4.log", "gpsd_humminbird-M37.log",
        "gpsd_rst39.log", "signalk_gps.log", "signalk_plaka.log"),
    [](const auto& info) {
        std::string n = info.param;
        for (auto& c : n) {
            c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
        }
        return n;
    });

TEST(NavDecodeInput, BadFlagsAndFilesExitTwoWithOneLine)
{
    if (!fs::is_directory(logs_dir)) {
        GTEST_SKIP() << "the receiver logs are not at " << logs_dir;
    }
    const fs::path dir
        = fs::temp_directory_path() / ("harbour_nav_decode_bad_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const auto run = [&](const std::vector<std::string>& args) {
        return run_argv(bin, args, dir / "stdout", dir / "stderr");
    };
    const std::string csv = (dir / "out.csv").string();
    struct bad_case {
        std::vector<std::string> args;
        std::string says;
    };
    const std::vector<bad_case> cases{
        {{"nav-decode", "--csv", csv}, "--nmea is required"},
        {{"nav-decode", "--nmea", (dir / "missing.log").string(), "--csv", csv}, "cannot open"},
        {{"nav-decode", "--nmea", dir.string(), "--csv", csv}, dir.string() + ":1: cannot read"},
        {{"nav-decode", "--nmea", (logs_dir / "gpsd_rst39.log").string()}, "--csv is required"},
        {{"nav-decode", "--nmea", (logs_dir / "gpsd_rst39.log").string(), "--csv", csv, "--origin",
             "95,3"},
            "--origin"},
        {{"nav-decode", "--nmea", (logs_dir / "gpsd_rst39.log").string(), "--csv", csv, "--origin",
             "52"},
            "--origin"},
        {{"nav-decode", "--nmea", (logs_dir / "gpsd_rst39.log").string(), "--csv",
             (dir / "no" / "such" / "dir.csv").string()},
            "--csv: cannot open"},
        {{"nav-decode", "--frobnicate"}, "frobnicate"},
    };
    for (const auto& c : cases) {
        const auto r = run(c.args);
        EXPECT_EQ(r.status, 2) << c.args.back() << ": " << r.err;
        EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
}

} // namespace
