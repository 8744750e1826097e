#include "golden_comparator.h"

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace seabed::testing {
namespace {

using nlohmann::json;

struct Rule {
  const char* pattern;
  double relative, absolute;
  const char* meaning;
};

// The table of golden_comparator.h, in its order.
constexpr Rule kRules[] = {
    {"hic*", 0.02, 1e-6, "a head injury criterion"},
    {"*_m_per_s", 0.02, 5e-4, "a speed"},
    {"*_N_per_s", 0.05, 1e-4, "the drift of a force"},
    {"*_Nm_per_s", 0.05, 1e-5, "the drift of a torque"},
    {"*_rad_per_s", 0.02, 1e-4, "a joint velocity"},
    {"*_per_s", 0.05, 1e-5, "a relative drift"},
    {"*delay_s", 0.0, 0.25e-3, "a delay, in whole control periods"},
    {"*at_torque_limit_s", 0.02, 0.25e-3, "a time at a torque limit, in whole control periods"},
    {"time_*_s", 0.02, 0.5e-3, "an accumulated duration"},
    {"*duration_s", 0.02, 0.5e-3, "an accumulated duration"},
    {"*_s", 0.0, 1.5e-3, "the time of an event"},
    {"*_N_per_cm2", 0.03, 0.01, "a pressure"},
    {"*_N", 0.03, 0.05, "a force"},
    {"*_Nm", 0.03, 0.005, "a torque"},
    {"*_J", 0.03, 1e-6, "an energy"},
    {"*_kg", 0.02, 1e-3, "a mass"},
    {"*_Hz", 0.02, 0.01, "a frequency"},
    {"*_m", 0.05, 1e-6, "a length or a position error"},
    {"*_rad", 0.05, 1e-6, "an angle or a joint error"},
    {"*_deg", 0.05, 5e-5, "an angle in degrees"},
    {"*_error", 0.05, 1e-4, "a relative error (of a force against a model)"},
    {"*_deficit", 0.05, 1e-4, "a relative deficit"},
    {"*rate*", 0.02, 1e-3, "a time rate (trajectory time per control time)"},
    {"*_ratio", 0.02, 1e-5, "a ratio (a joint's velocity to its URDF limit)"},
};

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

std::string signed_number(double v) { return (v >= 0.0 ? "+" : "") + number(v); }

// The key a member's rule comes from: its own, or, when that matches no rule
// (a map keyed by names), its object's.
std::string member_key(const std::string& key, const std::string& object_key) {
  const auto matched = [](const std::string& k) {
    for (const Rule& r : kRules)
      if (::fnmatch(r.pattern, k.c_str(), 0) == 0) return true;
    return false;
  };
  return matched(key) || object_key.empty() ? key : object_key;
}

void compare(const json& actual, const json& golden, const std::string& pointer, const std::string& key,
             std::vector<std::string>* problems) {
  if (golden.is_object() && actual.is_object()) {
    for (const auto& [k, v] : golden.items()) {
      if (golden_ignores(k)) continue;
      if (!actual.contains(k))
        problems->push_back(pointer + "/" + k + ": in the golden file, not in the run (golden " + v.dump() + ")");
      else
        compare(actual.at(k), v, pointer + "/" + k, member_key(k, key), problems);
    }
    for (const auto& [k, v] : actual.items())
      if (!golden_ignores(k) && !golden.contains(k))
        problems->push_back(pointer + "/" + k + ": in the run, not in the golden file (run " + v.dump() + ")");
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
  // Booleans are not numbers here: nlohmann's is_number() is false for them.
  if (golden.is_number() && actual.is_number()) {
    const double a = actual.get<double>(), g = golden.get<double>();
    const GoldenTolerance t = golden_tolerance_for(key);
    const double allowed = t.allowed(g);
    if (std::abs(a - g) <= allowed) return;
    std::string moved = "moved " + signed_number(a - g);
    if (g != 0.0) moved += " (" + signed_number(100.0 * (a - g) / std::abs(g)) + " %)";
    std::string rule = "rule " + t.rule + ", " + t.meaning + ": ";
    rule += t.relative > 0.0 ? number(100.0 * t.relative) + " % or " + number(t.absolute) : "exact to " + number(t.absolute);
    problems->push_back(pointer + ": " + number(a) + " (golden " + number(g) + "): " + moved + ", allowed +-" +
                        number(allowed) + " (" + rule + ")");
    return;
  }
  if (actual != golden) problems->push_back(pointer + ": " + actual.dump() + " (golden " + golden.dump() + ")");
}

}  // namespace

double GoldenTolerance::allowed(double golden) const { return std::max(relative * std::abs(golden), absolute); }

GoldenTolerance golden_tolerance_for(const std::string& key) {
  for (const Rule& r : kRules)
    if (::fnmatch(r.pattern, key.c_str(), 0) == 0) return {r.relative, r.absolute, r.pattern, r.meaning};
  return {0.0, 1e-9, "*", "a count, flag or index"};
}

bool golden_ignores(const std::string& key) { return key == "wall_time_s" || key == "real_time_factor"; }

std::vector<std::string> compare_with_golden(const json& actual, const json& golden) {
  std::vector<std::string> problems;
  compare(actual, golden, "", "", &problems);
  return problems;
}

bool safety_relevant(const std::string& pointer, const std::string& key) {
  for (const char* object : {"/safety/", "/detection/", "/contact/", "/supervisor/", "/limits/"})
    if (pointer.rfind(object, 0) == 0) return true;
  for (const char* unit : {"*_N", "*_N_per_cm2", "*_J", "*_m_per_s", "hic*", "*_N_per_s"})
    if (::fnmatch(unit, key.c_str(), 0) == 0) return true;
  return false;
}

}  // namespace seabed::testing
