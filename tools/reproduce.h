#pragma once
// The parts of tools/reproduce.cc that judge and print without running a
// scenario: the rows of the claims table of docs/paper-reproduction.md, when
// a stop point of the payload lift was due and when its gate opened, the
// lift's claim and its text, and the observer's table.
// tests/tools/reproduce_test.cc checks them on hand-built inputs.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "app/text_format.h"
#include "control/trajectory.h"

namespace seabed::reproduction {

struct Claim {
  std::string claim;
  std::string measured;
  bool pass = false;
};

// "| 1 | CLAIM | MEASURED | yes |" a claim, numbered from 1; "**no**" where
// it does not reproduce.
inline std::string claim_rows(const std::vector<Claim>& claims) {
  std::string rows;
  for (std::size_t k = 0; k < claims.size(); ++k)
    rows += "| " + std::to_string(k + 1) + " | " + claims[k].claim + " | " + claims[k].measured + " | " +
            (claims[k].pass ? "yes" : "**no**") + " |\n";
  return rows;
}

// A stop point of a run: when its gate opened (-1: never), when it was due
// and when it was planned. A stop point is due its segment's duration after
// the gate before it opened (and that one's dwell), not at its planned time
// with no waiting; -1: never due (a gate before it never opened).
struct StopGate {
  double reached_s = -1.0, due_s = -1.0, planned_s = 0.0;
};

// The stop point `name` among `waypoints`, whose stop points ran as
// `stop_points` (one record per stop point, in order); all -1 and a planned
// time of 0 when there is none of that name.
inline StopGate stop_gate(const std::vector<Waypoint>& waypoints, const std::vector<StopPointRecord>& stop_points,
                          const std::string& name) {
  double start_s = 0.0;  // of the segment, as it ran; -1: never began
  std::size_t stop = 0;
  for (const Waypoint& w : waypoints) {
    const double end_s = start_s < 0.0 ? -1.0 : start_s + w.duration_s;
    if (!w.stop) {
      start_s = end_s < 0.0 ? -1.0 : end_s + w.dwell_s;
      continue;
    }
    const StopPointRecord& record = stop_points.at(stop++);
    if (w.name == name) return StopGate{record.reached_s, end_s, record.planned_s};
    start_s = end_s < 0.0 || record.reached_s < 0.0 ? -1.0 : std::max(end_s, record.reached_s) + w.dwell_s;
  }
  return StopGate{};
}

// "grasp 3.61 s (planned 3.30, due 3.40); " a stop point: when its gate
// opened ("never"), its planned time, and its due time where that differs.
inline std::string stop_gate_text(const std::string& name, const StopGate& g) {
  const auto at = [](double t_s) { return t_s < 0.0 ? std::string("never") : printf_string("%.2f s", t_s); };
  return printf_string("%s %s (planned %.2f", name.c_str(), at(g.reached_s).c_str(), g.planned_s) +
         (g.due_s < 0.0                           ? std::string(", never due")
          : std::abs(g.due_s - g.planned_s) > 1e-9 ? printf_string(", due %.2f", g.due_s)
                                                  : std::string()) +
         "); ";
}

// Claim 7 (payload lift): the extended controller reaches the top by its due
// time + 0.5 s and the release point at all; the basic one reaches the top
// later after its due time than the extended one, or never.
inline bool lift_claim_holds(const StopGate& top, const StopGate& release, const StopGate& basic_top) {
  return top.reached_s >= 0 && top.reached_s <= top.due_s + 0.5 && release.reached_s >= 0 &&
         (basic_top.reached_s < 0 || basic_top.reached_s - basic_top.due_s > top.reached_s - top.due_s);
}

// "| nominal | 3.2 |" a model error and its largest force estimate [N].
inline std::string false_force_rows(const std::vector<std::pair<std::string, double>>& forces) {
  std::string rows;
  for (const auto& [name, force] : forces) rows += "| " + name + " | " + printf_string("%.1f", force) + " |\n";
  return rows;
}

}  // namespace seabed::reproduction
