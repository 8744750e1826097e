// seabed: the command line (docs/scenarios.md). `hold` steps the plant
// headless with the motors holding a fixed torque (or braked) and prints a
// summary; `validate` checks a scenario file without running it; `run` runs a
// scenario headless and writes its metrics, time series, JUnit file and report
// (app/run_command.h); `bench` measures the performance figures
// (app/bench_command.h).
//
// Exit codes: 0 success, 1 a run failed (an expectation, a verdict rule of
// docs/safety.md, or the run diverged; for a sweep, one of its runs),
// 2 bad input (the message, naming the file, the field and what was wrong, on
// stderr), 130 a run stopped by SIGINT or SIGTERM (what it recorded is written).

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <numbers>

#include "app/bench_command.h"
#include "app/output_file.h"
#include "app/run_command.h"
#include "app/scenario_loader.h"
#include "app/sweep.h"
#include "app/text_format.h"
#include "description/input_error.h"
#include "description/resources.h"
#include "engine/plant.h"
#include "web/serve_command.h"

namespace {

struct HoldOptions {
  std::string robot = (seabed::resource_root() / seabed::kDefaultRobotPath).string();
  double duration_s = 5.0;
  int substeps = seabed::PlantConfig{}.substeps;
  std::vector<double> q_deg = {0.0, 45.0, 60.0, 30.0};
  bool brake = false;
  bool table = true;
};

int run_hold(const HoldOptions& options) {
  using namespace seabed;
  const RobotDescription robot = load_robot_description(options.robot);
  if (static_cast<int>(options.q_deg.size()) != robot.dof())
    throw InputError("", "--q-deg", "expected " + std::to_string(robot.dof()) + " joint angles");
  PlantConfig config;
  config.substeps = options.substeps;
  config.initial_q_rad.resize(robot.dof());
  for (int i = 0; i < robot.dof(); ++i)
    config.initial_q_rad(i) = options.q_deg[i] * std::numbers::pi / 180.0;
  config.drive_mode = options.brake ? DriveMode::kLocked : DriveMode::kTorque;
  if (options.table) {
    ObstacleSpec table;
    table.name = "table";
    table.box_size_m = Eigen::Vector3d(0.8, 1.2, 0.05);
    table.pose.translation() = Eigen::Vector3d(0.65, 0.0, -0.025);
    config.obstacles.push_back(table);
  }
  Plant plant(robot, config);
  // Hold: each motor delivers the torque that balances its spring at the start.
  MotorCommand command;
  command.motor_torque_Nm = plant.truth().tau_el_Nm.cwiseQuotient(robot.reduction());
  const Eigen::Vector3d tool_start = plant.truth().tool_pose.translation();
  // Zero periods would print a summary of nothing.
  if (!(options.duration_s >= config.control_period_s))
    throw InputError("", "--duration",
                     printf_string("expected at least one control period (%g s), got %g s", config.control_period_s,
                                   options.duration_s));
  const int periods = static_cast<int>(options.duration_s / config.control_period_s + 0.5);
  const auto wall_start = std::chrono::steady_clock::now();
  double max_contact_N = 0.0;
  for (int k = 0; k < periods && plant.step(command); ++k) {
    double total = 0.0;
    for (const ContactPoint& c : plant.truth().contacts) total += c.normal_force_N;
    max_contact_N = std::max(max_contact_N, total);
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const GroundTruth& truth = plant.truth();
  std::printf("seabed hold: %s, %d substeps of %.0f us, %s\n", robot.name.c_str(), config.substeps,
              1e6 * config.control_period_s / config.substeps,
              options.brake ? "motors braked" : "motors holding their start torque");
  std::printf("  %-8s %12s %12s %14s %12s\n", "joint", "q [deg]", "theta_j [deg]",
              "deflection[deg]", "tau_el [Nm]");
  for (int i = 0; i < robot.dof(); ++i) {
    const double to_deg = 180.0 / std::numbers::pi;
    std::printf("  %-8s %12.3f %12.3f %14.3f %12.3f\n", robot.joints[i].name.c_str(),
                truth.q_rad(i) * to_deg, truth.theta_j_rad(i) * to_deg,
                (truth.q_rad(i) - truth.theta_j_rad(i)) * to_deg, truth.tau_el_Nm(i));
  }
  const Eigen::Vector3d tool = truth.tool_pose.translation();
  std::printf("  tool at (%.4f, %.4f, %.4f) m, moved %.2f mm; max contact force %.2f N\n", tool.x(),
              tool.y(), tool.z(), 1e3 * (tool - tool_start).norm(), max_contact_N);
  std::printf("  simulated %.3f s in %.3f s wall time: %.1fx real time\n", truth.time_s, wall_s,
              truth.time_s / wall_s);
  if (plant.status().diverged) {
    std::printf("  %s\n", plant.status().reason.c_str());
    return 1;
  }
  return 0;
}

struct ValidateOptions {
  std::string file;
  std::vector<std::string> overrides;
};

int run_validate(const ValidateOptions& options) {
  if (seabed::is_sweep_file(options.file)) {
    if (!options.overrides.empty())
      throw seabed::InputError(options.file, "--set", "a sweep takes its overrides from the file");
    const seabed::SweepSpec sweep = seabed::load_sweep(options.file);
    seabed::check_sweep_runs(sweep);
    std::printf("%s: valid sweep of %zu runs (%s) over %s\n", options.file.c_str(), sweep.values.size(),
                sweep.kind.c_str(), sweep.scenario.string().c_str());
    return 0;
  }
  const seabed::Scenario scenario = seabed::load_scenario(options.file, options.overrides);
  std::printf("%s: valid scenario '%s'\n", options.file.c_str(), scenario.name.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"seabed: a series-elastic arm testbed (Bullet, BioRob X5)"};
  const std::vector<std::string> controller_names(std::begin(seabed::kControllerKindNames),
                                                  std::end(seabed::kControllerKindNames));
  app.require_subcommand(1);
  app.set_version_flag("--version", [] {
    std::string data;
    try {
      data = seabed::resource_root().string();
    } catch (const seabed::InputError& error) {
      data = error.what();
    }
    return std::string("seabed ") + seabed::seabed_version() + " (data folder: " + data + ")";
  });
  HoldOptions hold;
  CLI::App* hold_cmd = app.add_subcommand("hold", "Step the arm headless holding its start torque and print a summary");
  hold_cmd->add_option("--robot", hold.robot, "URDF of the robot (drive data beside it)");
  hold_cmd->add_option("--duration", hold.duration_s, "Simulated time [s]")->check(CLI::Range(0.0, 3600.0));
  hold_cmd->add_option("--substeps", hold.substeps, "Physics steps per 1 ms control period")->check(CLI::Range(1, 64));
  hold_cmd->add_option("--q-deg", hold.q_deg, "Start pose, one angle per joint [deg]")->expected(1, 8);
  hold_cmd->add_flag("--brake", hold.brake, "Brake the motors instead of holding torque");
  hold_cmd->add_flag("!--no-table", hold.table, "No table under the arm");
  ValidateOptions validate;
  CLI::App* validate_cmd =
      app.add_subcommand("validate", "Check a scenario or sweep file without running it");
  validate_cmd->add_option("file", validate.file, "Scenario file (docs/scenarios.md) or sweep file (docs/sweeps.md)")
      ->required();
  validate_cmd->add_option("--set", validate.overrides, "Override a scenario value: path=value")
      ->take_all()
      ->expected(1);
  seabed::RunOptions run;
  std::string run_out;
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Run a scenario headless: summary on stdout; metrics.json, timeseries.csv, junit.xml "
             "and report.html in the output folder. Exit 0: every expectation and verdict rule holds, "
             "1: one fails (a phantom over its limit, a contact while disarmed, a URDF limit) "
             "or the run diverged, 2: bad input, 130: stopped by SIGINT/SIGTERM");
  run_cmd->add_option("scenario", run.scenario, "Scenario file (docs/scenarios.md)")->required();
  run_cmd->add_option("--controller", run.controller,
                      "Shorthand for --set control.controller=...; wins over --set. Leaves "
                      "control.contact_mode as the file has it")
      ->check(CLI::IsMember(controller_names));
  run_cmd->add_option("--out", run_out, "Output folder [default: out/<scenario name>-<controller>]");
  run_cmd->add_option("--set", run.overrides, "Override a scenario value: path=value (repeatable)")
      ->take_all()
      ->expected(1);
  run_cmd->add_option("--csv-every", run.csv_every,
                      "Write every n-th control period to timeseries.csv (1: every period)")
      ->check(CLI::Range(1, 1000000));
  seabed::SweepOptions sweep;
  std::string sweep_file, sweep_out;
  CLI::App* sweep_cmd = app.add_subcommand(
      "sweep", "Run a grid or random samples of a scenario's parameters in parallel, one CSV row per "
               "run (docs/sweeps.md). Exit 0: every run of the shard is in the CSV and passes, 1: a run "
               "fails its verdict or could not be run, 2: bad input, 130: stopped by SIGINT/SIGTERM "
               "(run again to resume)");
  sweep_cmd->add_option("sweep", sweep_file, "Sweep file (docs/sweeps.md)");
  sweep_cmd->add_option("--jobs,-j", sweep.jobs, "Worker threads")->check(CLI::Range(1, 1024));
  sweep_cmd->add_option("--shard", sweep.shard,
                        "Run the K-th of M slices (runs with index % M == K-1), e.g. 2/4 [default: shard "
                        "SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX (from 0) of --shard-count M, else 1/1]");
  sweep_cmd->add_option("--shard-count", sweep.shard_count,
                        "Number of shards M with a batch index (SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX); "
                        "once the output folder's sweep.manifest.json exists, its count is used without it")
      ->check(CLI::Range(1, 1000000));
  sweep_cmd->add_flag("--restart", sweep.restart,
                      "Move the output folder's earlier results (another sweep's, or rows that are not this "
                      "sweep's) into DIR/replaced-<time>/ and start over; not in a batch task");
  sweep_cmd->add_option("--out", sweep_out,
                        "Output folder: sweep.csv (sweep.shard-K-of-M.csv for a shard), sweep.html and "
                        "sweep.manifest.json [default: out/<sweep file name>]");
  seabed::MergeOptions merge;
  std::string merge_out, merge_sweep;
  std::vector<std::string> merge_inputs;
  CLI::App* merge_cmd = sweep_cmd->add_subcommand(
      "merge", "Join sweep CSVs (the shards of one sweep) into OUT.csv, by run index, and write OUT.html. "
               "Exit 0: every run of the sweep is there, 1: runs missing (listed; nothing written unless "
               "--partial), 2: inputs of different sweeps or splits, conflicting rows, or OUT would lose runs");
  merge_cmd->add_option("out", merge_out, "The merged CSV")->required();
  merge_cmd->add_option("inputs", merge_inputs, "The CSVs to merge")->required();
  merge_cmd->add_option("--sweep", merge_sweep,
                        "The sweep file: its run count and values are checked (needed when no "
                        "sweep.manifest.json is beside the inputs)");
  merge_cmd->add_flag("--partial", merge.partial, "Write the result even when runs are missing (they are listed)");
  std::string status_dir;
  CLI::App* status_cmd = sweep_cmd->add_subcommand(
      "status", "Done and missing runs per shard of a sweep's output folder. Exit 0: every run done, 1: runs "
                "missing, 2: not a sweep's folder");
  status_cmd->add_option("dir", status_dir, "The sweep's output folder (holds sweep.manifest.json)")->required();
  seabed::BenchOptions bench;
  CLI::App* bench_cmd = app.add_subcommand(
      "bench", "Performance figures of this machine (docs/performance.md): the full loop per control period "
               "by part (Bullet, drives, controller, supervisor, recorder), loop efficiency (Bullet's share, "
               "same run), the replayed bare-Bullet comparison, setup, metrics and output-file times, "
               "real-time factors, sweep scaling with 2 jobs. Figures, not pass/fail: exit 0, or 2 on bad input");
  bench_cmd->add_option("--scenario", bench.scenario,
                        "Scenario to measure [default: assets/scenarios/table_contact.json]");
  bench_cmd->add_option("--set", bench.overrides, "Override a scenario value: path=value (repeatable)")
      ->take_all()
      ->expected(1);
  bench_cmd->add_option("--repeats", bench.repeats, "Alternating loop and bare-Bullet runs; medians reported")
      ->check(CLI::Range(1, 100));
  bench_cmd->add_option("--sweep-runs", bench.sweep_runs, "Runs of the sweep-scaling figure (0: skip it)")
      ->check(CLI::Range(0, 1000));
  bench_cmd->add_flag("--json", bench.json, "One JSON object instead of the table");
  seabed::web::ServeCommand serve(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);
    return code == 0 ? 0 : 2;
  }
  try {
    if (*hold_cmd) return run_hold(hold);
    if (serve.selected()) return serve.run();
    if (*validate_cmd) return run_validate(validate);
    if (*merge_cmd) {
      merge.out = merge_out;
      merge.inputs.assign(merge_inputs.begin(), merge_inputs.end());
      merge.sweep = merge_sweep;
      return seabed::sweep_merge_command(merge);
    }
    if (*status_cmd) return seabed::sweep_status_command(status_dir);
    if (*sweep_cmd) {
      if (sweep_file.empty()) throw seabed::InputError("", "SWEEP", "expected a sweep file (seabed sweep --help)");
      sweep.sweep = sweep_file;
      sweep.out_dir = sweep_out.empty() ? std::filesystem::path("out") /
                                              seabed::folder_name(std::filesystem::path(sweep_file).stem().string())
                                        : std::filesystem::path(sweep_out);
      return seabed::sweep_command(sweep);
    }
    if (*bench_cmd) return seabed::bench_command(bench);
    if (*run_cmd) {
      run.out_dir = run_out;
      return seabed::run_command(run);
    }
  } catch (const seabed::InputError& error) {
    std::fprintf(stderr, "%s\n", error.what());
    return 2;
  } catch (const seabed::OutputError& error) {
    std::fprintf(stderr, "seabed: %s\n", error.what());
    return 2;
  } catch (const std::exception& error) {
    // The backstop: every known failure has its own message above.
    std::fprintf(stderr, "seabed: internal error: %s\n", error.what());
    return 70;
  }
  return 0;
}
