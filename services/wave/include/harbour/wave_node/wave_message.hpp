#pragma once
// RunControl.waves (idl/harbour.idl WaveParams) ⇄ waves::wave_params, at the DDS edge.

#include "harbour/dds/messages.hpp"
#include "harbour/waves/hull.hpp"
#include "harbour/waves/wave_model.hpp"

#include <cstdint>

namespace harbour::wave_node {

// The wave model parameters a run carries. wavelength_m = 0 on the wire means "the default λ/L";
// the fields the message has no room for (drift yaw lever, encounter floor) keep their defaults.
// No validation here: make_wave_model() does it.
waves::wave_params from_message(const harbour_msg_WaveParams& m, std::uint64_t seed);

// Fills a message from parameters, with λ resolved to metres for hull h (so the provider needs no
// ship length to read it). Throws std::length_error if the model name or table path is too long.
void to_message(const waves::wave_params& p, const waves::hull_box& h, harbour_msg_WaveParams& m);

} // namespace harbour::wave_node
