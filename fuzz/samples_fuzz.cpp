// libFuzzer target for every IDL sample a harbour service accepts (scripts/fuzz.sh): raw CDR bytes
// decoded by Cyclone's own default serdata, as a reader decodes them from the network, converted
// at the DDS edge (node::to_domain) and handed to the handlers the services run on them:
//   ShipState    the pilot's and the ANN controller's commander_side, the wave provider's side
//   ShipCommand  the plant (plant_vessel::on_command; on_commander_lost when the writer is lost)
//   WaveForce    the plant (on_wave)
//   RunControl   the plant, both commanders, the wave provider (which builds the run's wave model)
//   DockingGoal  both commanders
//   RunEvent     the plant (on_event)
//   ModelUpdate  the controller: controller::parse_update, then ann_policy::offer, so the
//                commander answers later states with the model it carried
//   Presence     the plant's peer_table (announce, liveliness lost, endpoints unmatched), then
//                plant_vessel::on_peers
// An input is a sequence of records (samples_codec.hpp): a selector byte (kind, instance state,
// wall time passing before it), a length, the serialized sample. Every input starts from fresh
// handlers, so a finding replays alone; the plant's timers run on an injected clock.
//
// A finding: a crash, a sanitizer report, an exception escaping a handler or the conversion back
// to the wire (the services would die of it), a ModelUpdate refused with anything but
// common::input_error (controller::parse_update's documented refusal), or a published sample that
// breaks a promise: a plant ShipState that is not finite, a ShipCommand that is not finite or
// exceeds the ship's limits, a WaveForce that is not finite. Bytes Cyclone refuses are skipped,
// as a reader drops them.
//
// A wave table's path is resolved under a directory that does not exist (the fuzzer never reads
// the machine's files); the table parser has files_fuzz.
//
// SAMPLES_FUZZ_TRACE=1 in the environment prints every record as Cyclone decoded it and every
// action the handlers took (to replay a finding: samples_fuzz FILE).

#include "harbour/common/error.hpp"
#include "harbour/controller/ann_policy.hpp"
#include "harbour/controller/controller_model.hpp"
#include "harbour/guidance/docking.hpp"
#include "harbour/node/convert.hpp"
#include "harbour/protocol/commander_run.hpp"
#include "harbour/protocol/plant_run.hpp"
#include "harbour/protocol/wave_run.hpp"
#include "harbour/scenario/scenario.hpp"
#include "samples_codec.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <utility>
#include <variant>
#include <vector>

namespace {

namespace fz = harbour::fuzz;
namespace protocol = harbour::protocol;
namespace controller = harbour::controller;
namespace node = harbour::node;
namespace dds = harbour::dds;

// The participants a run can rely on: the plant itself, the two commanders, the wave provider
// and a logger (the plant waits for one). Announcements with these ids complete the plant's
// links; any other id is a stranger.
constexpr protocol::peer_id id_of(std::uint8_t b)
{
    protocol::peer_id id{};
    for (auto& x : id) {
        x = b;
    }
    return id;
}
constexpr protocol::peer_id plant_id = id_of(0x11);
constexpr protocol::peer_id pilot_id = id_of(0x22);
constexpr protocol::peer_id controller_id = id_of(0x23);
constexpr protocol::peer_id wave_id = id_of(0x33);
constexpr protocol::peer_id logger_id = id_of(0x44);

// The UTC wall clock at the injected clock's start (ns since the Unix epoch, late 2023).
constexpr std::int64_t utc_start_ns = 1'700'000'000'000'000'000;

// RK4 substeps per step the plant integrates with here at most (world::control says why).
constexpr int max_substeps = 20;

struct shared {
    fz::cdr_codec codec;
    // The defaults are the paper's boat, the values of deploy/ships/planing-9m45.toml.
    harbour::dynamics::ship_params ship{};
};

shared* everything = nullptr;
bool trace = false;

[[noreturn]] void finding(const std::string& what)
{
    std::fprintf(stderr, "samples_fuzz: %s\n", what.c_str());
    std::abort();
}

bool finite_state(const harbour::dynamics::state& s)
{
    return std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.psi) && std::isfinite(s.u)
        && std::isfinite(s.v) && std::isfinite(s.r);
}

// One plant, two commanders, a wave provider and a controller's model intake, fresh per input.
class world {
public:
    explicit world(const shared& sh)
        : sh_(sh)
        , peers_(plant_id)
        , pilot_policy_(protocol::make_policy(
              [this](const harbour::dynamics::state& s, const harbour::guidance::docking_goal& g) {
                  return harbour::guidance::pilot_command(
                      s, g, harbour::guidance::pilot_gains{}, sh_.ship.lim.rudder_max_rad);
              }))
        , pilot_(pilot_settings(), pilot_policy_.get())
        , ann_(controller::policy_options{sh.ship.lim}, nullptr)
        , controller_(controller_settings(), &ann_)
        , waves_(wave_settings(sh.ship))
    {
        plant_settings_.wait_for = {protocol::role::logger};
        plant_settings_.utc_now_ns = [this] { return utc_now(); };
        // The plant's own side of every link, as its readers' and writers' matched statuses
        // would give it: matched with everyone it expects.
        namespace ep = protocol::endpoint;
        own_[ep::state_writer] = {pilot_id, controller_id, wave_id, logger_id};
        own_[ep::command_reader] = {pilot_id, controller_id};
        own_[ep::wave_reader] = {wave_id};
        own_[ep::event_writer] = {pilot_id, controller_id, wave_id, logger_id};
        own_[ep::event_reader] = {pilot_id, controller_id, wave_id};
        own_[ep::control_reader] = {logger_id};
        for (const auto& [bit, ids] : own_) {
            peers_.set_own(bit, ids);
        }
    }

    void take(const fz::record& r)
    {
        if (trace) {
            std::fprintf(stderr, "+%lld ms %s%s: %s\n", static_cast<long long>(r.advance.count()),
                fz::name_of(r.kind),
                r.instance == fz::instance_state::not_alive  ? " (writer not alive)"
                    : r.instance == fz::instance_state::gone ? " (gone)"
                                                             : "",
                sh_.codec.print(r.kind, r.bytes).c_str());
        }
        if (r.advance.count() > 0 || r.kind != fz::sample_kind::state) {
            flush_states();
        }
        now_ += r.advance;
        tick();
        switch (r.kind) {
        case fz::sample_kind::state:
            decoded<harbour_msg_ShipState>(r, [&](const harbour_msg_ShipState& m) { state(m); });
            break;
        case fz::sample_kind::command:
            decoded<harbour_msg_ShipCommand>(
                r, [&](const harbour_msg_ShipCommand& m) { command(m, r.instance); });
            break;
        case fz::sample_kind::wave:
            decoded<harbour_msg_WaveForce>(r, [&](const harbour_msg_WaveForce& m) { wave(m); });
            break;
        case fz::sample_kind::control:
            decoded<harbour_msg_RunControl>(
                r, [&](const harbour_msg_RunControl& m) { control(m); });
            break;
        case fz::sample_kind::goal:
            decoded<harbour_msg_DockingGoal>(r, [&](const harbour_msg_DockingGoal& m) {
                const auto g = node::to_domain(m);
                pilot_.on_goal(g, acts_);
                check_commander();
                controller_.on_goal(g, acts_);
                check_commander();
            });
            break;
        case fz::sample_kind::event:
            decoded<harbour_msg_RunEvent>(r, [&](const harbour_msg_RunEvent& m) { event(m); });
            break;
        case fz::sample_kind::model:
            decoded<harbour_msg_ModelUpdate>(
                r, [&](const harbour_msg_ModelUpdate& m) { model(m); });
            break;
        case fz::sample_kind::presence:
            decoded<harbour_msg_Presence>(
                r, [&](const harbour_msg_Presence& m) { presence(m, r.instance); });
            break;
        }
    }

    void finish() { flush_states(); }

private:
    static protocol::commander_settings pilot_settings()
    {
        protocol::commander_settings s;
        s.name = "pilot";
        s.source = protocol::command_source::pilot;
        return s;
    }
    static protocol::commander_settings controller_settings()
    {
        protocol::commander_settings s;
        s.name = "controller";
        s.source = protocol::command_source::ann;
        return s;
    }
    static protocol::wave_settings wave_settings(const harbour::dynamics::ship_params& ship)
    {
        protocol::wave_settings s;
        s.hull = harbour::scenario::hull_from_ship(ship);
        return s;
    }

    std::int64_t utc_now() const
    {
        return utc_start_ns
            + std::chrono::duration_cast<std::chrono::nanoseconds>(now_ - start_).count();
    }

    // Decodes the record as a sample of type T and hands it to fn; frees it whatever fn does.
    template <class T, class F> void decoded(const fz::record& r, F&& fn)
    {
        T m{};
        if (!sh_.codec.decode(r.kind, r.bytes, &m)) {
            return; // refused by Cyclone: a reader never sees it
        }
        struct guard {
            fz::sample_kind k;
            T* m;
            ~guard() { fz::cdr_codec::release(k, m); }
        } g{r.kind, &m};
        fn(static_cast<const T&>(m));
    }

    protocol::plant_vessel* find(const std::string& id)
    {
        for (auto& v : vessels_) {
            if (v->vessel() == id) {
                return v.get();
            }
        }
        return nullptr;
    }
    protocol::plant_vessel& find_or_add(const std::string& id)
    {
        if (auto* v = find(id)) {
            return *v;
        }
        vessels_.push_back(std::make_unique<protocol::plant_vessel>(
            id, sh_.ship, plant_settings_, peers_, plant_counters_));
        return *vessels_.back();
    }

    // The plant's timers: a vessel whose deadline has come is ticked, as the node's loop does.
    void tick()
    {
        for (auto& v : vessels_) {
            const auto d = v->next_deadline();
            if (d && *d <= now_) {
                v->on_tick(now_, acts_);
                check_plant();
            }
        }
    }

    void state(const harbour_msg_ShipState& m)
    {
        // The commander node's age of a state: UTC now minus its measurement time.
        std::optional<double> age;
        if (m.measured_ns > 0) {
            age = std::max(0.0, static_cast<double>(utc_now() - m.measured_ns) * 1e-9);
        }
        const auto s = node::to_domain(m);
        batch_.push_back(protocol::arrived_state{s, age});
        waves_.on_state(s, acts_);
        check_waves();
    }

    // ShipStates that arrived together (no time between them) reach the commanders as one take.
    void flush_states()
    {
        if (batch_.empty()) {
            return;
        }
        pilot_.on_states(batch_, acts_);
        check_commander();
        controller_.on_states(batch_, acts_);
        check_commander();
        batch_.clear();
    }

    void command(const harbour_msg_ShipCommand& m, fz::instance_state inst)
    {
        auto* v = find(std::string(dds::get_string(m.vessel_id)));
        if (v == nullptr) {
            return; // the plant node counts it ignored
        }
        v->on_command(node::to_domain(m), now_, acts_);
        if (inst == fz::instance_state::not_alive) {
            v->on_commander_lost(now_, acts_);
        }
        check_plant();
    }

    void wave(const harbour_msg_WaveForce& m)
    {
        if (auto* v = find(std::string(dds::get_string(m.vessel_id)))) {
            v->on_wave(node::to_domain(m), now_, acts_);
            check_plant();
        }
    }

    void control(const harbour_msg_RunControl& m)
    {
        auto rc = node::to_domain(m);
        {
            // The cost of an input: a valid RunControl may ask for 10000 RK4 substeps per step,
            // and a real-time tick catches up 50 steps. The plant integrates with at most 20
            // here; values outside [1, 10000] still reach it, to be refused.
            auto for_plant = rc;
            if (for_plant.substeps > max_substeps && for_plant.substeps <= 10000) {
                for_plant.substeps = max_substeps;
            }
            find_or_add(rc.vessel).on_control(for_plant, now_, acts_);
        }
        check_plant();
        pilot_.on_control(rc, acts_);
        check_commander();
        controller_.on_control(rc, acts_);
        check_commander();
        if (rc.waves.model == "table" && !rc.waves.table_path.empty()) {
            rc.waves.table_path = "/nonexistent/" + rc.waves.table_path;
        }
        waves_.on_control(rc, acts_);
        check_waves();
    }

    void event(const harbour_msg_RunEvent& m)
    {
        const auto e = node::to_domain(m);
        if (e.origin == plant_settings_.name) {
            return; // the plant node drops its own
        }
        find_or_add(e.vessel).on_event(e, now_, acts_);
        check_plant();
    }

    // The controller's intake (model_updates and model_loader, without the thread): an update
    // newer than what is known for its vessel id is parsed, checked and offered.
    void model(const harbour_msg_ModelUpdate& u)
    {
        const std::string vessel(dds::get_string(u.vessel_id));
        const std::string id(dds::get_string(u.model_id));
        const auto it = known_.find(vessel);
        if (it != known_.end() && id == it->second.first && u.version <= it->second.second) {
            return;
        }
        known_[vessel] = {id, u.version};
        std::shared_ptr<const controller::controller_model> m;
        try {
            m = controller::parse_update(
                u.model_json != nullptr ? std::string(u.model_json) : std::string(), id, u.version);
        } catch (const harbour::common::input_error&) {
            return; // refused, the model in force stays
        } catch (const std::exception& e) {
            finding(std::string("ModelUpdate refused with a ") + typeid(e).name()
                + ", not an input_error: " + e.what());
        }
        ann_.offer(vessel, std::move(m));
    }

    void presence(const harbour_msg_Presence& m, fz::instance_state inst)
    {
        protocol::peer_id id{};
        std::copy(std::begin(m.participant), std::end(m.participant), id.begin());
        if (id == plant_id) {
            return; // our own announcement
        }
        switch (inst) {
        case fz::instance_state::alive:
            peers_.announce(node::to_domain(m));
            break;
        case fz::instance_state::not_alive:
            peers_.set_alive(id, false);
            break;
        case fz::instance_state::gone:
            for (auto& [bit, ids] : own_) {
                std::erase(ids, id);
                peers_.set_own(bit, ids);
            }
            break;
        }
        for (auto& v : vessels_) {
            v->on_peers(now_, acts_);
        }
        check_plant();
    }

    // Every action converts back to the wire (the node's outlet does it for each).
    void to_wire_all()
    {
        for (const auto& a : acts_.list()) {
            std::visit(
                [](const auto& x) {
                    using X = std::decay_t<decltype(x)>;
                    if (trace) {
                        print_action(x);
                    }
                    if constexpr (std::is_same_v<X, protocol::state_sample>) {
                        harbour_msg_ShipState w{};
                        node::to_wire(x, w);
                    } else if constexpr (std::is_same_v<X, protocol::command_sample>) {
                        harbour_msg_ShipCommand w{};
                        node::to_wire(x, w);
                    } else if constexpr (std::is_same_v<X, protocol::wave_sample>) {
                        harbour_msg_WaveForce w{};
                        node::to_wire(x, w);
                    } else if constexpr (std::is_same_v<X, protocol::run_event>) {
                        harbour_msg_RunEvent w{};
                        node::to_wire(x, w);
                    } else if constexpr (std::is_same_v<X, protocol::run_control>) {
                        harbour_msg_RunControl w{};
                        node::to_wire(x, w);
                    } else if constexpr (std::is_same_v<X, protocol::goal_sample>) {
                        harbour_msg_DockingGoal w{};
                        node::to_wire(x, w);
                    }
                },
                a);
        }
        acts_.clear();
    }

    static void print_action(const protocol::log_line& l)
    {
        std::fprintf(stderr, "    log: %s\n", l.text.c_str());
    }
    static void print_action(const protocol::state_sample& s)
    {
        std::fprintf(stderr, "    ShipState %s/%u k %lld t %g: %g %g %g %g %g %g\n",
            s.vessel.c_str(), s.run_id, static_cast<long long>(s.step), s.t_s, s.s.x, s.s.y,
            s.s.psi, s.s.u, s.s.v, s.s.r);
    }
    static void print_action(const protocol::command_sample& c)
    {
        std::fprintf(stderr, "    ShipCommand %s/%u k %lld: rudder %g rpm %g\n", c.vessel.c_str(),
            c.run_id, static_cast<long long>(c.step), c.c.rudder_rad, c.c.rpm);
    }
    static void print_action(const protocol::wave_sample& w)
    {
        std::fprintf(stderr, "    WaveForce %s/%u k %lld: %g %g %g eta %g %g %g\n",
            w.vessel.c_str(), w.run_id, static_cast<long long>(w.step), w.mean.x_n, w.mean.y_n,
            w.mean.n_nm, w.eta_surge_m, w.eta_sway_m, w.eta_yaw_rad);
    }
    static void print_action(const protocol::run_event& e)
    {
        std::fprintf(stderr, "    RunEvent %s/%u %s k %lld by %s: %s\n", e.vessel.c_str(), e.run_id,
            std::string(protocol::name_of(e.kind)).c_str(), static_cast<long long>(e.step),
            e.origin.c_str(), e.reason.c_str());
    }
    static void print_action(const protocol::run_control& rc)
    {
        std::fprintf(stderr, "    RunControl %s/%u\n", rc.vessel.c_str(), rc.run_id);
    }
    static void print_action(const protocol::goal_sample& g)
    {
        std::fprintf(stderr, "    DockingGoal %s/%u\n", g.vessel.c_str(), g.run_id);
    }

    void check_plant()
    {
        for (const auto& s : acts_.all<protocol::state_sample>()) {
            if (!finite_state(s.s) || !std::isfinite(s.t_s)) {
                finding("the plant published a non-finite ShipState: " + s.vessel + " run "
                    + std::to_string(s.run_id) + " step " + std::to_string(s.step) + " x "
                    + std::to_string(s.s.x) + " y " + std::to_string(s.s.y) + " psi "
                    + std::to_string(s.s.psi) + " t " + std::to_string(s.t_s));
            }
        }
        to_wire_all();
    }

    void check_commander()
    {
        const auto& lim = sh_.ship.lim;
        for (const auto& c : acts_.all<protocol::command_sample>()) {
            const double rudder = c.c.rudder_rad, rpm = c.c.rpm;
            if (!std::isfinite(rudder) || !std::isfinite(rpm)
                || std::abs(rudder) > lim.rudder_max_rad + 1e-12 || rpm < 0.0
                || rpm > lim.rpm_max) {
                finding("a commander published ShipCommand rudder " + std::to_string(rudder)
                    + " rad, rpm " + std::to_string(rpm) + " for " + c.vessel + " run "
                    + std::to_string(c.run_id) + " step " + std::to_string(c.step));
            }
        }
        to_wire_all();
    }

    void check_waves()
    {
        for (const auto& w : acts_.all<protocol::wave_sample>()) {
            if (!std::isfinite(w.mean.x_n) || !std::isfinite(w.mean.y_n)
                || !std::isfinite(w.mean.n_nm) || !std::isfinite(w.eta_surge_m)
                || !std::isfinite(w.eta_sway_m) || !std::isfinite(w.eta_yaw_rad)) {
                finding("the wave provider published a non-finite WaveForce for " + w.vessel
                    + " run " + std::to_string(w.run_id) + " step " + std::to_string(w.step));
            }
        }
        to_wire_all();
    }

    const shared& sh_;
    const protocol::wall_time start_ = protocol::wall_time{} + std::chrono::hours(1);
    protocol::wall_time now_ = start_;
    protocol::actions acts_;

    protocol::plant_settings plant_settings_;
    protocol::peer_table peers_;
    std::map<std::uint32_t, std::vector<protocol::peer_id>> own_;
    protocol::plant_counters plant_counters_;
    std::vector<std::unique_ptr<protocol::plant_vessel>> vessels_;

    std::unique_ptr<protocol::policy> pilot_policy_;
    protocol::commander_side pilot_;
    controller::ann_policy ann_;
    protocol::commander_side controller_;
    std::map<std::string, std::pair<std::string, std::uint32_t>> known_;
    std::vector<protocol::arrived_state> batch_;

    protocol::wave_side waves_;
};

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    // The controller's policy logs model swaps through spdlog: not for every input.
    spdlog::set_level(spdlog::level::off);
    trace = std::getenv("SAMPLES_FUZZ_TRACE") != nullptr;
    everything = new shared{}; // for the whole process (the DDS domain exists once)
    std::atexit([] { delete everything; });
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    // Enough records for a short lockstep run; more only makes an input slower, not deeper.
    constexpr int max_records = 256;
    const std::span<const std::uint8_t> input(data, size);
    try {
        world w(*everything);
        std::size_t at = 0;
        for (int i = 0; i < max_records; ++i) {
            const auto r = fz::next_record(input, at);
            if (!r) {
                break;
            }
            w.take(*r);
        }
        w.finish();
    } catch (const std::exception& e) {
        finding(std::string("a ") + typeid(e).name() + " escaped: " + e.what());
    }
    return 0;
}
