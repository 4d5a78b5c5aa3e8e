#pragma once
// The ANN controller's policy: ShipState (+ DockingGoal) → the network's ShipCommand, clamped to
// the ship's actuator limits, with a model that can be replaced while runs go on.
//
// Hot swap. offer() (any thread; the ModelUpdate worker calls it) only parks a validated model;
// the swap happens at the start of the next command(), so every step is answered entirely by
// one model — the one before or the one after — and no step waits for parsing. The model that
// was replaced is freed by the next offer() or by the destructor, not on the hot path.
//
// Threads: command()/command_at() are called by commander_node one at a time (under its mutex,
// on Cyclone's receive thread or the node's loop thread); offer() and counters() from any thread.

#include "harbour/commander/commander_node.hpp"
#include "harbour/controller/controller_model.hpp"
#include "harbour/dynamics/ship.hpp"

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace harbour::controller {

struct policy_options {
    dynamics::limits lim; // from the ship file: |rudder| ≤ rudder_max_rad, rpm in [min, max]
    // Real time: a ShipState older than this when it is answered (wall time since the plant
    // wrote it, DDS source timestamp) is not steered on: rpm 0, rudder held (s).
    double stale_after_s = 0.5;
};

// Counts a user cares about, printed in the exit summary. Readable from any thread.
struct policy_counters {
    std::atomic<std::uint64_t> answered{0}; // states answered by the network
    std::atomic<std::uint64_t> rudder_clamped{0}; // network rudder beyond ±rudder_max_rad
    std::atomic<std::uint64_t> rpm_clamped{0}; // network rpm outside [rpm_min, rpm_max]
    std::atomic<std::uint64_t> stale{0}; // real time: states too old → rpm 0
    std::atomic<std::uint64_t> incomplete{0}; // state lacks a quantity the model needs → rpm 0
    std::atomic<std::uint64_t> no_model{0}; // states that came before any model → rpm 0
    std::atomic<std::uint64_t> non_finite{0}; // network gave NaN/inf → FAULT
    std::atomic<std::uint64_t> swaps{0}; // models taken into use after the first
};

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
    // `initial` may be null: states before the first model are answered with rpm 0, rudder 0.
    ann_policy(policy_options options, std::shared_ptr<const controller_model> initial);

    // The policy proper. command() is the context-free form (lockstep assumptions: never stale).
    dynamics::command command(const dynamics::state& s, const guidance::docking_goal& g) override;
    dynamics::command command_at(const commander::step_info& info, const dynamics::state& s,
        const guidance::docking_goal& g) override;
    dynamics::command decide(
        const step_context& ctx, const dynamics::state& s, const guidance::docking_goal& g);

    // Parks a validated model to be taken into use before the next step. Thread-safe.
    void offer(std::shared_ptr<const controller_model> m);

    // The model in force or parked last (null before any): what a newer update is compared
    // with. Thread-safe.
    std::shared_ptr<const controller_model> newest() const;

    const policy_counters& counters() const { return counters_; }
    std::string summary() const;

private:
    struct vessel_memory {
        std::string id;
        double last_rudder_rad = 0.0; // held while states are stale
        bool stale = false; // the last answer was a stale-state rpm 0
        bool incomplete = false; // the last answer was an incomplete-state rpm 0
        std::uint32_t run_id = 0;
    };
    vessel_memory& memory(std::string_view vessel);
    void take_pending(const step_context& ctx);

    policy_options opt_;
    std::shared_ptr<const controller_model> current_; // only the hot path touches it
    mutable std::mutex pending_mutex_;
    std::shared_ptr<const controller_model> pending_; // parked, or the retired one to free
    std::shared_ptr<const controller_model> newest_; // under pending_mutex_
    std::atomic<bool> has_pending_{false};
    std::vector<vessel_memory> vessels_; // hot path only
    bool warned_no_model_ = false;
    policy_counters counters_;
};

} // namespace harbour::controller
