#include "app/bench_command.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include <unistd.h>

#include "app/recorder.h"
#include "app/scenario_loader.h"
#include "app/session.h"
#include "app/text_format.h"
#include "description/input_error.h"
#include "description/resources.h"

namespace seabed {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// One full run as `seabed run` does it, timed by part: the session's
// construction, the loop (with the per-part timers of StepTimes), the
// metrics (Session::finish) and the four output files, written into a
// temporary folder that is removed again. `torques` gets the joint torques
// the plant applied to the links in each period (the spring torques of its
// last substep), for the bare-Bullet replay.
struct LoopRun {
  double setup_s = 0.0, loop_s = 0.0, metrics_s = 0.0, output_s = 0.0;
  StepTimes times;
  int periods = 0;
  long free_periods = 0;  // at free_substeps (physics.adaptive_substeps)
};

// `substeps` gets each period's physics steps (they vary with adaptive substeps).
LoopRun time_loop(const Scenario& scenario, std::vector<JointVector>* torques, std::vector<int>* substeps) {
  LoopRun run;
  torques->clear();
  substeps->clear();
  torques->reserve(static_cast<std::size_t>(scenario.duration_s / scenario.control_period_s) + 2);
  Clock::time_point start = Clock::now();
  Session session(scenario);
  run.setup_s = seconds_since(start);
  session.set_times(&run.times);
  start = Clock::now();
  while (!session.over()) {
    session.step();
    torques->push_back(session.plant().truth().tau_joint_Nm);
    substeps->push_back(session.plant().last_period_substeps());
  }
  run.loop_s = seconds_since(start);
  session.set_times(nullptr);
  run.periods = static_cast<int>(torques->size());
  run.free_periods = session.plant().free_periods();
  start = Clock::now();
  const Metrics& metrics = session.finish();
  run.metrics_s = seconds_since(start);
  RunRecord record;
  record.scenario = &session.scenario();
  record.metrics = &metrics;
  record.samples = &session.samples();
  record.tracks = &session.safety_record();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("seabed-bench-" + std::to_string(::getpid()));
  start = Clock::now();
  write_run_files(record, dir, 1);
  run.output_s = seconds_since(start);
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  return run;
}

// Bullet alone on a fresh copy of the same world, each period's torques held
// over as many substeps as the loop ran in that period.
double time_bare(const Scenario& scenario, const std::vector<JointVector>& torques,
                 const std::vector<int>& substeps) {
  Session session(scenario);
  World& world = session.plant().world();
  const Clock::time_point start = Clock::now();
  for (std::size_t k = 0; k < torques.size(); ++k) {
    const JointVector& tau = torques[k];
    const double dt = session.plant().config().control_period_s / substeps[k];
    for (int s = 0; s < substeps[k]; ++s) {
      world.add_joint_torques(tau);
      world.step(dt);
    }
  }
  return seconds_since(start);
}

// `runs` whole sessions on `jobs` worker threads.
double time_sweep(const Scenario& scenario, int runs, int jobs) {
  std::atomic<int> next{0};
  const Clock::time_point start = Clock::now();
  std::vector<std::thread> workers;
  for (int j = 0; j < jobs; ++j) {
    workers.emplace_back([&] {
      while (next.fetch_add(1) < runs) {
        Session session(scenario);
        session.run();
      }
    });
  }
  for (std::thread& w : workers) w.join();
  return seconds_since(start);
}

const char* verdict(double value, double target) { return value >= target ? "meets" : "below"; }

double per_period_us(double seconds, int periods) { return periods > 0 ? seconds / periods * 1e6 : 0.0; }

}  // namespace

nlohmann::json BenchFigures::to_json() const {
  return {{"scenario", scenario},
          {"periods", periods},
          {"substeps", substeps},
          {"adaptive_substeps", adaptive_substeps},
          {"free_periods", free_periods},
          {"control_period_s", control_period_s},
          {"loop_us_per_period", loop_us_per_period},
          {"parts_us_per_period",
           {{"bullet", bullet_us_per_period},
            {"drives", drives_us_per_period},
            {"controller", controller_us_per_period},
            {"supervisor", supervisor_us_per_period},
            {"recorder", recorder_us_per_period},
            {"other", other_us_per_period}}},
          {"loop_efficiency", loop_efficiency},
          {"plant_share", plant_share},
          {"bare_us_per_period", bare_us_per_period},
          {"bare_over_loop", bare_over_loop},
          {"real_time_factor", real_time_factor},
          {"setup_ms", setup_ms},
          {"metrics_ms", metrics_ms},
          {"output_ms", output_ms},
          {"run_real_time_factor", run_real_time_factor},
          {"sweep_runs", sweep_runs},
          {"sweep_1_job_s", sweep_1_job_s},
          {"sweep_2_jobs_s", sweep_2_jobs_s},
          {"sweep_scaling", sweep_scaling},
          {"sweep_runs_per_core_s_1_job", sweep_runs_per_core_s_1_job},
          {"sweep_runs_per_core_s_2_jobs", sweep_runs_per_core_s_2_jobs},
          {"hardware_threads", hardware_threads},
          {"targets", {{"loop_efficiency", 0.8}, {"real_time_factor", 50.0}, {"sweep_scaling", 1.8}}}};
}

std::string BenchFigures::to_text() const {
  std::string t = printf_string("seabed bench: %s, %d control periods of %.3g ms, %d substeps, %u hardware threads\n",
                                scenario.c_str(), periods, control_period_s * 1e3, substeps, hardware_threads);
  if (adaptive_substeps)
    t += printf_string("  adaptive substeps: %ld of the %d periods at the free count\n", free_periods, periods);
  t += printf_string("  %-34s %10.1f us\n", "full loop per period", loop_us_per_period);
  const std::pair<const char*, double> parts[] = {{"Bullet (World::step)", bullet_us_per_period},
                                                  {"drives, sensors, checks", drives_us_per_period},
                                                  {"controller and trajectory", controller_us_per_period},
                                                  {"supervisor", supervisor_us_per_period},
                                                  {"recorder", recorder_us_per_period},
                                                  {"other (events, timers)", other_us_per_period}};
  for (const auto& [name, us] : parts)
    t += printf_string("    %-32s %10.2f us  %5.1f %%\n", name, us,
                       loop_us_per_period > 0.0 ? 100.0 * us / loop_us_per_period : 0.0);
  t += printf_string("  %-34s %10.3f     (target >= 0.8: %s)\n", "loop_efficiency (Bullet / loop)", loop_efficiency,
                     verdict(loop_efficiency, 0.8));
  t += printf_string("  %-34s %10.3f\n", "plant_share (Plant::step / loop)", plant_share);
  t += printf_string("  %-34s %10.1f us  (bare / loop %.3f)\n", "bare Bullet per period, replayed", bare_us_per_period,
                     bare_over_loop);
  t += printf_string("  %-34s %10.1f x   (target >= 50: %s)\n", "real_time_factor (loop)", real_time_factor,
                     verdict(real_time_factor, 50.0));
  t += printf_string("  %-34s %10.1f ms setup, %.1f ms metrics, %.1f ms output files\n", "outside the loop", setup_ms,
                     metrics_ms, output_ms);
  t += printf_string("  %-34s %10.1f x\n", "run_real_time_factor (with those)", run_real_time_factor);
  if (sweep_runs > 0) {
    t += printf_string("  %-34s %10.2f s / %.2f s for %d runs\n", "sweep, 1 job / 2 jobs", sweep_1_job_s,
                       sweep_2_jobs_s, sweep_runs);
    t += printf_string("  %-34s %10.2f / %.2f\n", "runs per core-second, 1 / 2 jobs", sweep_runs_per_core_s_1_job,
                       sweep_runs_per_core_s_2_jobs);
    t += printf_string("  %-34s %10.2f x   (target >= 1.8: %s)\n", "sweep_scaling (2 jobs)", sweep_scaling,
                       verdict(sweep_scaling, 1.8));
  }
  return t;
}

BenchFigures measure_bench(const BenchOptions& options) {
  if (options.repeats < 1) throw InputError("", "--repeats", "expected at least 1");
  if (options.sweep_runs < 0) throw InputError("", "--sweep-runs", "expected 0 or more");
  const std::filesystem::path file =
      options.scenario.empty() ? resource_root() / "assets/scenarios/table_contact.json"
                               : options.scenario;
  const Scenario scenario = load_scenario(file, options.overrides);

  BenchFigures f;
  f.scenario = scenario.name;
  f.substeps = scenario.substeps;
  f.control_period_s = scenario.control_period_s;
  f.hardware_threads = std::thread::hardware_concurrency();
  std::vector<LoopRun> runs;
  std::vector<double> bare_s;
  std::vector<JointVector> torques;
  std::vector<int> substeps;
  for (int r = 0; r < options.repeats; ++r) {
    runs.push_back(time_loop(scenario, &torques, &substeps));
    bare_s.push_back(time_bare(scenario, torques, substeps));
  }
  f.periods = runs.front().periods;
  f.adaptive_substeps = scenario.adaptive_substeps;
  f.free_periods = runs.front().free_periods;
  if (f.periods == 0) throw InputError(file.string(), "/duration_s", "expected at least one control period");
  // The repeat of median loop time, all its parts from that one run.
  std::sort(runs.begin(), runs.end(), [](const LoopRun& a, const LoopRun& b) { return a.loop_s < b.loop_s; });
  const LoopRun& run = runs[runs.size() / 2];
  const StepTimes& t = run.times;
  f.loop_us_per_period = per_period_us(run.loop_s, f.periods);
  f.bullet_us_per_period = per_period_us(t.plant.bullet_s, f.periods);
  f.drives_us_per_period = per_period_us(t.plant.step_s - t.plant.bullet_s, f.periods);
  f.controller_us_per_period = per_period_us(t.controller_s, f.periods);
  f.supervisor_us_per_period = per_period_us(t.supervisor_s, f.periods);
  f.recorder_us_per_period = per_period_us(t.recorder_s, f.periods);
  f.other_us_per_period = f.loop_us_per_period - f.bullet_us_per_period - f.drives_us_per_period -
                          f.controller_us_per_period - f.supervisor_us_per_period - f.recorder_us_per_period;
  f.loop_efficiency = t.plant.bullet_s / run.loop_s;
  f.plant_share = t.plant.step_s / run.loop_s;
  f.bare_us_per_period = median(bare_s) / f.periods * 1e6;
  f.bare_over_loop = f.bare_us_per_period / f.loop_us_per_period;
  const double simulated_s = f.periods * scenario.control_period_s;
  f.real_time_factor = simulated_s / run.loop_s;
  f.setup_ms = run.setup_s * 1e3;
  f.metrics_ms = run.metrics_s * 1e3;
  f.output_ms = run.output_s * 1e3;
  f.run_real_time_factor = simulated_s / (run.setup_s + run.loop_s + run.metrics_s + run.output_s);
  if (options.sweep_runs > 0) {
    f.sweep_runs = options.sweep_runs;
    f.sweep_1_job_s = time_sweep(scenario, options.sweep_runs, 1);
    f.sweep_2_jobs_s = time_sweep(scenario, options.sweep_runs, 2);
    f.sweep_scaling = f.sweep_1_job_s / f.sweep_2_jobs_s;
    f.sweep_runs_per_core_s_1_job = options.sweep_runs / f.sweep_1_job_s;
    f.sweep_runs_per_core_s_2_jobs = options.sweep_runs / (2.0 * f.sweep_2_jobs_s);
  }
  return f;
}

int bench_command(const BenchOptions& options) {
  const BenchFigures figures = measure_bench(options);
  if (options.json)
    std::printf("%s\n", figures.to_json().dump(2).c_str());
  else
    std::printf("%s", figures.to_text().c_str());
  return 0;
}

}  // namespace seabed
