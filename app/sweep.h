#pragma once
// Sweeps: many runs of one scenario over a grid or random samples of its
// parameters (docs/sweeps.md). A sweep file (JSON, comments allowed) names the
// scenario and either
//   "grid":   {"control.contact_threshold_N": [5, 10, 15], ...}
//             the cartesian product, in the file's key order, the last key
//             varying fastest; or
//   "random": {"seed": 1, "count": 20, "ranges": {"model_errors.gravity_scale": [0.8, 1.2]}}
//             `count` samples, each parameter uniform in [lo, hi] (integers
//             when both bounds are integers), from a seeded generator of our own
//             (the same numbers on every platform),
// and optionally "overrides": {path: value} applied to every run first. Run k
// is the scenario loaded with the overrides and its swept values as `--set`s.
//
// `seabed sweep` runs the runs of its shard in worker threads, one Session
// each (sessions share no mutable state: each builds its own plant, Bullet
// world, controller and KDL model), and appends one CSV row per finished run.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace seabed {

struct SweepSpec {
  std::filesystem::path file;
  std::filesystem::path scenario;                   // resolved, absolute
  std::string kind;                                 // "grid" or "random"
  std::vector<std::string> overrides;               // "path=value", for every run, first
  std::vector<std::string> parameters;              // the swept paths, in the file's order
  std::vector<std::vector<nlohmann::json>> values;  // values[run][parameter]
};

// True when `file` is a JSON object with a "grid" or a "random" key.
bool is_sweep_file(const std::filesystem::path& file);

// Reads and checks a sweep file (not the runs; see check_sweep_runs). Throws
// InputError naming the file and the JSON pointer of the field.
SweepSpec load_sweep(const std::filesystem::path& file);

// The --set list of run `run`.
std::vector<std::string> sweep_run_overrides(const SweepSpec& spec, std::size_t run);

// Loads the scenario with each listed run's overrides (all runs when `runs` is
// empty), so a bad path or value fails before anything runs. Throws InputError
// naming the sweep file, the run and its values, and the scenario's message.
void check_sweep_runs(const SweepSpec& spec, const std::vector<std::size_t>& runs = {});

// The K-th of M slices: the runs whose index % count == index.
struct Shard {
  int index = 0;  // 0-based
  int count = 1;
};

// From --shard K/M (K in 1..M); without it from SLURM_ARRAY_TASK_ID (minus
// SLURM_ARRAY_TASK_MIN, if set) and SLURM_ARRAY_TASK_COUNT, or from
// JOB_COMPLETION_INDEX and `shard_count` (--shard-count); otherwise 1/1.
// `getenv` is injectable for tests. Throws InputError for a malformed value.
Shard select_shard(const std::string& shard_option, int shard_count,
                   const std::function<const char*(const char*)>& getenv);

struct SweepOptions {
  std::filesystem::path sweep;
  int jobs = 1;
  std::string shard;        // "K/M" or empty
  int shard_count = 0;      // with JOB_COMPLETION_INDEX; 0: not given
  std::filesystem::path out_dir;
};

// `seabed sweep`: returns the exit code (0 every run of the shard is in the
// CSV and passes, 1 a run's verdict fails or it could not be run, 130 stopped
// by a signal); throws InputError.
int sweep_command(const SweepOptions& options);

// `seabed sweep merge OUT.csv IN.csv...`: the union of the inputs' rows, by
// run index, into OUT.csv, and OUT.html beside it. Throws InputError when the
// headers differ or one run has two different results.
int sweep_merge_command(const std::filesystem::path& out, const std::vector<std::filesystem::path>& inputs);

// The CSV file name of a shard: sweep.csv for 1/1, else sweep.shard-K-of-M.csv.
std::string sweep_csv_name(const Shard& shard);

}  // namespace seabed
