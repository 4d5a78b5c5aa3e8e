#pragma once
// The ANN controller's policy: ShipState (+ DockingGoal) → the network's ShipCommand, clamped to
// the ship's actuator limits, with models that can be replaced while runs go on.
//
// Models by vessel. A vessel with a model of its own is answered by it; every other vessel by the
// default model (vessel id "", e.g. --model FILE). A vessel's own model wins over the default.
//
// Hot swap. offer() (any thread; the ModelUpdate worker calls it) only parks a validated model;
// the swap happens at the start of the next command() of a vessel the model is for, so every step
// is answered entirely by one model — the one before or the one after — and no step waits for
// parsing. A model that was replaced is freed by the next offer() or by the destructor, not on
// the hot path.
//
// Threads: command()/command_at() are called by commander_node one at a time (under its mutex,
// on Cyclone's receive thread or the node's loop thread); offer(), the model queries and
// counters() from any thread.

#include "harbour/commander/commander_node.hpp"
#include "harbour/controller/controller_model.hpp"
#include "harbour/dynamics/ship.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace harbour::controller {

struct policy_options {
    dynamics::limits lim; // from the ship file: |rudder| ≤ rudder_max_rad, rpm in [min, max]
};

// Counts a user cares about, printed in the exit summary. Readable from any thread.
struct policy_counters {
    std::atomic<std::uint64_t> answered{0}; // states answered by the network
    std::atomic<std::uint64_t> rudder_clamped{0}; // network rudder beyond ±rudder_max_rad
    std::atomic<std::uint64_t> rpm_clamped{0}; // network rpm outside [rpm_min, rpm_max]
    std::atomic<std::uint64_t> no_model{0}; // states that came before any model → rpm 0
    std::atomic<std::uint64_t> non_finite{0}; // network gave NaN/inf → FAULT
    // A vessel's model replaced by another between two of its steps (its first model is not a
    // swap; a new default model counts once for each vessel it reaches).
    std::atomic<std::uint64_t> swaps{0};
    std::atomic<std::uint64_t> vessel_models{0}; // vessels with a model of their own
};

// Models given at start for single vessels (--model ID=FILE), by vessel id.
using vessel_models = std::map<std::string, std::shared_ptr<const controller_model>, std::less<>>;

// What is known about the state being answered, beyond its values (commander::step_info).
struct step_context {
    std::string_view vessel;
    std::uint32_t run_id = 0;
    std::int64_t step = 0;
    double t_s = 0.0; // sim time of the state (s)
    bool realtime = false; // the run steps on the wall clock
    double age_s = 0.0; // wall time since the state was written (s); 0 when unknown
    bool pose_valid = true; // x, y, psi measured
    bool velocity_valid = true; // u, v, r measured
};

class ann_policy : public commander::policy {
public:
    // `initial` is the default model and may be null: a vessel with no model of its own and no
    // default is answered with rpm 0, rudder 0. `own`: models for single vessels (no null).
    ann_policy(policy_options options, std::shared_ptr<const controller_model> initial,
        vessel_models own = {});

    // The policy proper. command() is the context-free form (vessel "": the default model). A
    // state that is not valid or stale never reaches it (commander_side answers it rpm 0).
    // needs(): the paper's features steer on the pose alone, the others on velocity too.
    protocol::state_needs needs(std::string_view vessel) const override;
    dynamics::command command(const dynamics::state& s, const guidance::docking_goal& g) override;
    dynamics::command command_at(const commander::step_info& info, const dynamics::state& s,
        const guidance::docking_goal& g) override;
    dynamics::command decide(
        const step_context& ctx, const dynamics::state& s, const guidance::docking_goal& g);

    // Parks a validated model for `vessel` ("" the default model) to be taken into use before
    // that vessel's next step (the default's: before the next step of every vessel without a
    // model of its own). Thread-safe; calls the on_offer() function after parking.
    void offer(std::shared_ptr<const controller_model> m) { offer({}, std::move(m)); }
    void offer(std::string_view vessel, std::shared_ptr<const controller_model> m);
    // Called on the offering thread after every offer(), outside the policy's lock (the
    // controller node wakes its loop to announce the model). Before the first offer().
    void on_offer(std::function<void()> fn) { on_offer_ = std::move(fn); }

    // The newest model of one vessel id ("" the default), in force or parked (null before any):
    // what a newer update for that id is compared with. Thread-safe.
    std::shared_ptr<const controller_model> newest(std::string_view vessel = {}) const;
    // The model offered last, for whichever vessel (null before any). Thread-safe.
    std::shared_ptr<const controller_model> last_offered() const;
    // The model that answers `vessel`'s next step: its own newest, else the default's newest
    // (null: none). "" gives the default's. Thread-safe.
    std::shared_ptr<const controller_model> model_for(std::string_view vessel) const;
    // The vessel ids with a model of their own, sorted. Thread-safe.
    std::vector<std::string> vessels_with_models() const;

    const policy_counters& counters() const { return counters_; }
    // `vessel`: whose model the summary names ("" the default model, for a controller serving
    // every vessel).
    std::string summary(std::string_view vessel = {}) const;

private:
    struct vessel_memory {
        std::string id;
        std::uint32_t run_id = 0;
        // The model answering this vessel (its own or the default), and offers_ when it was
        // chosen: a later offer() makes the next step look again.
        std::shared_ptr<const controller_model> model;
        std::uint64_t seen_offers = 0;
    };
    vessel_memory& memory(std::string_view vessel);
    void take_offered(const step_context& ctx, vessel_memory& mem);
    // Under models_mutex_: the slot of one vessel id ("" the default), null if none.
    const std::shared_ptr<const controller_model>* slot_locked(std::string_view vessel) const;

    policy_options opt_;
    mutable std::mutex models_mutex_;
    std::shared_ptr<const controller_model> last_offered_; // under models_mutex_
    // Under models_mutex_: the newest model by vessel id ("" the default), and the models steps
    // stopped using, kept so that the hot path never frees one (the next offer() does).
    std::map<std::string, std::shared_ptr<const controller_model>, std::less<>> models_;
    std::vector<std::shared_ptr<const controller_model>> retired_;
    std::atomic<std::uint64_t> offers_{1}; // bumped by every offer(); 1: the models at start
    std::function<void()> on_offer_;
    std::vector<vessel_memory> vessels_; // hot path only
    bool warned_no_model_ = false;
    policy_counters counters_;
};

} // namespace harbour::controller
