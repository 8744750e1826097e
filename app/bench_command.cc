#include "app/bench_command.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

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

// One full run; `torques` gets the joint torques the plant applied to the
// links in each period (the spring torques of its last substep).
double time_loop(const Scenario& scenario, std::vector<JointVector>* torques, int* periods) {
  Session session(scenario);
  torques->clear();
  torques->reserve(static_cast<std::size_t>(scenario.duration_s / scenario.control_period_s) + 2);
  const Clock::time_point start = Clock::now();
  while (!session.over()) {
    session.step();
    torques->push_back(session.plant().truth().tau_joint_Nm);
  }
  const double wall_s = seconds_since(start);
  *periods = static_cast<int>(torques->size());
  return wall_s;
}

// Bullet alone on a fresh copy of the same world, each period's torques held
// over its substeps.
double time_bare(const Scenario& scenario, const std::vector<JointVector>& torques) {
  Session session(scenario);
  World& world = session.plant().world();
  const int substeps = session.plant().config().substeps;
  const double dt = session.plant().config().control_period_s / substeps;
  const Clock::time_point start = Clock::now();
  for (const JointVector& tau : torques) {
    for (int s = 0; s < substeps; ++s) {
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

}  // namespace

nlohmann::json BenchFigures::to_json() const {
  return {{"scenario", scenario},
          {"periods", periods},
          {"substeps", substeps},
          {"control_period_s", control_period_s},
          {"bare_us_per_period", bare_us_per_period},
          {"loop_us_per_period", loop_us_per_period},
          {"loop_efficiency", loop_efficiency},
          {"real_time_factor", real_time_factor},
          {"sweep_runs", sweep_runs},
          {"sweep_1_job_s", sweep_1_job_s},
          {"sweep_2_jobs_s", sweep_2_jobs_s},
          {"sweep_scaling", sweep_scaling},
          {"hardware_threads", hardware_threads},
          {"targets", {{"loop_efficiency", 0.8}, {"real_time_factor", 50.0}, {"sweep_scaling", 1.8}}}};
}

std::string BenchFigures::to_text() const {
  std::string t = printf_string("seabed bench: %s, %d control periods of %.3g ms, %d substeps, %u hardware threads\n",
                                scenario.c_str(), periods, control_period_s * 1e3, substeps, hardware_threads);
  t += printf_string("  %-34s %10.1f us\n", "bare Bullet per period", bare_us_per_period);
  t += printf_string("  %-34s %10.1f us\n", "full loop per period", loop_us_per_period);
  t += printf_string("  %-34s %10.3f     (target >= 0.8: %s)\n", "loop_efficiency (bare / loop)", loop_efficiency,
                     verdict(loop_efficiency, 0.8));
  t += printf_string("  %-34s %10.1f x   (target >= 50: %s)\n", "real_time_factor", real_time_factor,
                     verdict(real_time_factor, 50.0));
  if (sweep_runs > 0) {
    t += printf_string("  %-34s %10.2f s / %.2f s for %d runs\n", "sweep, 1 job / 2 jobs", sweep_1_job_s,
                       sweep_2_jobs_s, sweep_runs);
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
  std::vector<double> loop_s, bare_s;
  std::vector<JointVector> torques;
  for (int r = 0; r < options.repeats; ++r) {
    loop_s.push_back(time_loop(scenario, &torques, &f.periods));
    bare_s.push_back(time_bare(scenario, torques));
  }
  if (f.periods == 0) throw InputError(file.string(), "/duration_s", "expected at least one control period");
  f.loop_us_per_period = median(loop_s) / f.periods * 1e6;
  f.bare_us_per_period = median(bare_s) / f.periods * 1e6;
  f.loop_efficiency = f.bare_us_per_period / f.loop_us_per_period;
  f.real_time_factor = f.periods * scenario.control_period_s / median(loop_s);
  if (options.sweep_runs > 0) {
    f.sweep_runs = options.sweep_runs;
    f.sweep_1_job_s = time_sweep(scenario, options.sweep_runs, 1);
    f.sweep_2_jobs_s = time_sweep(scenario, options.sweep_runs, 2);
    f.sweep_scaling = f.sweep_1_job_s / f.sweep_2_jobs_s;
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
