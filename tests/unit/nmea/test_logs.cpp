// The reader on the real receiver logs: what it accepts, by type, against a count made here
// independently (a regular expression and a checksum of the test's own), the positions, speeds
// and courses against what gpsd 3.22 reports for the same logs, and a capture corrupted here on
// purpose, of which exactly the untouched sentences must be accepted.

#include "harbour/nmea/reader.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace harbour::nmea;
namespace fs = std::filesystem;

const fs::path logs_dir = HARBOUR_NAV_LOGS;

const std::vector<std::string> log_names{"gpsd_bundg_zeus_9.log", "gpsd_saab-r4.log",
    "gpsd_humminbird-M37.log", "gpsd_rst39.log", "signalk_gps.log", "signalk_plaka.log"};

const std::set<std::string> decoded_types{
    "RMC", "GGA", "GNS", "GLL", "VTG", "ZDA", "HDT", "HDG", "HDM", "THS", "ROT", "PASHR"};

std::string slurp(const fs::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::vector<std::string> file_lines(const std::string& text)
{
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) {
        if (!l.empty() && l.back() == '\r') {
            l.pop_back();
        }
        out.push_back(l);
    }
    return out;
}

// The independent check: the address of a line that is one whole sentence with a good checksum
// (empty otherwise). The XOR is taken over the characters between the start and the '*'.
std::string checked_address(const std::string& line)
{
    static const std::regex shape(R"(^[$!]([A-Z0-9]+)(,[^$!*]*)?\*([0-9A-Fa-f]{2})$)");
    std::smatch m;
    if (line.size() > 80 || !std::regex_match(line, m, shape)) {
        return {};
    }
    int x = 0;
    for (std::size_t i = 1; i < line.size() - 3; ++i) {
        x ^= static_cast<unsigned char>(line[i]);
    }
    if (x != std::stoi(m[3].str(), nullptr, 16)) {
        return {};
    }
    return m[1].str();
}

std::string type_of(const std::string& line, const std::string& address)
{
    return line[0] == '$' && address[0] == 'P' ? address : address.substr(2);
}

struct decoded_log {
    reader_counts counts;
    std::vector<sentence> sentences;
};

decoded_log decode(const std::string& bytes)
{
    decoded_log d;
    reader rd;
    const auto on = [&](const reader::result& r) {
        if (const auto* s = std::get_if<sentence>(&r.outcome)) {
            d.sentences.push_back(*s);
        }
    };
    rd.feed(bytes, on);
    rd.finish(on);
    d.counts = rd.counts();
    return d;
}

class NmeaLogs : public ::testing::TestWithParam<std::string> {
protected:
    void SetUp() override
    {
        if (!fs::is_directory(logs_dir)) {
            GTEST_SKIP() << "the receiver logs are not at " << logs_dir;
        }
    }
};

TEST_P(NmeaLogs, AcceptedByTypeMatchAnIndependentCount)
{
    const auto text = slurp(logs_dir / GetParam());
    ASSERT_FALSE(text.empty());
    std::map<std::string, std::size_t> expected;
    std::size_t unsupported = 0, comments = 0, blank = 0;
    for (const auto& line : file_lines(text)) {
        const auto address = checked_address(line);
        if (line.empty()) {
            ++blank;
        } else if (line[0] == '#') {
            ++comments;
        } else if (address.empty()) {
            ADD_FAILURE() << "a line of the log fails the test's own check: " << line;
        } else if (line[0] == '$' && decoded_types.count(type_of(line, address)) != 0) {
            ++expected[type_of(line, address)];
        } else {
            ++unsupported;
        }
    }
    const auto got = decode(text);
    EXPECT_EQ(got.counts.accepted, expected);
    EXPECT_EQ(got.counts.rejected_for(reject_reason::unsupported), unsupported);
    EXPECT_EQ(got.counts.rejected_for(reject_reason::no_start), comments);
    EXPECT_EQ(got.counts.rejected_for(reject_reason::empty), blank);
    EXPECT_EQ(got.counts.errors(), comments + blank);
}

// The counts the logs' README states.
TEST_P(NmeaLogs, CountsTheReadmeStates)
{
    const auto got = decode(slurp(logs_dir / GetParam())).counts.accepted;
    const auto count = [&](const std::string& t) { return got.count(t) ? got.at(t) : 0u; };
    if (GetParam() == "gpsd_bundg_zeus_9.log") {
        EXPECT_EQ(count("RMC"), 146u);
        EXPECT_EQ(count("GGA"), 138u);
        EXPECT_EQ(count("VTG"), 148u);
        EXPECT_EQ(count("HDG"), 1457u);
    } else if (GetParam() == "gpsd_saab-r4.log") {
        for (const auto* t : {"RMC", "GGA", "VTG", "GLL", "HDT", "ROT"}) {
            EXPECT_EQ(count(t), 12u) << t;
        }
    } else if (GetParam() == "gpsd_rst39.log") {
        EXPECT_EQ(count("PASHR"), 100u);
    } else if (GetParam() == "signalk_plaka.log") {
        EXPECT_EQ(count("RMC"), 0u);
        EXPECT_EQ(count("GGA"), 0u);
        EXPECT_GT(count("GLL"), 0u);
    }
}

TEST_P(NmeaLogs, EmptyHeadingsAreAcceptedWithoutAValue)
{
    const auto got = decode(slurp(logs_dir / GetParam()));
    std::size_t hdt_lines = 0, empty_hdt_lines = 0;
    for (const auto& line : file_lines(slurp(logs_dir / GetParam()))) {
        if (line.size() > 6 && line.substr(3, 4) == "HDT,") {
            ++hdt_lines;
            empty_hdt_lines += line.substr(7, 1) == ",";
        }
    }
    std::size_t with_value = 0, without = 0;
    for (const auto& s : got.sentences) {
        if (const auto* h = std::get_if<hdt>(&s.data)) {
            (h->heading_true_deg ? with_value : without) += 1;
        }
    }
    EXPECT_EQ(with_value + without, hdt_lines);
    EXPECT_EQ(without, empty_hdt_lines);
}

INSTANTIATE_TEST_SUITE_P(RealLogs, NmeaLogs, ::testing::ValuesIn(log_names), [](const auto& info) {
    std::string n = info.param;
    for (auto& c : n) {
        c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    }
    return n;
});

// Against gpsd 3.22's reports of the four gpsd logs.
class NmeaGolden : public NmeaLogs { };

struct golden {
    std::vector<std::pair<double, double>> positions; // TPV lat, lon (deg)
    std::vector<double> speeds; // TPV speed (m/s, 3 decimals)
    std::vector<double> tracks; // TPV track (deg, 4 decimals)
    std::vector<double> headings; // ATT heading (deg)
    std::set<std::string> times; // TPV time's time of day, "hh:mm:ss"
};

golden read_golden(const fs::path& p)
{
    golden g;
    std::ifstream in(p);
    for (std::string line; std::getline(in, line);) {
        const auto j = nlohmann::json::parse(line, nullptr, false);
        if (j.is_discarded() || !j.contains("class")) {
            continue;
        }
        if (j["class"] == "TPV") {
            if (j.contains("lat") && j.contains("lon")) {
                g.positions.emplace_back(j["lat"].get<double>(), j["lon"].get<double>());
            }
            if (j.contains("speed")) {
                g.speeds.push_back(j["speed"].get<double>());
            }
            if (j.contains("track")) {
                g.tracks.push_back(j["track"].get<double>());
            }
            if (j.contains("time")) {
                g.times.insert(j["time"].get<std::string>().substr(11, 8));
            }
        } else if (j["class"] == "ATT" && j.contains("heading")) {
            g.headings.push_back(j["heading"].get<double>());
        }
    }
    return g;
}

TEST_P(NmeaGolden, PositionsSpeedsAndTracksMatchGpsd)
{
    const auto g = read_golden(logs_dir / "golden-gpsd-3.22" / (GetParam() + ".chk"));
    ASSERT_FALSE(g.positions.empty());
    const auto got = decode(slurp(logs_dir / GetParam()));
    std::vector<std::pair<double, double>> positions, rmc_positions;
    std::vector<double> speeds_mps, tracks, headings, rmc_speeds_mps, rmc_tracks;
    std::set<std::string> times;
    for (const auto& s : got.sentences) {
        std::visit(
            [&](const auto& d) {
                using T = std::decay_t<decltype(d)>;
                if constexpr (requires { d.lat_deg; }) {
                    if (d.lat_deg && d.lon_deg) {
                        positions.emplace_back(*d.lat_deg, *d.lon_deg);
                        if constexpr (std::is_same_v<T, rmc>) {
                            rmc_positions.emplace_back(*d.lat_deg, *d.lon_deg);
                        }
                    }
                }
                if constexpr (requires { d.sog_kn; }) {
                    if (d.sog_kn) {
                        speeds_mps.push_back(*d.sog_kn * 1852.0 / 3600.0);
                        if constexpr (std::is_same_v<T, rmc>) {
                            rmc_speeds_mps.push_back(*d.sog_kn * 1852.0 / 3600.0);
                        }
                    }
                }
                if constexpr (requires { d.cog_true_deg; }) {
                    if (d.cog_true_deg) {
                        tracks.push_back(*d.cog_true_deg);
                        if constexpr (std::is_same_v<T, rmc>) {
                            rmc_tracks.push_back(*d.cog_true_deg);
                        }
                    }
                }
                if constexpr (std::is_same_v<T, hdt>) {
                    if (d.heading_true_deg && s.talker != "HE") { // gpsd 3.22 drops HEHDT
                        headings.push_back(*d.heading_true_deg);
                    }
                }
            },
            s.data);
        if (const auto t = time_of_day(s)) {
            char buf[16];
            std::snprintf(
                buf, sizeof buf, "%02d:%02d:%02d", t->hour, t->minute, static_cast<int>(t->second));
            times.insert(buf);
        }
    }
    const auto near_any = [](const auto& list, auto&& close) {
        for (const auto& v : list) {
            if (close(v)) {
                return true;
            }
        }
        return false;
    };
    // Every position gpsd reports is one of ours to 1e-7° (gpsd prints 9 decimals) ...
    for (const auto& [lat, lon] : g.positions) {
        EXPECT_TRUE(near_any(positions,
            [&](const auto& p) {
                return std::abs(p.first - lat) <= 1e-7 && std::abs(p.second - lon) <= 1e-7;
            }))
            << GetParam() << ": gpsd's " << lat << ", " << lon << " not decoded";
    }
    // ... and every RMC position of ours is one gpsd reports (it merges a cycle's GGA and GLL
    // into one report, so not every one of those appears on its own).
    for (const auto& [lat, lon] : rmc_positions) {
        EXPECT_TRUE(near_any(g.positions,
            [&](const auto& p) {
                return std::abs(p.first - lat) <= 1e-7 && std::abs(p.second - lon) <= 1e-7;
            }))
            << GetParam() << ": our " << lat << ", " << lon << " not reported by gpsd";
    }
    // Every speed an RMC of ours carries is one gpsd reports, to its 3 decimals of m/s. Not the
    // other way round: gpsd also reports speeds it derived from successive positions.
    ASSERT_FALSE(rmc_speeds_mps.empty());
    for (const double v : rmc_speeds_mps) {
        EXPECT_TRUE(near_any(g.speeds, [&](double s) { return std::abs(s - v) <= 0.0005; }))
            << GetParam() << ": our RMC speed " << v << " m/s not reported by gpsd";
    }
    // Courses: gpsd replaces a few (7 of 146 in the B&G log) by the track it derived from the
    // cycle's positions, so nearly all, not all, of ours are among its reports.
    std::size_t tracks_found = 0;
    for (const double v : rmc_tracks) {
        tracks_found += near_any(g.tracks, [&](double t) { return std::abs(t - v) <= 0.00005; });
    }
    EXPECT_GE(static_cast<double>(tracks_found), 0.95 * static_cast<double>(rmc_tracks.size()))
        << GetParam();
    EXPECT_EQ(headings.size(), g.headings.size());
    for (const double v : g.headings) {
        EXPECT_TRUE(near_any(headings, [&](double h) { return std::abs(h - v) <= 0.0005; }))
            << GetParam() << ": gpsd's heading " << v;
    }
    // gpsd moves pre-2017 dates by 1024 weeks, but not the time of day.
    for (const auto& t : g.times) {
        EXPECT_EQ(times.count(t), 1u) << GetParam() << ": gpsd's time " << t;
    }
}

INSTANTIATE_TEST_SUITE_P(GpsdLogs, NmeaGolden,
    ::testing::Values(
        "gpsd_bundg_zeus_9.log", "gpsd_saab-r4.log", "gpsd_humminbird-M37.log", "gpsd_rst39.log"),
    [](const auto& info) {
        std::string n = info.param;
        for (auto& c : n) {
            c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
        }
        return n;
    });

// A real capture damaged here: checksums flipped, lines spliced, debug noise and binary bytes
// put in. Exactly the sentences left whole are accepted.
TEST(NmeaCorrupted, AcceptsExactlyTheUntouchedSentences)
{
    if (!fs::is_directory(logs_dir)) {
        GTEST_SKIP() << "the receiver logs are not at " << logs_dir;
    }
    const auto lines = file_lines(slurp(logs_dir / "gpsd_bundg_zeus_9.log"));
    std::string bytes;
    std::map<std::string, std::size_t> expected;
    std::size_t flipped = 0, spliced = 0;
    const auto keep = [&](const std::string& line) {
        const auto address = checked_address(line);
        if (!address.empty() && line[0] == '$' && decoded_types.count(type_of(line, address))) {
            ++expected[type_of(line, address)];
        }
    };
    for (std::size_t i = 0; i < lines.size(); ++i) {
        std::string line = lines[i];
        const bool sentence_line = !checked_address(line).empty();
        if (sentence_line && i % 7 == 3) {
            // Another hex digit in the checksum's last place: never the right one.
            char& c = line.back();
            c = c == '0' ? '1' : '0';
            ++flipped;
            bytes += line + "\r\n";
        } else if (sentence_line && i % 11 == 5 && i + 1 < lines.size()
            && !checked_address(lines[i + 1]).empty()) {
            // A sentence cut off in the middle, the next one glued to it.
            bytes += line.substr(0, line.size() / 2) + lines[i + 1] + "\r\n";
            keep(lines[i + 1]);
            ++spliced;
            ++i;
        } else {
            if (i % 13 == 0) {
                bytes += "[debug] nmea0183 port reset, baud=4800\n";
            }
            if (i % 17 == 0) {
                bytes += std::string("\x00\x7f\xb5\x62\x01\x07\x5c\x00\xe8\x03", 10) + "\r\n";
            }
            bytes += line + (i % 2 ? "\n" : "\r\n");
            keep(line);
        }
    }
    ASSERT_GT(flipped, 100u);
    ASSERT_GT(spliced, 50u);
    const auto got = decode(bytes);
    EXPECT_EQ(got.counts.accepted, expected);
    EXPECT_EQ(got.counts.rejected_for(reject_reason::bad_checksum), flipped);
    EXPECT_EQ(got.counts.rejected_for(reject_reason::spliced), spliced);
    // Byte at a time, the same.
    reader rd;
    for (const char c : bytes) {
        rd.feed(std::string_view(&c, 1), {});
    }
    rd.finish({});
    EXPECT_EQ(rd.counts().accepted, expected);
}

} // namespace
