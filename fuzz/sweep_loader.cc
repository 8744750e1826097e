// The sweep loader on any text: load_sweep_text(text, file) with the file in
// tests/data/sweeps/ (its scenario "../scenarios/pick_short.json" and the
// shipped sweeps' "assets/scenarios/..." both resolve), then the --set list of
// the first and the last run, as `seabed sweep` builds them. InputError is
// the normal refusal; anything else is a finding. The runs' scenarios are not
// loaded (check_sweep_runs: that is the scenario loader's target).

#include "app/sweep.h"
#include "description/input_error.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = seabed::fuzz::source_path("tests/data/sweeps/fuzz_input.json");
  try {
    const seabed::SweepSpec spec = seabed::load_sweep_text(seabed::fuzz::as_text(data, size), file);
    if (!spec.values.empty()) {
      (void)seabed::sweep_run_overrides(spec, 0);
      (void)seabed::sweep_run_overrides(spec, spec.values.size() - 1);
    }
  } catch (const seabed::InputError&) {
  }
  return 0;
}
