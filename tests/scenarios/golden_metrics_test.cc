// Golden metrics: every shipped scenario (assets/scenarios/*.json) run as
// shipped, its metrics.json compared with tests/data/golden/NAME.json.
//
// Every metric is compared except the machine's own (wall_time_s,
// real_time_factor); a metric missing on either side fails, so a new metric
// comes with regenerated goldens. Strings and booleans must be equal; numbers
// must agree within max(relative * |golden|, absolute), by unit suffix:
//   _rad, _m          5 %, 1e-3 (rad or m)
//   _s                2 %, 0.02 s        (times of events, durations)
//   _N, _Nm           5 %, 0.5 N / 0.05 Nm
//   _m_per_s          5 %, 1e-3 m/s      (impact speeds)
//   _per_s            10 %, 0.05         (drifts, which sit near zero)
//   _N_per_cm2, _J    5 %, 0.05 N/cm2 / 1e-3 J
//   hic15             5 %, 0.5
//   anything else     exact to 1e-9      (counts, flags)
// The tolerances cover rounding moving a stick-slip transition by a period or
// two (the mm-level end states are sensitive to the order of additions,
// docs/paper-reproduction.md); a change of behaviour moves metrics by more.
//
// To regenerate after an intended change: SEABED_UPDATE_GOLDEN=1
// build/tests/scenarios/scenario_tests --gtest_filter='*GoldenMetrics*', then
// review the diff of tests/data/golden/ like code.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/recorder.h"
#include "app/scenario_loader.h"
#include "app/session.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kScenarios = fs::path(SEABED_SOURCE_ROOT) / "assets/scenarios";
const fs::path kGolden = fs::path(SEABED_SOURCE_ROOT) / "tests/data/golden";

std::vector<std::string> shipped_scenarios() {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(kScenarios)) {
    const fs::path& p = e.path();
    if (p.extension() == ".json" && p.filename() != "scenario.schema.json") names.push_back(p.stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

struct Tolerance {
  double relative, absolute;
};

// The leaf's key (without array indices) decides.
Tolerance tolerance_for(const std::string& key) {
  if (ends_with(key, "_m_per_s")) return {0.05, 1e-3};
  if (ends_with(key, "_per_s")) return {0.10, 0.05};
  if (ends_with(key, "_N_per_cm2")) return {0.05, 0.05};
  if (ends_with(key, "_J")) return {0.05, 1e-3};
  if (key == "hic15") return {0.05, 0.5};
  if (ends_with(key, "_rad") || ends_with(key, "_m")) return {0.05, 1e-3};
  if (ends_with(key, "_s")) return {0.02, 0.02};
  if (ends_with(key, "_Nm")) return {0.05, 0.05};
  if (ends_with(key, "_N")) return {0.05, 0.5};
  return {0.0, 1e-9};
}

json comparable(json metrics) {
  metrics.erase("wall_time_s");
  metrics.erase("real_time_factor");
  return metrics;
}

// Compares `actual` with `golden` at `pointer`; `key` is the last object key.
void compare(const json& actual, const json& golden, const std::string& pointer, const std::string& key,
             std::vector<std::string>* problems) {
  if (golden.is_object() && actual.is_object()) {
    for (const auto& [k, v] : golden.items()) {
      if (!actual.contains(k))
        problems->push_back(pointer + "/" + k + ": in the golden file, not in the run");
      else
        compare(actual.at(k), v, pointer + "/" + k, k, problems);
    }
    for (const auto& [k, v] : actual.items())
      if (!golden.contains(k)) problems->push_back(pointer + "/" + k + ": in the run, not in the golden file");
    return;
  }
  if (golden.is_array() && actual.is_array()) {
    if (golden.size() != actual.size()) {
      problems->push_back(pointer + ": " + std::to_string(actual.size()) + " elements, golden " +
                          std::to_string(golden.size()));
      return;
    }
    for (std::size_t i = 0; i < golden.size(); ++i)
      compare(actual[i], golden[i], pointer + "/" + std::to_string(i), key, problems);
    return;
  }
  if (golden.is_number() && actual.is_number()) {
    const double a = actual.get<double>(), g = golden.get<double>();
    const Tolerance t = tolerance_for(key);
    const double allowed = std::max(t.relative * std::abs(g), t.absolute);
    if (!(std::abs(a - g) <= allowed))
      problems->push_back(pointer + ": " + std::to_string(a) + ", golden " + std::to_string(g) + " (allowed +-" +
                          std::to_string(allowed) + ")");
    return;
  }
  if (actual != golden) problems->push_back(pointer + ": " + actual.dump() + ", golden " + golden.dump());
}

class GoldenMetrics : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenMetrics, MatchTheShippedScenarioWithinTheStatedTolerances) {
  const std::string name = GetParam();
  Session session(load_scenario(kScenarios / (name + ".json")));
  const json actual = comparable(metrics_document(session.run()));
  const fs::path golden_file = kGolden / (name + ".json");
  if (std::getenv("SEABED_UPDATE_GOLDEN") != nullptr) {
    fs::create_directories(kGolden);
    std::ofstream(golden_file) << actual.dump(2) << "\n";
    GTEST_SKIP() << "wrote " << golden_file;
  }
  std::ifstream in(golden_file);
  ASSERT_TRUE(in) << "no golden metrics for " << name << ": " << golden_file
                  << " (SEABED_UPDATE_GOLDEN=1, see this file's header)";
  const json golden = json::parse(in);
  std::vector<std::string> problems;
  compare(actual, golden, "", "", &problems);
  std::string all;
  for (const std::string& p : problems) all += "\n  " + p;
  EXPECT_TRUE(problems.empty()) << name << ":" << all;
}

INSTANTIATE_TEST_SUITE_P(Shipped, GoldenMetrics, ::testing::ValuesIn(shipped_scenarios()),
                         [](const ::testing::TestParamInfo<std::string>& param) { return param.param; });

TEST(GoldenTolerance, FollowsTheUnitOfTheMetric) {
  EXPECT_EQ(tolerance_for("contact_force_drift_N_per_s").relative, 0.10);
  EXPECT_EQ(tolerance_for("cartesian_error_final_m").absolute, 1e-3);
  EXPECT_EQ(tolerance_for("mode_entered_s").absolute, 0.02);
  EXPECT_EQ(tolerance_for("max_true_force_N").absolute, 0.5);
  EXPECT_EQ(tolerance_for("impact_speed_m_per_s").relative, 0.05);
  EXPECT_EQ(tolerance_for("peak_pressure_N_per_cm2").absolute, 0.05);
  EXPECT_EQ(tolerance_for("energy_J").absolute, 1e-3);
  EXPECT_EQ(tolerance_for("contact_mode_entries").relative, 0.0);
  std::vector<std::string> problems;
  compare(json{{"a_N", 10.6}}, json{{"a_N", 10.0}}, "", "", &problems);
  EXPECT_EQ(problems.size(), 1u) << "0.6 N off at 10 N is beyond 5 % and 0.5 N";
  problems.clear();
  compare(json{{"a_N", 10.4}, {"b", "x"}}, json{{"a_N", 10.0}, {"b", "x"}}, "", "", &problems);
  EXPECT_TRUE(problems.empty());
  compare(json{{"a_N", 10.0}}, json{{"a_N", 10.0}, {"c", 1}}, "", "", &problems);
  EXPECT_EQ(problems.size(), 1u) << "a metric missing from the run fails";
}

}  // namespace
}  // namespace seabed
