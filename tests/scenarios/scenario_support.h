#pragma once
// Running shipped scenarios in tests: load with overrides, run to the end.

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "app/scenario_loader.h"
#include "app/session.h"

namespace seabed::testing {

inline std::filesystem::path scenario_path(const std::string& name) {
  return std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/scenarios" / (name + ".json");
}

struct Run {
  std::unique_ptr<Session> session;
  Metrics metrics;
};

inline Run run_scenario(const std::string& name, const std::vector<std::string>& overrides) {
  Run run;
  run.session = std::make_unique<Session>(load_scenario(scenario_path(name), overrides));
  run.metrics = run.session->run();
  return run;
}

// Euclidean norm of the per-joint RMS errors.
inline double rms_norm(const Metrics& m) { return joint_norm(m.joint_error_rms_rad); }

inline double max_final(const Metrics& m) {
  double worst = 0.0;
  for (double e : m.joint_error_final_rad) worst = std::max(worst, e);
  return worst;
}

}  // namespace seabed::testing
