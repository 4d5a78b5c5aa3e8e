// `harbour nav-decode`: reads a receiver's NMEA 0183 log with harbour's own reader and writes one
// CSV row per accepted sentence that carries a position, a speed or course, a heading or a rate
// of turn, with the position also in the harbour's local frame (docs/navigation.md,
// "harbour nav-decode").
//   harbour nav-decode --nmea boat.log --csv boat.csv --json

#include "cli_flags.hpp"
#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/nav/local_frame.hpp"
#include "harbour/nmea/reader.hpp"

#include <cxxopts.hpp>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace {

namespace nmea = harbour::nmea;
using harbour::common::input_error;

constexpr double knot_mps = 1852.0 / 3600.0; // one knot (m/s)

// The shortest text that reads back as the same double: the value as decoded, nothing rounded.
std::string exact(double v)
{
    char buf[32];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return ec == std::errc{} ? std::string(buf, end) : std::string{};
}

std::string exact(const std::optional<double>& v)
{
    return v ? exact(*v) : std::string{};
}

// Degrees wrapped to [0, 360).
double wrap_360(double deg)
{
    const double w = std::fmod(deg, 360.0);
    return w < 0.0 ? w + 360.0 : w;
}

std::string time_text(const nmea::utc_time& t, const std::optional<nmea::utc_date>& d)
{
    char buf[48];
    const int whole = static_cast<int>(t.second);
    const int ms = static_cast<int>(std::lround((t.second - whole) * 1000.0));
    // A fraction that rounds up to the next second keeps .999 rather than carrying.
    const int msc = ms > 999 ? 999 : ms;
    if (d) {
        std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", d->year, d->month,
            d->day, t.hour, t.minute, whole, msc);
    } else {
        std::snprintf(buf, sizeof buf, "%02d:%02d:%02d.%03d", t.hour, t.minute, whole, msc);
    }
    return buf;
}

// One CSV row in the making; empty optionals are empty cells.
struct row {
    std::optional<double> lat, lon, x, y, sog_mps, cog_deg, heading_deg, rot_deg_s;
    std::optional<int> quality;
    bool carries() const { return lat || sog_mps || cog_deg || heading_deg || rot_deg_s; }
};

// What the rows need from earlier sentences: the date, the magnetic variation, the origin.
class decoder_state {
public:
    explicit decoder_state(std::optional<harbour::nav::datum> origin)
    {
        if (origin) {
            frame_.emplace(*origin);
        }
    }

    // The row of `s` (nothing set when it carries nothing), updating the state first.
    row make_row(const nmea::sentence& s)
    {
        row r;
        std::visit([&](const auto& d) { fill(d, r); }, s.data);
        if (r.lat && r.lon) {
            if (!frame_) {
                frame_.emplace(harbour::nav::datum{*r.lat, *r.lon, 0.0});
            }
            try {
                const auto p = frame_->forward(*r.lat, *r.lon);
                r.x = p.x_m;
                r.y = p.y_m;
            } catch (const harbour::common::domain_error&) {
                // Farther than the local frame reaches: the position stays, x and y are empty.
                ++too_far_;
            }
        }
        return r;
    }

    const std::optional<nmea::utc_date>& date() const { return date_; }
    std::size_t too_far() const { return too_far_; }
    std::optional<harbour::nav::datum> origin() const
    {
        return frame_ ? std::optional(frame_->origin()) : std::nullopt;
    }

private:
    static bool usable(const std::optional<char>& mode) { return mode != 'N'; }

    void fill(const nmea::rmc& d, row& r)
    {
        if (d.date) {
            date_ = d.date;
        }
        if (d.magnetic_variation_deg) {
            variation_ = d.magnetic_variation_deg;
        }
        if (d.status == 'V' || !usable(d.mode)) {
            return; // the receiver says the fix is not valid
        }
        r.lat = d.lat_deg;
        r.lon = d.lon_deg;
        if (d.sog_kn) {
            r.sog_mps = *d.sog_kn * knot_mps;
        }
        r.cog_deg = d.cog_true_deg;
    }
    void fill(const nmea::gga& d, row& r)
    {
        r.quality = d.quality;
        if (d.quality != 0) {
            r.lat = d.lat_deg;
            r.lon = d.lon_deg;
        }
    }
    void fill(const nmea::gns& d, row& r)
    {
        if (!d.mode || d.mode->find_first_not_of('N') != std::string::npos) {
            r.lat = d.lat_deg;
            r.lon = d.lon_deg;
        }
    }
    void fill(const nmea::gll& d, row& r)
    {
        if (d.status != 'V' && usable(d.mode)) {
            r.lat = d.lat_deg;
            r.lon = d.lon_deg;
        }
    }
    void fill(const nmea::vtg& d, row& r)
    {
        if (!usable(d.mode)) {
            return;
        }
        if (d.sog_kn) {
            r.sog_mps = *d.sog_kn * knot_mps;
        } else if (d.sog_kmh) {
            r.sog_mps = *d.sog_kmh / 3.6;
        }
        r.cog_deg = d.cog_true_deg;
    }
    void fill(const nmea::zda& d, row&)
    {
        if (d.date) {
            date_ = d.date;
        }
    }
    void fill(const nmea::hdt& d, row& r) { r.heading_deg = d.heading_true_deg; }
    void fill(const nmea::hdg& d, row& r)
    {
        if (d.variation_deg) {
            variation_ = d.variation_deg;
        }
        // Magnetic = sensor + deviation; true = magnetic + variation (east positive).
        if (d.heading_sensor_deg && variation_) {
            r.heading_deg
                = wrap_360(*d.heading_sensor_deg + d.deviation_deg.value_or(0.0) + *variation_);
        }
    }
    void fill(const nmea::hdm& d, row& r)
    {
        if (d.heading_magnetic_deg && variation_) {
            r.heading_deg = wrap_360(*d.heading_magnetic_deg + *variation_);
        }
    }
    void fill(const nmea::ths& d, row& r)
    {
        if (d.mode != 'V') {
            r.heading_deg = d.heading_true_deg;
        }
    }
    void fill(const nmea::rot& d, row& r)
    {
        if (d.status != 'V' && d.rate_deg_min) {
            r.rot_deg_s = *d.rate_deg_min / 60.0;
        }
    }
    void fill(const nmea::pashr& d, row& r)
    {
        if (d.heading_true) {
            r.heading_deg = d.heading_deg;
        }
        r.quality = d.gps_quality;
    }

    std::optional<harbour::nav::local_frame> frame_;
    std::optional<nmea::utc_date> date_;
    std::optional<double> variation_; // (deg, east positive)
    std::size_t too_far_ = 0;
};

int run_nav_decode(int argc, char** argv)
{
    cxxopts::Options o("harbour nav-decode",
        "Decodes an NMEA 0183 log with harbour's reader: one CSV row per sentence carrying a "
        "position, speed/course, heading or rate of turn (docs/navigation.md).");
    o.custom_help("--nmea FILE --csv OUT [options]");
    o.add_options()("nmea", "the NMEA 0183 log to read", cxxopts::value<std::string>(), "FILE")(
        "csv", "output CSV ('-' = standard output)", cxxopts::value<std::string>(), "OUT")("origin",
        "local frame origin 'LAT,LON' (deg, WGS-84); default: the first position fix",
        cxxopts::value<std::string>(), "LAT,LON")(
        "json", "end standard output with one JSON line of the counts")("allow-missing-checksum",
        "accept sentences without *HH")("h,help", "print this help and exit");
    const auto parsed = harbour::cli::parse_or_help(o, argc, argv,
        "\nCSV columns: utc,sentence,lat_deg,lon_deg,x,y,sog_mps,cog_deg,heading_true_deg,"
        "rot_deg_s,fix_quality\n(x north, y east of the origin, m; headings true, deg; rate "
        "deg/s)\nExample:\n  harbour nav-decode --nmea boat.log --csv boat.csv --json\n"
        "Exit status: 0 decoded, 2 bad flag or file (one line on stderr), 1 I/O failure.\n");
    if (!parsed) {
        return harbour::common::exit_ok;
    }
    const auto& r = *parsed;
    if (r.count("nmea") == 0) {
        throw input_error("--nmea is required (the NMEA log to read; see --help)");
    }
    if (r.count("csv") == 0) {
        throw input_error("--csv is required (CSV file or -; see --help)");
    }
    std::optional<harbour::nav::datum> origin;
    if (r.count("origin") != 0) {
        const auto v = harbour::common::parse_number_list(
            harbour::cli::single_flag(r, "origin"), "--origin", {2}, "LAT,LON");
        origin = harbour::nav::datum{v[0], v[1], 0.0};
        try {
            harbour::nav::check_datum(*origin);
        } catch (const input_error& e) {
            throw input_error(std::string("--origin: ") + e.what());
        }
    }
    const std::string in_path = harbour::cli::single_flag(r, "nmea");
    std::ifstream in(in_path, std::ios::binary);
    if (!in) {
        throw input_error("--nmea: cannot open '" + in_path + "': " + std::strerror(errno));
    }
    const std::string out_path = harbour::cli::single_flag(r, "csv");
    auto out = harbour::cli::open_output(out_path, "csv");
    std::FILE* csv = out.get();
    // With the CSV on standard output, the counts go to standard error.
    std::ostream& report = out_path == "-" ? std::cerr : std::cout;

    nmea::reader reader(
        nmea::reader_options{.allow_missing_checksum = r.count("allow-missing-checksum") != 0});
    decoder_state state(origin);
    std::size_t rows = 0;
    std::fputs("utc,sentence,lat_deg,lon_deg,x,y,sog_mps,cog_deg,heading_true_deg,rot_deg_s,"
               "fix_quality\n",
        csv);
    const auto on = [&](const nmea::reader::result& res) {
        const auto* s = std::get_if<nmea::sentence>(&res.outcome);
        if (s == nullptr) {
            return;
        }
        const row w = state.make_row(*s);
        if (!w.carries()) {
            return;
        }
        std::string line;
        if (const auto t = nmea::time_of_day(*s)) {
            line += time_text(*t, state.date());
        }
        line += ',' + s->address() + ',' + exact(w.lat) + ',' + exact(w.lon) + ',' + exact(w.x)
            + ',' + exact(w.y) + ',' + exact(w.sog_mps) + ',' + exact(w.cog_deg) + ','
            + exact(w.heading_deg) + ',' + exact(w.rot_deg_s) + ','
            + (w.quality ? std::to_string(*w.quality) : std::string{}) + '\n';
        std::fputs(line.c_str(), csv);
        ++rows;
    };
    std::vector<char> buf(1 << 16);
    while (in) {
        in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
        if (in.bad()) {
            throw input_error(in_path + ":" + std::to_string(reader.line())
                + ": cannot read: " + std::strerror(errno));
        }
        reader.feed(std::string_view(buf.data(), static_cast<std::size_t>(in.gcount())), on);
    }
    reader.finish(on);
    harbour::cli::finish_output(csv, out_path);

    const auto& c = reader.counts();
    report << "harbour nav-decode: " << in_path << ": " << reader.line() - 1 << " lines; accepted "
           << c.accepted_total();
    const char* sep = " (";
    for (const auto& [type, n] : c.accepted) {
        report << sep << type << ' ' << n;
        sep = ", ";
    }
    report << (c.accepted.empty() ? "" : ")") << "; unsupported "
           << c.rejected_for(nmea::reject_reason::unsupported) << "; rejected " << c.errors();
    sep = " (";
    for (std::size_t i = 0; i < nmea::reject_reason_count; ++i) {
        const auto reason = static_cast<nmea::reject_reason>(i);
        if (nmea::is_error(reason) && c.rejected[i] != 0) {
            report << sep << nmea::to_string(reason) << ' ' << c.rejected[i];
            sep = ", ";
        }
    }
    report << (c.errors() == 0 ? "" : ")") << "; " << rows << " rows to " << out_path;
    if (const auto o = state.origin()) {
        report << " (origin " << exact(o->lat_deg) << ',' << exact(o->lon_deg) << ')';
    }
    if (state.too_far() != 0) {
        report << "; " << state.too_far() << " positions beyond the local frame's reach";
    }
    report << '\n';
    if (r.count("json") != 0) {
        nlohmann::ordered_json j;
        j["accepted"] = nlohmann::ordered_json::object();
        for (const auto& [type, n] : c.accepted) {
            j["accepted"][type] = n;
        }
        j["rejected"] = nlohmann::ordered_json::object();
        for (std::size_t i = 0; i < nmea::reject_reason_count; ++i) {
            if (c.rejected[i] != 0) {
                j["rejected"][std::string(nmea::to_string(static_cast<nmea::reject_reason>(i)))]
                    = c.rejected[i];
            }
        }
        report << j.dump() << '\n';
    }
    report.flush();
    return report ? harbour::common::exit_ok : harbour::common::exit_failure;
}

const harbour::cli::registrar reg("nav-decode",
    "decode an NMEA 0183 log (positions, speed, heading, rate) to CSV", run_nav_decode);

} // namespace
