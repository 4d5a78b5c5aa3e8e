// harbour-nav's DDS edge. Source threads hand every line and gpsd report over under the node's
// lock (node::guarded), where they go through the NMEA reader, the sentence mapper and into the
// estimator; the loop thread's timer publishes the estimate every 1/rate s and watches the
// sources for silence; RunControl and RunEvent are taken on the loop thread.

#include "harbour/nav_node/nav_node.hpp"

#include "harbour/common/error.hpp"
#include "harbour/nav/estimator.hpp"
#include "harbour/nav/sentence_mapper.hpp"
#include "harbour/nav_io/gpsd_client.hpp"
#include "harbour/nav_io/source.hpp"
#include "harbour/nmea/reader.hpp"
#include "harbour/node/convert.hpp"
#include "harbour/node/presence.hpp"
#include "harbour/node/state_view.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <set>
#include <string_view>
#include <variant>

namespace harbour::nav_node {

namespace {
namespace ep = protocol::endpoint;
using steady = std::chrono::steady_clock;

double seconds_between(steady::time_point a, steady::time_point b)
{
    return std::chrono::duration<double>(b - a).count();
}

std::int64_t unix_ns(nav::wall_time t)
{
    return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

bool is_file(const nav_io::source_url& u)
{
    return std::holds_alternative<nav_io::file_url>(u);
}

// A heading from the NMEA reader newer than this (s) makes gpsd's ATT heading redundant: gpsd
// makes ATT from the same HDT sentence it passes through.
constexpr double att_fallback_after_s = 1.0;
} // namespace

void check(const nav_options& o)
{
    if (o.nmea.empty() && !o.gpsd) {
        throw common::input_error("no source: give --nmea URL and/or --gpsd HOST:PORT");
    }
    if (!(o.rate_hz > 0.0 && o.rate_hz <= 100.0)) {
        throw common::input_error("--rate: must be in (0, 100] Hz");
    }
    if (!(o.stale_after_s > 0.0 && o.stale_after_s <= 3600.0)) {
        throw common::input_error("--stale-after: must be in (0, 3600] s");
    }
    if (o.vessel.empty() || o.vessel.size() > 31) {
        throw common::input_error("--vessel: must be 1..31 characters");
    }
    if (o.name.empty() || o.name.size() > 31) {
        throw common::input_error("--name: must be 1..31 characters");
    }
    nav::check_datum(o.origin);
    if (!std::isfinite(o.antenna.x_m) || !std::isfinite(o.antenna.y_m)) {
        throw common::input_error("ship file: antenna lever arm is not finite");
    }
}

struct nav_node::impl {
    // One input and how it is doing: an outage is the source saying it is lost, or no data from
    // it for longer than silent_after_s while it says it is up; it ends with the next data.
    struct input {
        std::string name;
        bool file = false;
        bool out = false;
        bool ended = false;
        bool seen = false; // any data yet
        steady::time_point out_since{};
        steady::time_point last_data{};
    };

    nav_options opt;
    dds::node n;
    dds::topic<harbour_msg_RunControl> t_control;
    dds::topic<harbour_msg_RunEvent> t_event;
    dds::topic<harbour_msg_ShipState> t_state;
    dds::reader<harbour_msg_RunControl> r_control;
    dds::reader<harbour_msg_RunEvent> r_event;
    dds::writer<harbour_msg_ShipState> w_state;
    dds::read_condition c_control, c_event;
    node::presence_link presence;
    node::state_view view; // the watchers' copy of ShipState

    nmea::reader reader;
    nav::sentence_mapper mapper{nav::time_source::receive};
    nav::estimator est;
    std::vector<nav::measurement> scratch;
    nav_counters counts;
    bool replay = false; // a file: source is among the inputs
    double silent_after_s;

    std::vector<input> inputs;
    std::vector<std::unique_ptr<nav_io::source>> sources; // inputs[i] ↔ sources[i]
    std::optional<nav::wall_time> last_nmea_heading;

    // Publication and runs.
    steady::time_point started{};
    steady::time_point next_pub{};
    steady::duration period;
    bool ever_valid = false;
    std::uint32_t run_id = 0;
    steady::time_point run_start{};
    double run_warp = 1.0;
    std::int64_t step = 0;
    std::set<std::uint32_t> finished;

    static nav::estimator_settings settings_of(const nav_options& o)
    {
        nav::estimator_settings s;
        s.antenna = o.antenna;
        s.position_max_age_s = o.stale_after_s;
        s.heading_max_age_s = o.stale_after_s;
        s.velocity_max_age_s = o.stale_after_s;
        s.yaw_rate_max_age_s = o.stale_after_s;
        return s;
    }

    explicit impl(nav_options o)
        : opt(std::move(o))
        , n(opt.domain, opt.dds_config)
        , t_control(n.pp())
        , t_event(n.pp())
        , t_state(n.pp())
        , r_control(n.pp(), t_control, dds::qos::latched())
        , r_event(n.pp(), t_event, dds::qos::events())
        , w_state(n.pp(), t_state, dds::qos::state_stream_nonblocking())
        , c_control(r_control)
        , c_event(r_event)
        , presence(n, opt.name, protocol::role_bit(protocol::role::nav), opt.vessel)
        , view(n)
        , est(nav::local_frame(opt.origin), settings_of(opt))
        // A 1 Hz receiver's bursts are up to a second apart; a second more than the staleness
        // tells a dead source from that.
        , silent_after_s(opt.stale_after_s + 1.0)
        , period(std::chrono::duration_cast<steady::duration>(
              std::chrono::duration<double>(1.0 / opt.rate_hz)))
    {
        presence.add(ep::state_writer, w_state);
        presence.add(ep::event_reader, r_event);
        presence.add(ep::control_reader, r_control);
        n.on_trigger(c_control, [this] { take_controls(); });
        n.on_trigger(c_event, [this] { take_events(); });
        n.on_timer([this](steady::time_point now) { tick(now); }, [this] { return next_pub; });
        make_sources();
    }

    ~impl()
    {
        stop_sources();
        n.close();
    }

    void make_sources()
    {
        for (const auto& url : opt.nmea) {
            const std::size_t i = inputs.size();
            input in;
            in.name = nav_io::to_string(url);
            in.file = is_file(url);
            replay |= in.file;
            inputs.push_back(in);
            nav_io::source_options so;
            so.seconds_of_day = [](std::string_view line) -> std::optional<double> {
                const auto r = nmea::parse_sentence(line);
                if (const auto* s = std::get_if<nmea::sentence>(&r)) {
                    if (const auto t = nmea::time_of_day(*s)) {
                        return t->seconds_of_day();
                    }
                }
                return std::nullopt;
            };
            sources.push_back(nav_io::make_source(
                url,
                [this, i](std::string_view line, nav::wall_time at) {
                    n.guarded([&] { on_line(i, line, at); });
                },
                [this, i](
                    const nav_io::source_status& st) { n.guarded([&] { on_status(i, st); }); },
                so));
        }
        if (opt.gpsd) {
            const std::size_t i = inputs.size();
            input in;
            in.name = "gpsd " + opt.gpsd->host + ":" + std::to_string(opt.gpsd->port);
            inputs.push_back(in);
            nav_io::gpsd_callbacks cb;
            cb.on_tpv = [this, i](const nav_io::gpsd_tpv& t) { n.guarded([&] { on_tpv(i, t); }); };
            cb.on_heading = [this, i](const nav::heading& h) { n.guarded([&] { on_att(i, h); }); };
            // gpsd passes sentences through whether or not it has a fix: only its TPV fixes
            // and ATT headings tell that it is up.
            cb.on_nmea = [this, i](std::string_view line, nav::wall_time at) {
                n.guarded([&] { on_line(i, line, at, false); });
            };
            cb.on_status = [this, i](const nav_io::source_status& st) {
                n.guarded([&] { on_status(i, st); });
            };
            sources.push_back(std::make_unique<nav_io::gpsd_client>(*opt.gpsd, std::move(cb)));
        }
    }

    // Not under the node's lock: a source's callback may be waiting for it.
    void stop_sources()
    {
        for (auto& s : sources) {
            s->stop();
        }
    }

    // --- inputs (under the lock, on a source's thread) ---

    void data_from(std::size_t i)
    {
        auto& in = inputs[i];
        const auto now = steady::now();
        if (in.out) {
            in.out = false;
            spdlog::info("{}: back after {:.1f} s", in.name, seconds_between(in.out_since, now));
        }
        if (!in.seen) {
            in.seen = true;
            spdlog::info("{}: first data", in.name);
        }
        in.last_data = now;
    }

    // `line`: the one warning of the outage ("NAME: lost: REASON").
    void go_out(std::size_t i, const std::string& line)
    {
        auto& in = inputs[i];
        if (in.out) {
            spdlog::debug("{}", line);
            return;
        }
        in.out = true;
        in.out_since = steady::now();
        ++counts.outages;
        spdlog::warn("{}", line);
    }

    void add(const nav::measurement& m)
    {
        const auto before = est.counters().accepted;
        est.add(m);
        if (est.counters().accepted == before) {
            ++counts.estimator_rejected;
        } else {
            ++counts.measurements;
        }
    }

    void on_line(std::size_t i, std::string_view line, nav::wall_time at, bool is_data = true)
    {
        if (is_data) {
            data_from(i);
        }
        std::string text(line);
        text.push_back('\n');
        reader.feed(text, [&](const nmea::reader::result& r) {
            const auto* s = std::get_if<nmea::sentence>(&r.outcome);
            if (s == nullptr) {
                return;
            }
            scratch.clear();
            mapper.map(*s, at, scratch);
            for (const auto& m : scratch) {
                const bool position_or_velocity = std::holds_alternative<nav::position_fix>(m)
                    || std::holds_alternative<nav::ground_velocity>(m);
                // With gpsd, its TPV is the position and velocity; the same fix again from
                // NMEA (pass-through or a second feed) would count twice.
                if (opt.gpsd && position_or_velocity) {
                    ++counts.duplicates_skipped;
                    continue;
                }
                if (const auto* h = std::get_if<nav::heading>(&m)) {
                    last_nmea_heading = h->at;
                }
                add(m);
            }
        });
    }

    void on_tpv(std::size_t i, const nav_io::gpsd_tpv& t)
    {
        ++counts.gpsd_tpv;
        if (t.position) {
            data_from(i);
        }
        scratch.clear();
        nav_io::append_measurements(t, scratch);
        for (const auto& m : scratch) {
            add(m);
        }
    }

    void on_att(std::size_t i, const nav::heading& h)
    {
        data_from(i);
        if (last_nmea_heading
            && std::chrono::duration<double>(h.at - *last_nmea_heading).count()
                < att_fallback_after_s) {
            return;
        }
        ++counts.gpsd_att_headings;
        add(h);
    }

    void on_status(std::size_t i, const nav_io::source_status& st)
    {
        using nav_io::source_event;
        auto& in = inputs[i];
        switch (st.event) {
        case source_event::connected:
            spdlog::info("{}", st.message);
            break;
        case source_event::reconnected:
        case source_event::fresh:
            spdlog::debug("{}", st.message); // "back" comes with the first data
            break;
        case source_event::lost:
            go_out(i, st.message);
            break;
        case source_event::stale:
            go_out(i, fmt::format("{}: lost: {}", in.name, st.message));
            break;
        case source_event::end_of_source:
            in.ended = true;
            spdlog::info("{}", st.message);
            break;
        }
    }

    // --- runs (loop thread) ---

    void end_run(const std::string& why)
    {
        spdlog::info("{} run {}: {} after {} states; back to run 0", opt.vessel, run_id, why, step);
        run_id = 0;
        step = 0;
    }

    void take_controls()
    {
        r_control.take_each([&](const harbour_msg_RunControl& m, const dds_sample_info_t&) {
            const auto c = node::to_domain(m);
            if (c.vessel != opt.vessel) {
                return;
            }
            if (c.action == protocol::run_action::start) {
                if (c.run_id == 0 || c.run_id == run_id || finished.count(c.run_id) != 0) {
                    return; // a repeat, or a late joiner's copy of a run that is over
                }
                if (!(std::isfinite(c.warp) && c.warp > 0.0)) {
                    spdlog::warn("{} run {}: START ignored: warp {} is not positive", opt.vessel,
                        c.run_id, c.warp);
                    return;
                }
                if (run_id != 0) {
                    end_run(fmt::format("superseded by run {}", c.run_id));
                }
                if (c.mode != protocol::step_mode::realtime) {
                    spdlog::warn("{} run {}: a lockstep START: a boat cannot wait for its "
                                 "commander, states go out on the wall clock",
                        opt.vessel, c.run_id);
                }
                run_id = c.run_id;
                run_start = steady::now();
                run_warp = c.warp;
                step = 0;
                ++counts.runs;
                spdlog::info("{} run {}: started (warp {})", opt.vessel, run_id, run_warp);
            } else if (run_id != 0 && (c.run_id == 0 || c.run_id == run_id)) {
                finished.insert(run_id);
                end_run(c.action == protocol::run_action::stop ? "STOP" : "RESET");
            }
        });
    }

    void take_events()
    {
        r_event.take_each([&](const harbour_msg_RunEvent& m, const dds_sample_info_t&) {
            const auto e = node::to_domain(m);
            if (e.vessel != opt.vessel || !protocol::is_terminal(e.kind)) {
                return;
            }
            finished.insert(e.run_id);
            if (e.run_id == run_id && run_id != 0) {
                end_run(fmt::format("{} from '{}'", protocol::name_of(e.kind), e.origin));
            }
        });
    }

    // --- publication (loop thread) ---

    void tick(steady::time_point now)
    {
        if (now < next_pub) {
            return;
        }
        next_pub += period;
        if (next_pub <= now) {
            next_pub = now + period; // a stall: carry on from now rather than burst
        }
        for (std::size_t i = 0; i < inputs.size(); ++i) {
            auto& in = inputs[i];
            if (!in.out && !in.ended && in.seen
                && seconds_between(in.last_data, now) > silent_after_s) {
                go_out(i, fmt::format("{}: lost: no data for {:.1f} s", in.name, silent_after_s));
            }
        }
        publish(now);
    }

    void publish(steady::time_point now)
    {
        const auto wall_now = nav::wall_clock::now();
        const auto e = est.at(wall_now);
        const bool any = e.pose.valid || e.velocity.valid || e.geo.valid;
        ever_valid |= any;
        // Before anything was measured there is no state to give, except to a run's commander,
        // which must hear "no state" (no valid bits) to answer rpm 0.
        if (!ever_valid && run_id == 0) {
            return;
        }
        protocol::state_sample s;
        s.vessel = opt.vessel;
        s.run_id = run_id;
        s.step = step++;
        s.t_s = run_id != 0 ? seconds_between(run_start, now) * run_warp
                            : seconds_between(started, now);
        s.source = replay ? protocol::state_source::replay : protocol::state_source::gnss;
        s.valid = 0;
        if (e.pose.valid) {
            s.valid |= protocol::valid_pose;
            s.s.x = e.pose.x_m;
            s.s.y = e.pose.y_m;
            s.s.psi = e.pose.psi_rad;
        }
        if (e.velocity.valid) {
            s.valid |= protocol::valid_velocity;
            s.s.u = e.velocity.u_mps;
            s.s.v = e.velocity.v_mps;
            s.s.r = e.velocity.r_rad_s;
        }
        if (e.geo.valid) {
            s.valid |= protocol::valid_geo;
            s.lat_deg = e.geo.lat_deg;
            s.lon_deg = e.geo.lon_deg;
            s.fix_quality = static_cast<std::uint8_t>(std::clamp(e.geo.quality, 0, 255));
        }
        // The pose's oldest input; without a pose, the fix or velocity it would rest on; with
        // nothing valid, now (never 0, which means "a lockstep step, cannot be stale").
        const auto measured = e.pose.valid ? e.pose.at
            : e.geo.valid                  ? e.geo.at
            : e.velocity.valid             ? e.velocity.at
                                           : wall_now;
        s.measured_ns = unix_ns(measured);
        const auto acc
            = e.pose.valid && e.pose.h_accuracy_m ? e.pose.h_accuracy_m : e.geo.h_accuracy_m;
        s.h_accuracy_m = acc && std::isfinite(*acc) ? *acc : -1.0;
        s.datum_lat_deg = opt.origin.lat_deg;
        s.datum_lon_deg = opt.origin.lon_deg;
        if (!protocol::finite(s.s)) {
            // The estimator gives finite numbers for valid parts; refuse rather than send NaN.
            s.s = dynamics::state{};
            s.valid &= ~(protocol::valid_pose | protocol::valid_velocity);
        }
        harbour_msg_ShipState m{};
        node::to_wire(s, m);
        n.send(w_state, m);
        view.offer(m);
        ++counts.states;
        counts.states_with_pose += e.pose.valid ? 1 : 0;
    }

    nav_counters snapshot()
    {
        nav_counters c = counts;
        const auto& rc = reader.counts();
        for (const auto& [type, k] : rc.accepted) {
            c.accepted[type] = k;
        }
        for (std::size_t r = 0; r < nmea::reject_reason_count; ++r) {
            if (rc.rejected[r] != 0) {
                c.rejected[std::string(nmea::to_string(static_cast<nmea::reject_reason>(r)))]
                    = rc.rejected[r];
            }
        }
        return c;
    }

    std::string summary()
    {
        const auto c = snapshot();
        std::string acc, rej;
        for (const auto& [k, v] : c.accepted) {
            acc += fmt::format("{}{} {}", acc.empty() ? "" : ", ", k, v);
        }
        for (const auto& [k, v] : c.rejected) {
            rej += fmt::format("{}{} {}", rej.empty() ? "" : ", ", k, v);
        }
        return fmt::format(
            "nav summary: sentences accepted {} ({}); rejected {} ({}); "
            "measurements {} (estimator refused {}, NMEA fixes left to gpsd {}); "
            "gpsd TPV {}, ATT headings used {}; states published {} ({} with "
            "pose); outages {}; runs {}",
            [&] {
                std::uint64_t t = 0;
                for (const auto& [k, v] : c.accepted) {
                    t += v;
                }
                return t;
            }(),
            acc.empty() ? "none" : acc,
            [&] {
                std::uint64_t t = 0;
                for (const auto& [k, v] : c.rejected) {
                    t += v;
                }
                return t;
            }(),
            rej.empty() ? "none" : rej, c.measurements, c.estimator_rejected, c.duplicates_skipped,
            c.gpsd_tpv, c.gpsd_att_headings, c.states, c.states_with_pose, c.outages, c.runs);
    }
};

nav_node::nav_node(nav_options options)
    : impl_((check(options), std::make_unique<impl>(std::move(options))))
{
}

nav_node::~nav_node() = default;

void nav_node::run()
{
    auto& m = *impl_;
    std::string srcs;
    for (const auto& in : m.inputs) {
        srcs += (srcs.empty() ? "" : ", ") + in.name;
    }
    spdlog::info("nav '{}' on domain {} for '{}': {}; datum {:.7f}, {:.7f}; antenna {:.2f} m "
                 "ahead, {:.2f} m to starboard; {} Hz; inputs stale after {} s",
        m.opt.name, m.opt.domain, m.opt.vessel, srcs, m.opt.origin.lat_deg, m.opt.origin.lon_deg,
        m.opt.antenna.x_m, m.opt.antenna.y_m, m.opt.rate_hz, m.opt.stale_after_s);
    m.presence.start();
    {
        auto lock = m.n.lock();
        m.started = steady::now();
        m.next_pub = m.started + m.period;
    }
    for (auto& s : m.sources) {
        s->start();
    }
    try {
        m.n.run();
    } catch (...) {
        m.stop_sources();
        throw;
    }
    m.stop_sources();
    spdlog::info("{}", summary());
}

void nav_node::stop()
{
    impl_->n.stop();
}

const dds::guard_condition& nav_node::wake_guard() const
{
    return impl_->n.wake_guard();
}

nav_counters nav_node::counters() const
{
    auto lock = impl_->n.lock();
    return impl_->snapshot();
}

std::string nav_node::summary() const
{
    auto lock = impl_->n.lock();
    return impl_->summary();
}

} // namespace harbour::nav_node
