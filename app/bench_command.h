#pragma once
// `seabed bench`: the performance figures of docs/performance.md for one
// scenario (default assets/scenarios/table_contact.json, the arm pressing on a
// table), measured in one process:
//   loop_us_per_period  the full loop per control period: plant (drives,
//                       Bullet, sensors), trajectory, extended controller with
//                       its observers, supervisor and the session's recorder;
//   parts_us_per_period the same loop by part, from steady-clock timers in the
//                       same run (Session::set_times): bullet, drives,
//                       controller, supervisor, recorder, other;
//   loop_efficiency     Bullet's time inside the loop over the loop's time,
//                       same run (target >= 0.8); plant_share likewise for
//                       the whole Plant::step;
//   bare_us_per_period  Bullet alone stepping a fresh copy of the world with
//                       the same substeps per period, replaying the joint torques the
//                       loop's plant produced open-loop: it follows another
//                       trajectory and contact state, so bare_over_loop is
//                       only a comparison, not the efficiency;
//   real_time_factor    simulated over wall time of the loop (target >= 50);
//   setup_ms, metrics_ms, output_ms: the session's construction, the metrics
//                       and the four files of `seabed run` (written to a
//                       temporary folder), outside the loop; and
//                       run_real_time_factor over all of these;
//   sweep_scaling       wall time of `runs` sessions on one worker thread over
//                       the same on two, one session per run as `seabed sweep`
//                       runs them (target >= 1.8 on 2 cores); runs per
//                       core-second for each.
// Bare Bullet and the loop alternate `repeats` times; the loop's figures come
// from the repeat of median loop time, bare Bullet's is the median.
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
  bool adaptive_substeps = false;         // physics.adaptive_substeps
  long free_periods = 0;                  // periods run at free_substeps (first repeat)
  double control_period_s = 0.0;
  double loop_us_per_period = 0.0;
  // The loop's parts, from timers in the same run (they add up to the loop).
  double bullet_us_per_period = 0.0;      // World::step: Bullet and the contact read-out
  double drives_us_per_period = 0.0;      // the rest of Plant::step
  double controller_us_per_period = 0.0;
  double supervisor_us_per_period = 0.0;
  double recorder_us_per_period = 0.0;
  double other_us_per_period = 0.0;       // events, pushes, the loop itself, the timers
  double loop_efficiency = 0.0;           // Bullet's time over the loop's, same run
  double plant_share = 0.0;               // Plant::step's time over the loop's
  double bare_us_per_period = 0.0;
  double bare_over_loop = 0.0;            // the replayed comparison
  double real_time_factor = 0.0;          // simulated over the loop's wall time
  double setup_ms = 0.0;                  // the Session's construction
  double metrics_ms = 0.0;                // Session::finish
  double output_ms = 0.0;                 // write_run_files: the four files
  double run_real_time_factor = 0.0;      // simulated over setup, loop, metrics and output
  int sweep_runs = 0;
  double sweep_1_job_s = 0.0;
  double sweep_2_jobs_s = 0.0;
  double sweep_scaling = 0.0;
  double sweep_runs_per_core_s_1_job = 0.0;
  double sweep_runs_per_core_s_2_jobs = 0.0;
  unsigned hardware_threads = 0;

  nlohmann::json to_json() const;
  std::string to_text() const;
};

// Measures; throws InputError for a bad scenario or override.
BenchFigures measure_bench(const BenchOptions& options);

// The command: prints the text table or (with json) one JSON object; returns 0.
int bench_command(const BenchOptions& options);

}  // namespace seabed
