#pragma once
// The wave provider's side of the run protocol, for every vessel at once: on a START in waves it
// builds the run's wave model from the RunControl's parameters and seed, and answers every
// ShipState(k) of that run with WaveForce(k): the mean drift force for the equations of motion and
// the first-order wave-frequency displacement the plant superposes on the pose it publishes. Calm
// runs get no answers; bad wave parameters end the run with FAULT naming the problem.
//
// The forces are evaluated at the maneuvering pose: from the published pose of ShipState(k) it
// removes the displacement it sent with WaveForce(k−1) (which the plant superposed on it), so the
// wave-frequency motion does not feed back into its own forcing. A state seen again (the plant
// re-sends an unanswered one) gets the same answer again. States that overtake their START (two
// writers, no common order) wait for it.

#include "harbour/protocol/types.hpp"
#include "harbour/waves/hull.hpp"
#include "harbour/waves/wave_model.hpp"

#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace harbour::protocol {

struct wave_settings {
    std::string name = "wave"; // origin of its RunEvents
    std::string vessel; // serve only this vessel; empty: every vessel
    waves::hull_box hull; // the boat's box and inertia (from its ship file)
    std::size_t max_early_states = 64; // per vessel; more and the oldest are dropped
};

struct wave_counters {
    std::uint64_t runs_started = 0; // START in waves with a valid model
    std::uint64_t runs_calm = 0; // START in calm water (nothing to answer)
    std::uint64_t runs_rejected = 0; // START in waves with bad parameters (FAULT sent)
    std::uint64_t states_in = 0;
    std::uint64_t states_ignored = 0; // other run, other vessel, old step
    std::uint64_t states_early = 0; // arrived before their START; answered once it came
    std::uint64_t states_repeated = 0; // answered again with the same force
    std::uint64_t forces_out = 0;
    std::uint64_t faults = 0; // evaluation failures (non-finite state): FAULT sent
};

class wave_side {
public:
    explicit wave_side(wave_settings settings);
    const wave_counters& counters() const { return counters_; }
    const wave_settings& settings() const { return settings_; }

    void on_control(const run_control& rc, actions& out);
    void on_state(const state_sample& s, actions& out);

private:
    struct vessel_run {
        std::string id;
        bool active = false;
        std::uint32_t run_id = 0;
        std::unique_ptr<waves::wave_model> model;
        std::int64_t last_step = -1;
        wave_sample last{}; // the answer to last_step
        std::set<std::uint32_t> started; // run ids whose START was handled (replays ignored)
        std::vector<state_sample> early;
    };
    vessel_run& find_or_add(const std::string& id);
    void answer(vessel_run& v, const state_sample& s, actions& out);
    void fault(vessel_run& v, std::uint32_t run_id, std::int64_t step, double t_s,
        const dynamics::state& s, const std::string& reason, actions& out);

    wave_settings settings_;
    wave_counters counters_;
    std::vector<std::unique_ptr<vessel_run>> vessels_;
};

} // namespace harbour::protocol
