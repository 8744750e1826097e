// The scenario loader on any text: parse_scenario(text, file) with the file in
// assets/scenarios/, so that the shipped scenarios' relative robot paths
// resolve. InputError is the loader's one way of refusing input; anything
// else escaping, or a sanitizer report, is a finding.

#include "app/scenario_loader.h"
#include "description/input_error.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = seabed::fuzz::source_path("assets/scenarios/fuzz_input.json");
  try {
    (void)seabed::parse_scenario(seabed::fuzz::as_text(data, size), file);
  } catch (const seabed::InputError&) {
  }
  return 0;
}
