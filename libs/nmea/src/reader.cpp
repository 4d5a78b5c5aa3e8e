// The NMEA 0183 reader: line splitting, sentence checks and the decoders of every supported
// type. Nothing here throws on bad input: each check reports a rejection reason instead.

#include "harbour/nmea/reader.hpp"

#include <charconv>
#include <cmath>
#include <optional>
#include <vector>

namespace harbour::nmea {

std::string_view to_string(reject_reason r)
{
    switch (r) {
    case reject_reason::empty:
        return "empty";
    case reject_reason::no_start:
        return "no_start";
    case reject_reason::too_long:
        return "too_long";
    case reject_reason::spliced:
        return "spliced";
    case reject_reason::bad_character:
        return "bad_character";
    case reject_reason::no_checksum:
        return "no_checksum";
    case reject_reason::bad_checksum:
        return "bad_checksum";
    case reject_reason::bad_address:
        return "bad_address";
    case reject_reason::truncated:
        return "truncated";
    case reject_reason::bad_field:
        return "bad_field";
    case reject_reason::unsupported:
        return "unsupported";
    }
    return "unknown";
}

std::size_t reader_counts::accepted_total() const
{
    std::size_t n = 0;
    for (const auto& [type, count] : accepted) {
        n += count;
    }
    return n;
}

std::size_t reader_counts::errors() const
{
    std::size_t n = 0;
    for (std::size_t i = 0; i < reject_reason_count; ++i) {
        if (is_error(static_cast<reject_reason>(i))) {
            n += rejected[i];
        }
    }
    return n;
}

namespace {

bool is_digit(char c)
{
    return c >= '0' && c <= '9';
}
bool is_upper(char c)
{
    return c >= 'A' && c <= 'Z';
}

int hex_value(char c)
{
    if (is_digit(c)) {
        return c - '0';
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    return -1;
}

bool all_digits(std::string_view s)
{
    for (char c : s) {
        if (!is_digit(c)) {
            return false;
        }
    }
    return !s.empty();
}

// A decimal number as NMEA writes it: [+-]digits[.digits] (either side may be empty, not both).
// No exponent, no spaces, no "inf"/"nan". nullopt when the syntax is wrong.
std::optional<double> decimal(std::string_view s)
{
    bool negative = false;
    if (!s.empty() && (s.front() == '+' || s.front() == '-')) {
        negative = s.front() == '-';
        s.remove_prefix(1);
    }
    std::size_t digits = 0;
    bool dot = false;
    for (char c : s) {
        if (is_digit(c)) {
            ++digits;
        } else if (c == '.' && !dot) {
            dot = true;
        } else {
            return std::nullopt;
        }
    }
    if (digits == 0) {
        return std::nullopt;
    }
    double v = 0.0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || end != s.data() + s.size() || !std::isfinite(v)) {
        return std::nullopt;
    }
    return negative ? -v : v;
}

bool is_leap(int y)
{
    return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
}

int days_in_month(int y, int m)
{
    static constexpr int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    return m == 2 && is_leap(y) ? 29 : days[m - 1];
}

bool valid_date(int y, int m, int d)
{
    return m >= 1 && m <= 12 && d >= 1 && d <= days_in_month(y, m);
}

int two_digits(std::string_view s)
{
    return (s[0] - '0') * 10 + (s[1] - '0');
}

// The fields after the address, with typed readers. A reader that finds a field wrong records
// the first bad field's index and returns nullopt; the decoder then rejects the sentence.
class fields {
public:
    explicit fields(std::string_view body)
    {
        std::size_t start = 0;
        while (true) {
            const auto comma = body.find(',', start);
            if (comma == std::string_view::npos) {
                f_.push_back(body.substr(start));
                break;
            }
            f_.push_back(body.substr(start, comma - start));
            start = comma + 1;
        }
    }

    std::size_t size() const { return f_.size(); }
    std::string_view operator[](std::size_t i) const { return i < f_.size() ? f_[i] : ""; }
    std::size_t bad() const { return bad_; }
    bool failed() const { return bad_ != 0; }

    void fail(std::size_t i)
    {
        if (bad_ == 0) {
            bad_ = i + 1;
        }
    }

    std::optional<double> number(std::size_t i, double lo, double hi)
    {
        const auto s = (*this)[i];
        if (s.empty()) {
            return std::nullopt;
        }
        const auto v = decimal(s);
        if (!v || *v < lo || *v > hi) {
            fail(i);
            return std::nullopt;
        }
        return v;
    }

    std::optional<int> integer(std::size_t i, int lo, int hi)
    {
        auto s = (*this)[i];
        if (s.empty()) {
            return std::nullopt;
        }
        bool negative = false;
        if (s.front() == '+' || s.front() == '-') {
            negative = s.front() == '-';
            s.remove_prefix(1);
        }
        // Ten digits would overflow nothing we accept; longer is wrong anyway.
        if (!all_digits(s) || s.size() > 9) {
            fail(i);
            return std::nullopt;
        }
        int v = 0;
        for (char c : s) {
            v = v * 10 + (c - '0');
        }
        v = negative ? -v : v;
        if (v < lo || v > hi) {
            fail(i);
            return std::nullopt;
        }
        return v;
    }

    // One character out of `allowed`, or nullopt when empty.
    std::optional<char> one_of(std::size_t i, std::string_view allowed)
    {
        const auto s = (*this)[i];
        if (s.empty()) {
            return std::nullopt;
        }
        if (s.size() != 1 || allowed.find(s[0]) == std::string_view::npos) {
            fail(i);
            return std::nullopt;
        }
        return s[0];
    }

    // A unit or reference letter that must be `letter` when given.
    void letter(std::size_t i, char letter)
    {
        const auto s = (*this)[i];
        if (!s.empty() && (s.size() != 1 || s[0] != letter)) {
            fail(i);
        }
    }

    // hhmmss[.s...]: hh < 24, mm < 60, ss < 61 (a leap second).
    std::optional<utc_time> time(std::size_t i)
    {
        const auto s = (*this)[i];
        if (s.empty()) {
            return std::nullopt;
        }
        if (s.size() < 6 || !all_digits(s.substr(0, 6))
            || (s.size() > 6 && (s[6] != '.' || s.size() == 7 || !all_digits(s.substr(7))))) {
            fail(i);
            return std::nullopt;
        }
        utc_time t;
        t.hour = two_digits(s.substr(0, 2));
        t.minute = two_digits(s.substr(2, 2));
        t.second = decimal(s.substr(4)).value_or(99.0);
        if (t.hour > 23 || t.minute > 59 || !(t.second < 61.0)) {
            fail(i);
            return std::nullopt;
        }
        return t;
    }

    // ddmmyy; yy < 80 is 20yy, else 19yy.
    std::optional<utc_date> date_ddmmyy(std::size_t i)
    {
        const auto s = (*this)[i];
        if (s.empty()) {
            return std::nullopt;
        }
        if (s.size() != 6 || !all_digits(s)) {
            fail(i);
            return std::nullopt;
        }
        utc_date d;
        d.day = two_digits(s.substr(0, 2));
        d.month = two_digits(s.substr(2, 2));
        const int yy = two_digits(s.substr(4, 2));
        d.year = yy < 80 ? 2000 + yy : 1900 + yy;
        if (!valid_date(d.year, d.month, d.day)) {
            fail(i);
            return std::nullopt;
        }
        return d;
    }

    // [d]ddmm.mmmm at i with its hemisphere at i + 1 (`positive` or `negative`), at most
    // `max_deg` degrees: degrees + minutes / 60, signed by the hemisphere.
    std::optional<double> coordinate(std::size_t i, int max_deg, char positive, char negative)
    {
        const auto s = (*this)[i];
        const auto h = (*this)[i + 1];
        if (s.empty() && h.empty()) {
            return std::nullopt;
        }
        if (s.empty() || h.size() != 1 || (h[0] != positive && h[0] != negative)) {
            fail(s.empty() ? i : i + 1);
            return std::nullopt;
        }
        const auto dot = s.find('.');
        const auto whole = s.substr(0, dot);
        const std::size_t max_whole = max_deg >= 100 ? 5 : 4;
        if (whole.size() < 3 || whole.size() > max_whole || !all_digits(whole)) {
            fail(i);
            return std::nullopt;
        }
        int deg = 0;
        for (char c : whole.substr(0, whole.size() - 2)) {
            deg = deg * 10 + (c - '0');
        }
        const auto minutes = decimal(s.substr(whole.size() - 2));
        if (!minutes || *minutes >= 60.0 || deg > max_deg || (deg == max_deg && *minutes > 0.0)) {
            fail(i);
            return std::nullopt;
        }
        const double v = deg + *minutes / 60.0;
        return h[0] == negative ? -v : v;
    }

    // A magnitude in [0, 180] at i with 'E' (positive) or 'W' at i + 1.
    std::optional<double> east_west(std::size_t i)
    {
        const auto s = (*this)[i];
        const auto h = (*this)[i + 1];
        if (s.empty() && h.empty()) {
            return std::nullopt;
        }
        if (s.empty() || h.size() != 1 || (h[0] != 'E' && h[0] != 'W')) {
            fail(s.empty() ? i : i + 1);
            return std::nullopt;
        }
        const auto v = number(i, 0.0, 180.0);
        if (!v) {
            return std::nullopt;
        }
        return h[0] == 'W' ? -*v : *v;
    }

    std::optional<double> angle(std::size_t i) { return number(i, 0.0, 360.0); }
    std::optional<double> speed(std::size_t i) { return number(i, 0.0, 1e6); }

private:
    std::vector<std::string_view> f_;
    std::size_t bad_ = 0;
};

constexpr std::string_view faa_modes = "ADEFMNPRS";
constexpr std::string_view nav_statuses = "SCUV";
// Heights: the deepest sea floor to far above any boat; outside is a corrupted field.
constexpr double min_height_m = -20000.0;
constexpr double max_height_m = 1.0e6;

rmc decode_rmc(fields& f)
{
    rmc s;
    s.time = f.time(0);
    s.status = f.one_of(1, "AV");
    s.lat_deg = f.coordinate(2, 90, 'N', 'S');
    s.lon_deg = f.coordinate(4, 180, 'E', 'W');
    s.sog_kn = f.speed(6);
    s.cog_true_deg = f.angle(7);
    s.date = f.date_ddmmyy(8);
    // Some talkers (the Saab R4) leave out the variation's E/W field when the variation is
    // empty, so the mode indicator comes one field early: 11 fields, the last a mode letter.
    if (f.size() == 11 && f[9].empty() && f[10].size() == 1 && f[10][0] != 'E' && f[10][0] != 'W') {
        s.mode = f.one_of(10, faa_modes);
        return s;
    }
    s.magnetic_variation_deg = f.east_west(9);
    s.mode = f.one_of(11, faa_modes);
    s.nav_status = f.one_of(12, nav_statuses);
    return s;
}

gga decode_gga(fields& f)
{
    gga s;
    s.time = f.time(0);
    s.lat_deg = f.coordinate(1, 90, 'N', 'S');
    s.lon_deg = f.coordinate(3, 180, 'E', 'W');
    s.quality = f.integer(5, 0, 8);
    s.satellites = f.integer(6, 0, 99);
    s.hdop = f.number(7, 0.0, 100.0);
    s.altitude_m = f.number(8, min_height_m, max_height_m);
    f.letter(9, 'M');
    s.geoid_separation_m = f.number(10, -1000.0, 1000.0);
    f.letter(11, 'M');
    s.dgps_age_s = f.number(12, 0.0, 1e6);
    if (!f[13].empty()) {
        s.dgps_station = std::string(f[13]);
    }
    return s;
}

gns decode_gns(fields& f)
{
    gns s;
    s.time = f.time(0);
    s.lat_deg = f.coordinate(1, 90, 'N', 'S');
    s.lon_deg = f.coordinate(3, 180, 'E', 'W');
    if (const auto m = f[5]; !m.empty()) {
        bool ok = m.size() <= 8;
        for (char c : m) {
            ok = ok && faa_modes.find(c) != std::string_view::npos;
        }
        if (ok) {
            s.mode = std::string(m);
        } else {
            f.fail(5);
        }
    }
    s.satellites = f.integer(6, 0, 99);
    s.hdop = f.number(7, 0.0, 100.0);
    s.altitude_m = f.number(8, min_height_m, max_height_m);
    s.geoid_separation_m = f.number(9, -1000.0, 1000.0);
    s.dgps_age_s = f.number(10, 0.0, 1e6);
    if (!f[11].empty()) {
        s.dgps_station = std::string(f[11]);
    }
    s.nav_status = f.one_of(12, nav_statuses);
    return s;
}

gll decode_gll(fields& f)
{
    gll s;
    s.lat_deg = f.coordinate(0, 90, 'N', 'S');
    s.lon_deg = f.coordinate(2, 180, 'E', 'W');
    s.time = f.time(4);
    s.status = f.one_of(5, "AV");
    s.mode = f.one_of(6, faa_modes);
    return s;
}

vtg decode_vtg(fields& f)
{
    vtg s;
    s.cog_true_deg = f.angle(0);
    f.letter(1, 'T');
    s.cog_magnetic_deg = f.angle(2);
    f.letter(3, 'M');
    s.sog_kn = f.speed(4);
    f.letter(5, 'N');
    s.sog_kmh = f.speed(6);
    f.letter(7, 'K');
    s.mode = f.one_of(8, faa_modes);
    return s;
}

zda decode_zda(fields& f)
{
    zda s;
    s.time = f.time(0);
    const auto day = f.integer(1, 1, 31);
    const auto month = f.integer(2, 1, 12);
    const auto year = f.integer(3, 1, 9999);
    if (day && month && year) {
        if (!f[3].empty() && f[3].size() != 4) {
            f.fail(3);
        } else if (!valid_date(*year, *month, *day)) {
            f.fail(1);
        } else {
            s.date = utc_date{*year, *month, *day};
        }
    } else if (day || month || year) {
        // A date with some of its parts: not a date.
        f.fail(!day ? 1 : !month ? 2 : 3);
    }
    s.zone_hours = f.integer(4, -13, 13);
    s.zone_minutes = f.integer(5, 0, 59);
    return s;
}

hdt decode_hdt(fields& f)
{
    hdt s;
    s.heading_true_deg = f.angle(0);
    f.letter(1, 'T');
    return s;
}

hdg decode_hdg(fields& f)
{
    hdg s;
    s.heading_sensor_deg = f.angle(0);
    s.deviation_deg = f.east_west(1);
    s.variation_deg = f.east_west(3);
    return s;
}

hdm decode_hdm(fields& f)
{
    hdm s;
    s.heading_magnetic_deg = f.angle(0);
    f.letter(1, 'M');
    return s;
}

ths decode_ths(fields& f)
{
    ths s;
    s.heading_true_deg = f.angle(0);
    s.mode = f.one_of(1, "AEMSV");
    return s;
}

rot decode_rot(fields& f)
{
    rot s;
    // The field is at most 6 characters wide ("-999.9"): a larger magnitude is corrupted.
    s.rate_deg_min = f.number(0, -9999.0, 9999.0);
    s.status = f.one_of(1, "AV");
    return s;
}

pashr decode_pashr(fields& f)
{
    pashr s;
    s.time = f.time(0);
    s.heading_deg = f.angle(1);
    s.heading_true = f.one_of(2, "T").has_value();
    s.roll_deg = f.number(3, -180.0, 180.0);
    s.pitch_deg = f.number(4, -90.0, 90.0);
    s.heave_m = f.number(5, -100.0, 100.0);
    s.roll_accuracy_deg = f.number(6, 0.0, 360.0);
    s.pitch_accuracy_deg = f.number(7, 0.0, 360.0);
    s.heading_accuracy_deg = f.number(8, 0.0, 360.0);
    s.gps_quality = f.integer(9, 0, 8);
    s.ins_status = f.integer(10, 0, 9);
    return s;
}

struct decoder {
    std::string_view type;
    std::size_t min_fields;
    sentence_data (*decode)(fields&);
};

template <typename T, T (*F)(fields&)> sentence_data wrap(fields& f)
{
    return F(f);
}

// Minimum field counts: every field up to the last one the standard makes mandatory; trailing
// fields later NMEA versions added (mode, navigation status) are optional.
constexpr decoder decoders[] = {
    {"RMC", 11, wrap<rmc, decode_rmc>},
    {"GGA", 12, wrap<gga, decode_gga>},
    {"GNS", 10, wrap<gns, decode_gns>},
    {"GLL", 4, wrap<gll, decode_gll>},
    {"VTG", 8, wrap<vtg, decode_vtg>},
    {"ZDA", 4, wrap<zda, decode_zda>},
    {"HDT", 2, wrap<hdt, decode_hdt>},
    {"HDG", 5, wrap<hdg, decode_hdg>},
    {"HDM", 2, wrap<hdm, decode_hdm>},
    {"THS", 2, wrap<ths, decode_ths>},
    {"ROT", 2, wrap<rot, decode_rot>},
    {"PASHR", 6, wrap<pashr, decode_pashr>},
};

rejection reject(reject_reason r, std::string_view address = {}, std::size_t field = 0)
{
    return rejection{r, std::string(address), field};
}

} // namespace

parse_result parse_sentence(std::string_view text, const reader_options& options)
{
    if (text.empty()) {
        return reject(reject_reason::empty);
    }
    const char start = text.front();
    if (start != '$' && start != '!') {
        return reject(reject_reason::no_start);
    }
    if (text.size() > options.max_length) {
        return reject(reject_reason::too_long);
    }
    for (char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u > 0x7e) {
            return reject(reject_reason::bad_character);
        }
    }
    for (char c : text.substr(1)) {
        if (c == '$' || c == '!') {
            return reject(reject_reason::spliced);
        }
    }
    // The checksum: the XOR of every character between the start and '*', as two hex digits.
    std::string_view body = text.substr(1);
    const auto star = body.find('*');
    if (star == std::string_view::npos) {
        if (!options.allow_missing_checksum) {
            return reject(reject_reason::no_checksum);
        }
    } else {
        const auto sum = body.substr(star + 1);
        if (sum.size() != 2 || hex_value(sum[0]) < 0 || hex_value(sum[1]) < 0) {
            return reject(reject_reason::bad_checksum);
        }
        body = body.substr(0, star);
        unsigned x = 0;
        for (char c : body) {
            x ^= static_cast<unsigned char>(c);
        }
        if (x != static_cast<unsigned>(hex_value(sum[0]) * 16 + hex_value(sum[1]))) {
            return reject(reject_reason::bad_checksum);
        }
    }

    const auto comma = body.find(',');
    const auto address = body.substr(0, comma);
    const auto rest = comma == std::string_view::npos ? std::string_view{} : body.substr(comma + 1);
    bool address_ok = !address.empty() && address.size() <= 16;
    for (char c : address) {
        address_ok = address_ok && (is_upper(c) || is_digit(c));
    }
    const bool proprietary = address_ok && start == '$' && address.front() == 'P';
    if (!address_ok || (!proprietary && (address.size() != 5 || !is_upper(address[2])))) {
        return reject(reject_reason::bad_address, address_ok ? address : std::string_view{});
    }
    // '!' sentences encapsulate binary payloads (AIS); none is decoded.
    if (start == '!') {
        return reject(reject_reason::unsupported, address);
    }
    const auto type = proprietary ? address : address.substr(2);
    for (const auto& d : decoders) {
        if (d.type != type) {
            continue;
        }
        fields f(rest);
        // Other proprietary $PASHR messages (Ashtech's "POS", "SAT", ...) start with a word.
        if (proprietary && !f[0].empty() && is_upper(f[0][0])) {
            return reject(reject_reason::unsupported, address);
        }
        if (comma == std::string_view::npos || f.size() < d.min_fields) {
            return reject(reject_reason::truncated, address);
        }
        auto data = d.decode(f);
        if (f.failed()) {
            return reject(reject_reason::bad_field, address, f.bad());
        }
        return sentence{std::string(proprietary ? std::string_view{} : address.substr(0, 2)),
            std::string(type), std::move(data)};
    }
    return reject(reject_reason::unsupported, address);
}

std::optional<utc_time> time_of_day(const sentence& s)
{
    return std::visit(
        [](const auto& d) -> std::optional<utc_time> {
            if constexpr (requires { d.time; }) {
                return d.time;
            } else {
                return std::nullopt;
            }
        },
        s.data);
}

std::optional<utc_date> date_of(const sentence& s)
{
    return std::visit(
        [](const auto& d) -> std::optional<utc_date> {
            if constexpr (requires { d.date; }) {
                return d.date;
            } else {
                return std::nullopt;
            }
        },
        s.data);
}

reader::reader(reader_options options)
    : options_(options)
{
    segment_.reserve(options_.max_length + 1);
}

void reader::emit(const parse_result& outcome, const handler& on)
{
    if (const auto* s = std::get_if<sentence>(&outcome)) {
        ++counts_.accepted[s->type];
    } else {
        ++counts_.rejected[static_cast<std::size_t>(std::get<rejection>(outcome).reason)];
    }
    if (on) {
        on(result{line_, segment_, outcome});
    }
}

void reader::end_segment(bool interrupted, const handler& on)
{
    if (segment_.empty() && !overflow_) {
        if (!interrupted && !line_has_segment_) {
            emit(reject(reject_reason::empty), on);
        }
        return;
    }
    const char first = segment_.front();
    const bool started = first == '$' || first == '!';
    if (!started) {
        emit(reject(reject_reason::no_start), on);
    } else if (overflow_) {
        emit(reject(reject_reason::too_long), on);
    } else if (interrupted) {
        emit(reject(reject_reason::spliced), on);
    } else {
        emit(parse_sentence(segment_, options_), on);
    }
    segment_.clear();
    overflow_ = false;
    line_has_segment_ = true;
}

void reader::feed(std::string_view bytes, const handler& on)
{
    for (char c : bytes) {
        if (after_cr_) {
            after_cr_ = false;
            if (c == '\n') {
                continue;
            }
        }
        if (c == '\r' || c == '\n') {
            end_segment(false, on);
            line_has_segment_ = false;
            after_cr_ = c == '\r';
            ++line_;
            continue;
        }
        if (c == '$' || c == '!') {
            if (!segment_.empty() || overflow_) {
                end_segment(true, on);
            }
        }
        if (segment_.size() <= options_.max_length) {
            segment_.push_back(c);
        } else {
            overflow_ = true;
        }
    }
}

void reader::finish(const handler& on)
{
    if (!segment_.empty() || overflow_) {
        end_segment(false, on);
    }
    line_has_segment_ = false;
    after_cr_ = false;
}

} // namespace harbour::nmea
