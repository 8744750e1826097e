#pragma once
// `seabed bench`: the performance figures of docs/performance.md for one
// scenario (default assets/scenarios/table_contact.json, the arm pressing on a
// table), measured in one process:
//   loop_us_per_period  the full loop per control period: plant (drives,
//                       Bullet, sensors), trajectory, extended controller with
//                       its observers, supervisor and the session's recorder;
//   bare_us_per_period  Bullet alone stepping the same world with the same
//                       substeps, replaying the joint torques the loop's plant
//                       produced (so it meets the same contacts);
//   loop_efficiency     bare / loop (periods per second of the loop over those
//                       of bare Bullet; target >= 0.8);
//   real_time_factor    simulated over wall time of the loop (target >= 50);
//   sweep_scaling       wall time of `runs` sessions on one worker thread over
//                       the same on two, one session per run as `seabed sweep`
//                       runs them (target >= 1.8 on 2 cores).
// Bare Bullet and the loop alternate `repeats` times; the figures are medians.
// The figures are measurements of this machine, never pass/fail: the exit code
// is 0 unless the input is bad (2).

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace seabed {

struct BenchOptions {
  std::filesystem::path scenario;        // empty: assets/scenarios/table_contact.json
  std::vector<std::string> overrides;    // --set path=value
  int repeats = 3;
  int sweep_runs = 4;                    // 0: no sweep figure
  bool json = false;
};

struct BenchFigures {
  std::string scenario;
  int periods = 0;                       // control periods per run
  int substeps = 0;
  double control_period_s = 0.0;
  double bare_us_per_period = 0.0;
  double loop_us_per_period = 0.0;
  double loop_efficiency = 0.0;
  double real_time_factor = 0.0;
  int sweep_runs = 0;
  double sweep_1_job_s = 0.0;
  double sweep_2_jobs_s = 0.0;
  double sweep_scaling = 0.0;
  unsigned hardware_threads = 0;

  nlohmann::json to_json() const;
  std::string to_text() const;
};

// Measures; throws InputError for a bad scenario or override.
BenchFigures measure_bench(const BenchOptions& options);

// The command: prints the text table or (with json) one JSON object; returns 0.
int bench_command(const BenchOptions& options);

}  // namespace seabed
