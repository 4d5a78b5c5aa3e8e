#include "harbour/wave_node/wave_message.hpp"

#include <string>

namespace harbour::wave_node {

waves::wave_params from_message(const harbour_msg_WaveParams& m, std::uint64_t seed)
{
    waves::wave_params p;
    p.model = std::string(dds::get_string(m.model));
    p.amplitude_m = m.amplitude_m;
    // 0 selects the default λ/L; anything else (negative, NaN) goes to validation as it is.
    p.wavelength_m = m.wavelength_m;
    p.direction_rad = m.direction_rad;
    p.phase_rad = m.phase_rad;
    p.reflection = m.reflection;
    p.hs_m = m.hs_m;
    p.tp_s = m.tp_s;
    p.gamma = m.gamma;
    p.components = m.components > 100000 ? 100001 : static_cast<int>(m.components);
    p.table_path = std::string(dds::get_string(m.table_path));
    p.seed = seed;
    return p;
}

void to_message(const waves::wave_params& p, const waves::hull_box& h, harbour_msg_WaveParams& m)
{
    dds::set_string(m.model, p.model);
    m.amplitude_m = p.amplitude_m;
    m.wavelength_m = waves::wavelength_of(p, h);
    m.direction_rad = p.direction_rad;
    m.phase_rad = p.phase_rad;
    m.reflection = p.reflection;
    m.hs_m = p.hs_m;
    m.tp_s = p.tp_s;
    m.gamma = p.gamma;
    m.components = p.components > 0 ? static_cast<std::uint32_t>(p.components) : 0u;
    dds::set_string(m.table_path, p.table_path);
}

} // namespace harbour::wave_node
