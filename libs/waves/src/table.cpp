#include "component.hpp"
#include "harbour/common/error.hpp"
#include "harbour/waves/models.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <numbers>
#include <ostream>
#include <sstream>

namespace harbour::waves {

namespace {

constexpr double deg = std::numbers::pi / 180.0;

// Column order of the file we write; a file we read may order them differently.
constexpr std::array<const char*, 11> columns = {"beta_deg", "lambda_over_l", "x_amp",
    "x_phase_deg", "y_amp", "y_phase_deg", "n_amp", "n_phase_deg", "drift_x", "drift_y", "drift_n"};
enum column_index {
    c_beta,
    c_lambda,
    c_x_amp,
    c_x_phase,
    c_y_amp,
    c_y_phase,
    c_n_amp,
    c_n_phase,
    c_drift_x,
    c_drift_y,
    c_drift_n
};

std::string trim(std::string_view s)
{
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string_view::npos) {
        return {};
    }
    const auto e = s.find_last_not_of(" \t\r");
    return std::string(s.substr(b, e - b + 1));
}

std::vector<std::string> split_csv(const std::string& line)
{
    std::vector<std::string> out;
    std::size_t start = 0;
    while (true) {
        const auto comma = line.find(',', start);
        out.push_back(trim(std::string_view(line).substr(start, comma - start)));
        if (comma == std::string::npos) {
            break;
        }
        start = comma + 1;
    }
    return out;
}

double parse_number(
    const std::string& text, const std::string& source, int line, const char* column)
{
    double v = 0.0;
    const char* first = text.data();
    const char* last = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (text.empty() || ec != std::errc() || ptr != last) {
        throw common::config_error(source, line, column, "not a number: '" + text + "'");
    }
    if (!std::isfinite(v)) {
        throw common::config_error(source, line, column, "must be finite, got '" + text + "'");
    }
    return v;
}

// Index of the segment [v[i], v[i+1]] holding x (clamped to the ends) and the fraction in it.
std::pair<std::size_t, double> locate(const std::vector<double>& v, double x)
{
    if (v.size() == 1) {
        return {0, 0.0};
    }
    auto it = std::upper_bound(v.begin(), v.end(), x);
    std::size_t i = it == v.begin() ? 0 : static_cast<std::size_t>(it - v.begin()) - 1;
    i = std::min(i, v.size() - 2);
    return {i, (x - v[i]) / (v[i + 1] - v[i])};
}

table_entry blend(const table_entry& a, const table_entry& b, double f)
{
    table_entry r;
    r.x = a.x + f * (b.x - a.x);
    r.y = a.y + f * (b.y - a.y);
    r.n = a.n + f * (b.n - a.n);
    r.drift_x = a.drift_x + f * (b.drift_x - a.drift_x);
    r.drift_y = a.drift_y + f * (b.drift_y - a.drift_y);
    r.drift_n = a.drift_n + f * (b.drift_n - a.drift_n);
    return r;
}

bool same(double a, double b)
{
    return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a));
}

} // namespace

force_table force_table::parse(std::istream& in, const std::string& source)
{
    std::string line;
    int line_no = 0;
    std::array<int, columns.size()> where{}; // file column of each of ours
    bool have_header = false;
    struct row {
        double beta, lambda;
        table_entry e;
        int line;
    };
    std::vector<row> rows;
    std::size_t width = 0;
    while (std::getline(in, line)) {
        ++line_no;
        const std::string t = trim(line);
        if (t.empty() || t.front() == '#') {
            continue;
        }
        const auto cells = split_csv(t);
        if (!have_header) {
            where.fill(-1);
            for (std::size_t i = 0; i < cells.size(); ++i) {
                const auto it = std::find_if(
                    columns.begin(), columns.end(), [&](const char* c) { return cells[i] == c; });
                if (it == columns.end()) {
                    throw common::config_error(source, line_no, cells[i],
                        "unknown column (expected beta_deg, lambda_over_l, "
                        "x_amp, x_phase_deg, y_amp, y_phase_deg, n_amp, "
                        "n_phase_deg, drift_x, drift_y, drift_n)");
                }
                auto& slot = where[static_cast<std::size_t>(it - columns.begin())];
                if (slot >= 0) {
                    throw common::config_error(source, line_no, cells[i], "duplicate column");
                }
                slot = static_cast<int>(i);
            }
            for (std::size_t c = 0; c < columns.size(); ++c) {
                if (where[c] < 0) {
                    throw common::config_error(source, line_no, columns[c], "missing column");
                }
            }
            width = cells.size();
            have_header = true;
            continue;
        }
        if (cells.size() != width) {
            throw common::config_error(source, line_no, "",
                "expected " + std::to_string(width) + " values, got "
                    + std::to_string(cells.size()));
        }
        std::array<double, columns.size()> v{};
        for (std::size_t c = 0; c < columns.size(); ++c) {
            v[c] = parse_number(
                cells[static_cast<std::size_t>(where[c])], source, line_no, columns[c]);
        }
        if (v[c_beta] < 0.0 || v[c_beta] >= 360.0) {
            throw common::config_error(source, line_no, "beta_deg", "must be in [0, 360)");
        }
        if (v[c_lambda] <= 0.0) {
            throw common::config_error(source, line_no, "lambda_over_l", "must be > 0");
        }
        for (const auto c : {c_x_amp, c_y_amp, c_n_amp}) {
            if (v[c] < 0.0) {
                throw common::config_error(source, line_no, columns[c], "amplitude must be >= 0");
            }
        }
        row r{v[c_beta], v[c_lambda], {}, line_no};
        r.e.x = std::polar(v[c_x_amp], v[c_x_phase] * deg);
        r.e.y = std::polar(v[c_y_amp], v[c_y_phase] * deg);
        r.e.n = std::polar(v[c_n_amp], v[c_n_phase] * deg);
        r.e.drift_x = v[c_drift_x];
        r.e.drift_y = v[c_drift_y];
        r.e.drift_n = v[c_drift_n];
        rows.push_back(r);
    }
    if (in.bad()) {
        throw common::config_error(source, line_no, "", "read error");
    }
    if (!have_header) {
        throw common::config_error(source, line_no, "", "no header line (empty or truncated file)");
    }
    if (rows.empty()) {
        throw common::config_error(source, line_no, "", "no data rows");
    }

    force_table t;
    t.source_ = source;
    for (const auto& r : rows) {
        if (std::none_of(
                t.betas_.begin(), t.betas_.end(), [&](double b) { return same(b, r.beta); })) {
            t.betas_.push_back(r.beta);
        }
        if (std::none_of(t.lambdas_.begin(), t.lambdas_.end(),
                [&](double l) { return same(l, r.lambda); })) {
            t.lambdas_.push_back(r.lambda);
        }
    }
    std::sort(t.betas_.begin(), t.betas_.end());
    std::sort(t.lambdas_.begin(), t.lambdas_.end());
    if (t.betas_.size() < 2) {
        throw common::config_error(
            source, rows.front().line, "beta_deg", "need at least 2 distinct encounter angles");
    }
    const std::size_t nb = t.betas_.size();
    t.grid_.assign(nb * t.lambdas_.size(), table_entry{});
    std::vector<int> seen(t.grid_.size(), 0);
    auto index_of = [](const std::vector<double>& v, double x) {
        return static_cast<std::size_t>(
            std::find_if(v.begin(), v.end(), [&](double y) { return same(x, y); }) - v.begin());
    };
    for (const auto& r : rows) {
        const std::size_t k = index_of(t.lambdas_, r.lambda) * nb + index_of(t.betas_, r.beta);
        if (seen[k] != 0) {
            throw common::config_error(source, r.line, "beta_deg",
                "duplicate grid point (also on line " + std::to_string(seen[k]) + ")");
        }
        seen[k] = r.line;
        t.grid_[k] = r.e;
    }
    for (std::size_t k = 0; k < seen.size(); ++k) {
        if (seen[k] == 0) {
            std::ostringstream m;
            m << "grid is not rectangular: no row for beta_deg " << t.betas_[k % nb]
              << " with lambda_over_l " << t.lambdas_[k / nb];
            throw common::config_error(source, line_no, "", m.str());
        }
    }
    return t;
}

force_table force_table::load(const std::string& path)
{
    std::ifstream in(path);
    if (!in) {
        throw common::input_error("wave table '" + path + "': cannot open for reading");
    }
    return parse(in, path);
}

table_entry force_table::at(double beta_rad, double lambda_over_l) const
{
    if (!std::isfinite(beta_rad) || !std::isfinite(lambda_over_l)) {
        throw common::domain_error("wave table: non-finite encounter angle or λ/L");
    }
    const double lo = lambdas_.front(), hi = lambdas_.back();
    if (lambda_over_l < lo * (1 - 1e-9) || lambda_over_l > hi * (1 + 1e-9)) {
        std::ostringstream m;
        m << "wave table '" << source_ << "': lambda_over_l " << lambda_over_l
          << " is outside the table's range [" << lo << ", " << hi << "]";
        throw common::input_error(m.str());
    }
    double b = std::fmod(beta_rad / deg, 360.0);
    if (b < 0.0) {
        b += 360.0;
    }
    // Periodic in β: the segment past the last angle wraps to the first + 360°.
    const std::size_t nb = betas_.size();
    std::size_t ib0 = 0, ib1 = 0;
    double fb = 0.0;
    if (b < betas_.front() || b >= betas_.back()) {
        ib0 = nb - 1;
        ib1 = 0;
        const double span = betas_.front() + 360.0 - betas_.back();
        const double from = b >= betas_.back() ? b - betas_.back() : b + 360.0 - betas_.back();
        fb = from / span;
    } else {
        const auto [i, f] = locate(betas_, b);
        ib0 = i;
        ib1 = i + 1;
        fb = f;
    }
    const auto [il, fl] = locate(lambdas_, lambda_over_l);
    const std::size_t il1 = lambdas_.size() == 1 ? il : il + 1;
    const table_entry lower = blend(node(ib0, il), node(ib1, il), fb);
    const table_entry upper = blend(node(ib0, il1), node(ib1, il1), fb);
    return blend(lower, upper, fl);
}

force_table force_table::slice(double lambda_over_l) const
{
    force_table s;
    s.source_ = source_;
    s.betas_ = betas_;
    s.lambdas_ = {lambda_over_l};
    s.grid_.reserve(betas_.size());
    for (const double b : betas_) {
        s.grid_.push_back(at(b * deg, lambda_over_l));
    }
    return s;
}

void write_regular_table(std::ostream& out, const hull_box& h, double reflection,
    double drift_yaw_lever, const std::vector<double>& betas_deg,
    const std::vector<double>& lambdas_over_l)
{
    validate(h);
    out << "# harbour wave table: forces per unit wave amplitude of the regular model\n"
        << "# (closed-form Froude-Krylov on a box, reflection drift), docs/waves.md\n"
        << "# box L=" << h.length_m << " m, B=" << h.breadth_m << " m, T=" << h.draft_m
        << " m, rho=" << h.rho << " kg/m3, g=" << h.g << " m/s2, C_r=" << reflection
        << ", drift yaw lever=" << drift_yaw_lever << "\n"
        << "# F(t) = a * amp * cos(theta + phase), theta = phase of the elevation at midship\n"
        << "# units: x_amp,y_amp N/m; n_amp N*m/m; phases deg; drift_x,drift_y N/m^2; "
           "drift_n N*m/m^2\n";
    for (std::size_t c = 0; c < columns.size(); ++c) {
        out << (c ? "," : "") << columns[c];
    }
    out << '\n' << std::setprecision(12);
    auto amp_phase = [&](std::complex<double> z) {
        // Tiny values written as exact zeros so that round-off does not print a random phase.
        const double a = std::abs(z);
        if (a < 1e-9) {
            out << ",0,0";
        } else {
            out << ',' << a << ',' << std::arg(z) / deg;
        }
    };
    for (const double l : lambdas_over_l) {
        const double k = 2.0 * std::numbers::pi / (l * h.length_m);
        for (const double b : betas_deg) {
            const fk_unit u = froude_krylov_box_unit(h, k, b * deg);
            const force3 d = mean_drift(h, 1.0, reflection, b * deg, drift_yaw_lever);
            out << b << ',' << l;
            // X = x_sin sin θ = x_sin cos(θ − 90°): complex amplitude −i x_sin; N = n_cos cos θ.
            amp_phase({0.0, -u.x_sin});
            amp_phase({0.0, -u.y_sin});
            amp_phase({u.n_cos, 0.0});
            // + 0.0 turns −0 into 0 in the text.
            out << ',' << d.x_n + 0.0 << ',' << d.y_n + 0.0 << ',' << d.n_nm + 0.0 << '\n';
        }
    }
}

table_waves::table_waves(const wave_params& p, const hull_box& h)
    : table_waves(p, h, force_table::load(p.table_path))
{
}

table_waves::table_waves(const wave_params& p, const hull_box& h, force_table table)
    : p_(p)
    , hull_(h)
    , inertia_(inertia_of(h))
    , k_(0.0)
    , omega_(0.0)
    , lambda_over_l_(0.0)
{
    wave_params as_regular = p;
    as_regular.model = "regular"; // the table's path was already used to load it
    validate(as_regular);
    const double lambda = wavelength_of(p, h);
    lambda_over_l_ = lambda / h.length_m;
    table_ = table.slice(lambda_over_l_); // throws input_error when λ/L is outside the table
    k_ = 2.0 * std::numbers::pi / lambda;
    omega_ = std::sqrt(h.g * k_);
}

double table_waves::elevation(double x_m, double y_m, common::sim_time t) const
{
    return p_.amplitude_m
        * std::cos(k_ * (x_m * std::cos(p_.direction_rad) + y_m * std::sin(p_.direction_rad))
            - omega_ * t.seconds() + p_.phase_rad);
}

wave_response table_waves::evaluate(
    const ship_pose& pose, const ship_velocity& vel, common::sim_time t) const
{
    detail::check_motion(pose, vel);
    const auto e
        = detail::encounter_of(pose, vel, k_, omega_, p_.direction_rad, p_.phase_rad, t.seconds());
    const table_entry c = table_.at(e.beta_rad, lambda_over_l_);
    const std::complex<double> rot = std::polar(1.0, e.theta_rad);
    const double a = p_.amplitude_m;
    wave_response out;
    out.encounter_angle_rad = e.beta_rad;
    out.encounter_frequency_radps = std::abs(e.omega_e);
    out.first_order
        = force3{a * (c.x * rot).real(), a * (c.y * rot).real(), a * (c.n * rot).real()};
    out.mean = force3{a * a * c.drift_x, a * a * c.drift_y, a * a * c.drift_n};
    out.eta = detail::displacement_of(
        out.first_order, inertia_, e.omega_e, p_.min_encounter_ratio * omega_);
    return out;
}

} // namespace harbour::waves
