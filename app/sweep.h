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
// The implementation is split by job (app/sweep_internal.h lists the files).

#include <filesystem>
#include <functional>
#include <optional>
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

// The same from text; `file` names the source in messages and anchors the
// relative scenario path (the fuzz target's entry point, fuzz/).
SweepSpec load_sweep_text(const std::string& text, const std::filesystem::path& file);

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

// A shard's identity does not depend on how a batch array was submitted:
// from --shard K/M (K in 1..M); else from SLURM_ARRAY_TASK_ID or
// JOB_COMPLETION_INDEX, which is the 0-based shard index itself, with M from
// `shard_count` (--shard-count) or, failing that, from `manifest_count` (the
// output folder's manifest, 0 when there is none). So `sbatch --array=2`
// retries shard 3/M. SLURM_ARRAY_TASK_COUNT and SLURM_ARRAY_TASK_MIN are not
// read: a one-task retry changes them. Otherwise 1/1. `getenv` is injectable
// for tests. Throws InputError for a malformed value, an index outside
// 0..M-1, or a batch index without a count.
Shard select_shard(const std::string& shard_option, int shard_count,
                   const std::function<const char*(const char*)>& getenv, int manifest_count = 0);

// DIR/sweep.manifest.json: written once, by the first task to start, with
// the sweep's identity and split; every later task, retry, merge and status
// checks against it.
inline constexpr const char* kSweepManifestName = "sweep.manifest.json";
struct SweepManifest {
  std::string sweep_id;  // sweep_id() of the spec
  std::size_t runs = 0;
  int shard_count = 1;
  std::vector<std::string> parameters;
  std::string sweep_file;  // as given to the first task; for people only
};

// 16 hex digits of a hash over the scenario file's text, the overrides, the
// swept paths and every run's values: two specs with the same id run the
// same runs. (Files the scenario names, e.g. the URDF, are not hashed.)
std::string sweep_id(const SweepSpec& spec);

// The manifest in `dir`, or nullopt when there is none; InputError when it is
// unreadable or not a manifest.
std::optional<SweepManifest> read_sweep_manifest(const std::filesystem::path& dir);

struct SweepOptions {
  std::filesystem::path sweep;
  int jobs = 1;
  std::string shard;        // "K/M" or empty
  int shard_count = 0;      // with a batch index; 0: not given
  bool restart = false;     // move the folder's earlier results aside first
  std::filesystem::path out_dir;
};

// `seabed sweep`: returns the exit code (0 every run of the shard is in the
// CSV and passes, 1 a run's verdict fails or it could not be run, 130 stopped
// by a signal); throws InputError (nothing run) and OutputError (a row could
// not be written: the sweep stops at once, the rows before it are kept).
// Resuming refuses a CSV whose rows are not this sweep's (another index
// range, other swept values) and a folder whose manifest is of another sweep
// or split, unless `restart`.
int sweep_command(const SweepOptions& options);

struct MergeOptions {
  std::filesystem::path out;
  std::vector<std::filesystem::path> inputs;
  std::filesystem::path sweep;  // optional: the sweep file, for the run count and the rows' values
  bool partial = false;         // write what is there even when runs are missing
};

// `seabed sweep merge OUT.csv IN.csv...`: the union of the inputs' rows, by
// run index, into OUT.csv, and OUT.html beside it. The run count comes from
// the manifest beside the inputs or from --sweep. Returns 1, writing nothing,
// when runs are missing (unless `partial`). Throws InputError when the
// headers differ, one run has two different results, the inputs are of
// different sweeps or splits, a row is not a run of the sweep, or OUT holds
// runs the result would not.
int sweep_merge_command(const MergeOptions& options);

// The CSV that `seabed sweep` with these options writes (its shard chosen as
// the command chooses it: from the options, the environment and the output
// folder's manifest), read back as merge reads it: the header, then the rows
// in run order. InputError when it cannot be read.
std::vector<std::vector<std::string>> read_sweep_result(const SweepOptions& options);

// `seabed sweep status DIR`: done and missing runs per shard, from the
// manifest and the shard CSVs; 0 when every run is done, 1 otherwise.
int sweep_status_command(const std::filesystem::path& dir);

// The CSV file name of a shard: sweep.csv for 1/1, else sweep.shard-K-of-M.csv.
std::string sweep_csv_name(const Shard& shard);

}  // namespace seabed
