// `--set` on a valid scenario: the input is one override "path=value" (the
// loader splits it at the first '='), applied to assets/scenarios/pick.json
// as `seabed run --set` and the server's sets do. InputError is the normal
// refusal; anything else is a finding.

#include <string>
#include <vector>

#include "app/scenario_loader.h"
#include "description/input_error.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = seabed::fuzz::source_path("assets/scenarios/pick.json");
  static const std::string base = seabed::fuzz::source_text("assets/scenarios/pick.json");
  try {
    (void)seabed::parse_scenario(base, file, {seabed::fuzz::as_text(data, size)});
  } catch (const seabed::InputError&) {
  }
  return 0;
}
