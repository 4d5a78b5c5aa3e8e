// libFuzzer target for every configuration and data file harbour reads (scripts/fuzz.sh): ship,
// scenario, launch and harbour files (TOML), model files (JSON), wave tables (CSV), --starts and
// --berths specs. The first byte picks the parser ('s' ship, 'c' scenario, 'l' launch, 'h'
// harbour, 'm' model, 'w' wave table, 'p' starts, 'b' berths; any other byte by its value modulo
// 8), the rest is the file.
// A bad file must end in common::input_error (config_error is one) naming the problem, which the
// programs turn into one line and exit 2; any other exception, a crash or a sanitizer report is
// a finding.

#include "harbour/ann/model.hpp"
#include "harbour/common/error.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/launch/launch_file.hpp"
#include "harbour/nav/harbour_file.hpp"
#include "harbour/scenario/berths.hpp"
#include "harbour/scenario/scenario.hpp"
#include "harbour/scenario/starts.hpp"
#include "harbour/waves/table.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <string>
#include <string_view>

namespace {

constexpr std::string_view kinds = "sclhmwpb";

void parse(char kind, std::string_view text)
{
    switch (kind) {
    case 's':
        (void)harbour::config::parse_ship(text, "fuzz.toml");
        break;
    // base_dir "/nonexistent": a waves.table or scenario.ship path in the input resolves to no
    // file (the fuzzer never reads the machine's files).
    case 'c':
        (void)harbour::scenario::parse_scenario(text, "fuzz.toml", "/nonexistent");
        break;
    case 'l':
        (void)harbour::launch::parse_launch_file(text, "fuzz.toml", "/nonexistent");
        break;
    case 'h':
        (void)harbour::nav::parse_harbour(text, "fuzz.toml");
        break;
    case 'm':
        (void)harbour::ann::parse_model(text, "fuzz.json");
        break;
    case 'w': {
        std::istringstream in{std::string(text)};
        (void)harbour::waves::force_table::parse(in, "fuzz.csv");
        break;
    }
    case 'p':
        (void)harbour::scenario::parse_start_spec(text);
        break;
    default:
        (void)harbour::scenario::parse_berth_spec(text);
        break;
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size == 0) {
        return 0;
    }
    const auto at = kinds.find(static_cast<char>(data[0]));
    const char kind = at != std::string_view::npos ? kinds[at] : kinds[data[0] % kinds.size()];
    const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
    try {
        parse(kind, text);
    } catch (const harbour::common::input_error&) {
        // The expected refusal: one line naming the problem.
    } catch (const std::exception& e) {
        std::fprintf(stderr, "files_fuzz: parser '%c' threw a %s, not an input_error: %s\n", kind,
            typeid(e).name(), e.what());
        std::abort();
    }
    return 0;
}
