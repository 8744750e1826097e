#include "app/sweep.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "app/interrupt.h"
#include "app/log.h"
#include "app/output_file.h"
#include "app/run_command.h"
#include "app/scenario_loader.h"
#include "app/session.h"
#include "app/sweep_internal.h"
#include "app/text_format.h"
#include "description/input_error.h"

namespace seabed {
namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;
using namespace sweep_detail;

namespace {

constexpr const char* kMergeLog = "seabed sweep merge";

class Progress {
 public:
  Progress(std::size_t total, bool terminal)
      : total_(total), terminal_(terminal), start_(std::chrono::steady_clock::now()) {}

  void done(std::size_t run, const std::string& verdict, double wall_s) {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = done_ > 0 ? elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_) : 0.0;
    if (terminal_) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(kWidth * static_cast<double>(done_) / static_cast<double>(total_));
      std::printf("\r[%s%s] %zu/%zu %3.0f%%  ETA %s  ", std::string(static_cast<std::size_t>(filled), '#').c_str(),
                  std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(), done_, total_,
                  100.0 * static_cast<double>(done_) / static_cast<double>(total_), clock(eta).c_str());
      if (done_ == total_) std::printf("\n");
    } else {
      std::printf("[%zu/%zu] run %zu: %s (%.2f s), ETA %s\n", done_, total_, run, verdict.c_str(), wall_s,
                  clock(eta).c_str());
    }
    std::fflush(stdout);
  }

 private:
  static std::string clock(double seconds) {
    const long s = std::lround(seconds);
    return s >= 3600 ? printf_string("%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60)
                     : printf_string("%ld:%02ld", s / 60, s % 60);
  }

  std::mutex mutex_;
  std::size_t total_, done_ = 0;
  bool terminal_;
  std::chrono::steady_clock::time_point start_;
};

std::string listed(const std::vector<std::string>& items, std::size_t limit = 6) {
  std::string text;
  for (std::size_t i = 0; i < items.size() && i < limit; ++i) text += (i ? "; " : "") + items[i];
  if (items.size() > limit) text += "; and " + std::to_string(items.size() - limit) + " more";
  return text;
}

// "0, 3-5, 9": run indices as ranges, at most `limit` ranges.
std::string index_ranges(const std::vector<std::size_t>& indices, std::size_t limit = 20) {
  std::string text;
  std::size_t ranges = 0;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (ranges == limit) {
      text += ", ...";
      break;
    }
    text += (ranges ? ", " : "") + std::to_string(indices[i]) +
            (j > i ? (j == i + 1 ? ", " : "-") + std::to_string(indices[j]) : "");
    ++ranges;
    i = j + 1;
  }
  return text;
}

bool batch_index_set() { return std::getenv("SLURM_ARRAY_TASK_ID") != nullptr || std::getenv("JOB_COMPLETION_INDEX") != nullptr; }

// Moves the folder's sweep files (manifest, CSVs, summaries) into
// DIR/replaced-<UTC time>/; returns that folder.
fs::path move_aside(const fs::path& dir) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
  const fs::path aside = dir / (std::string("replaced-") + stamp);
  std::error_code error;
  fs::create_directories(aside, error);
  if (error) throw OutputError(aside, error.message());
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("sweep", 0) != 0 || !entry.is_regular_file()) continue;
    fs::rename(entry.path(), aside / name, error);
    if (error) throw OutputError(aside / name, error.message());
  }
  if (error) throw OutputError(dir, error.message());
  return aside;
}

}  // namespace

int sweep_command(const SweepOptions& options) {
  const InterruptGuard guard;
  if (options.jobs < 1) throw InputError("", "--jobs", "expected an integer >= 1");
  const SweepSpec spec = load_sweep(options.sweep);
  std::error_code error;
  if (options.restart) {
    if (batch_index_set())
      throw InputError("", "--restart",
                       "not in a batch task (SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX is set): every task "
                       "would discard the others' rows; start over once, before submitting");
    if (fs::is_directory(options.out_dir, error)) {
      const fs::path aside = move_aside(options.out_dir);
      log_info("seabed sweep", "--restart: the earlier results are in " + aside.string());
    }
  }

  // The manifest fixes the sweep and its split for the folder; the first task
  // writes it, every later one (and every retry) checks against it.
  const std::optional<SweepManifest> existing_manifest = read_sweep_manifest(options.out_dir);
  const Shard shard = select_shard(options.shard, options.shard_count,
                                   [](const char* name) { return std::getenv(name); },
                                   existing_manifest ? existing_manifest->shard_count : 0);
  const SweepManifest manifest = manifest_of(spec, shard.count);
  const fs::path manifest_path = options.out_dir / kSweepManifestName;
  const auto check_manifest = [&](const SweepManifest& recorded) {
    if (recorded.sweep_id != manifest.sweep_id || recorded.runs != manifest.runs)
      throw InputError(manifest_path.string(), "/sweep_id",
                       "the folder holds results of another sweep (" + recorded.sweep_file + ", " +
                           std::to_string(recorded.runs) + " runs, id " + recorded.sweep_id + "); this one (" +
                           spec.file.string() + ", " + std::to_string(manifest.runs) + " runs, id " +
                           manifest.sweep_id + ") differs in its scenario, overrides or values: use another --out, "
                           "or --restart to move the old results aside and start over");
    if (recorded.shard_count != shard.count)
      throw InputError(manifest_path.string(), "/shard_count",
                       "the folder's sweep is split " + std::to_string(recorded.shard_count) +
                           " ways; this task is shard " + std::to_string(shard.index + 1) + "/" +
                           std::to_string(shard.count) + ": use the same split, or another --out");
  };
  if (existing_manifest) check_manifest(*existing_manifest);

  std::vector<std::size_t> mine;
  for (std::size_t k = 0; k < spec.values.size(); ++k)
    if (static_cast<int>(k % static_cast<std::size_t>(shard.count)) == shard.index) mine.push_back(k);
  check_sweep_runs(spec, mine);
  const std::string scenario_name = load_scenario(spec.scenario, spec.overrides).name;

  // Nothing is created before the input is known to be good.
  fs::create_directories(options.out_dir, error);
  if (error || !fs::is_directory(options.out_dir, error))
    throw OutputError(options.out_dir, error ? error.message() : "not a folder");
  if (!existing_manifest && !create_file_exclusively(manifest_path, manifest_text(manifest))) {
    const std::optional<SweepManifest> first = read_sweep_manifest(options.out_dir);  // another task was first
    if (first) check_manifest(*first);
  }

  const fs::path csv_path = options.out_dir / sweep_csv_name(shard);
  const std::vector<std::string> header = csv_header(spec);
  std::set<long> done;
  CsvTable existing;
  existing.header = header;
  if (fs::exists(fs::symlink_status(csv_path, error))) {
    existing = read_csv(csv_path);
    if (existing.header.empty()) {
      existing.header = header;  // 0 bytes, or a header cut short: nothing recorded
      existing.rows.clear();
    }
    if (existing.header != header)
      throw InputError(csv_path.string(), "",
                       "its columns are not this sweep's (" + csv_line(existing.header).substr(0, 80) +
                           "...): it belongs to another sweep; use another --out");
    const std::vector<std::string> foreign = foreign_rows(existing, spec, &shard);
    if (!foreign.empty())
      throw InputError(csv_path.string(), "",
                       std::to_string(foreign.size()) + " row" + (foreign.size() == 1 ? " is" : "s are") +
                           " not this sweep's: " + listed(foreign) +
                           "; use another --out, or --restart to move the old results aside and start over");
    for (const auto& [index, fields] : existing.rows) done.insert(index);
  }
  // Rewritten whole before anything runs: drops a partial last line, and a
  // folder or file that cannot be written fails here, not after the runs.
  write_file_durably(csv_path, table_text(existing));

  std::vector<std::size_t> pending;
  for (const std::size_t k : mine)
    if (!done.count(static_cast<long>(k))) pending.push_back(k);

  std::printf("seabed sweep: %s over %s, %zu runs", spec.file.string().c_str(), scenario_name.c_str(),
              spec.values.size());
  if (shard.count > 1) std::printf(", shard %d/%d: %zu runs", shard.index + 1, shard.count, mine.size());
  std::printf("; %zu already in %s, %zu to run with %d job%s\n", mine.size() - pending.size(),
              csv_path.string().c_str(), pending.size(), options.jobs, options.jobs == 1 ? "" : "s");
  std::fflush(stdout);

  DurableAppender csv(csv_path);
  std::mutex csv_mutex;
  std::atomic<std::size_t> next{0};
  std::atomic<int> errors{0};
  std::atomic<bool> write_failed{false};
  std::optional<OutputError> write_error;
  Progress progress(pending.size(), ::isatty(STDOUT_FILENO) != 0);
  const auto worker = [&]() {
    for (;;) {
      const std::size_t slot = next++;
      if (slot >= pending.size() || InterruptGuard::signal_received() != 0 || write_failed) return;
      const std::size_t run = pending[slot];
      std::vector<std::string> row;
      std::string verdict;
      double wall_s = 0.0;
      try {
        const Scenario scenario = load_scenario(spec.scenario, sweep_run_overrides(spec, run));
        Session session(scenario);
        if (run_until_done_or_signal(&session) != 0) return;  // not recorded: runs again on resume
        const Metrics& metrics = session.finish();
        row = row_of(spec, run, &metrics, "");
        verdict = metrics.pass ? "pass" : "fail";
        wall_s = metrics.wall_time_s;
      } catch (const std::exception& e) {
        // The checks before the start passed; what is left is found only when
        // the session starts (e.g. a swept waypoint out of reach).
        row = row_of(spec, run, nullptr, e.what());
        verdict = "error: " + std::string(e.what());
        ++errors;
      }
      {
        const std::lock_guard<std::mutex> lock(csv_mutex);
        if (write_failed) return;
        try {
          csv.append(csv_line(row));  // on the disk before it is reported done
        } catch (const OutputError& e) {
          write_failed = true;
          write_error = e;
          return;
        }
      }
      progress.done(run, verdict, wall_s);
    }
  };
  std::vector<std::thread> workers;
  const int jobs = std::min<int>(options.jobs, std::max<int>(1, static_cast<int>(pending.size())));
  for (int j = 0; j < jobs; ++j) workers.emplace_back(worker);
  for (std::thread& w : workers) w.join();

  const CsvTable table = read_csv(csv_path);
  if (write_failed) {
    log_error("seabed sweep", std::string("stopped: ") + write_error->what() + "; the " +
                                  std::to_string(table.rows.size()) + " runs recorded before are kept in " +
                                  csv_path.string() + ", and the same command runs the rest once the file can be written");
    throw *write_error;
  }
  if (InterruptGuard::signal_received() != 0) {
    std::printf("\nseabed sweep: interrupted; %zu of %zu runs in %s; run the same command again to resume\n",
                table.rows.size(), mine.size(), csv_path.string().c_str());
    return kInterruptedExitCode;
  }
  write_file_durably(csv_path, table_text(table));  // in run order
  fs::path html_path = csv_path;
  html_path.replace_extension(".html");
  write_file_durably(html_path, sweep_html(table, scenario_name));
  int failed = 0, unsafe = 0;
  for (const auto& [index, fields] : table.rows) {
    failed += metric_field(fields, metric_column("verdict")) == "pass" ? 0 : 1;
    unsafe += metric_field(fields, metric_column("iso_verdict")) == "fail" ? 1 : 0;
  }
  std::printf("seabed sweep: %zu runs in %s (%d not passing, %d over an ISO/TS 15066 limit), summary in %s\n",
              table.rows.size(), csv_path.string().c_str(), failed, unsafe, html_path.string().c_str());
  // As `seabed run`: a run that does not pass (its verdict rules, its
  // expectations, or it could not be run) fails the sweep.
  return failed > 0 || errors > 0 ? 1 : 0;
}

int sweep_merge_command(const MergeOptions& options) {
  const std::vector<fs::path>& inputs = options.inputs;
  const fs::path& out = options.out;
  if (inputs.empty()) throw InputError("", "IN.csv", "expected at least one CSV to merge");

  // What the result must hold: the sweep file's runs, or the manifest beside the inputs.
  std::optional<SweepSpec> spec;
  if (!options.sweep.empty()) spec = load_sweep(options.sweep);
  std::optional<SweepManifest> manifest;
  fs::path manifest_dir;
  for (const fs::path& in : inputs) {
    const fs::path dir = in.parent_path().empty() ? fs::path(".") : in.parent_path();
    const std::optional<SweepManifest> m = read_sweep_manifest(dir);
    if (!m) continue;
    if (!manifest) {
      manifest = m;
      manifest_dir = dir;
    } else if (m->sweep_id != manifest->sweep_id || m->runs != manifest->runs) {
      throw InputError(in.string(), "", "is of another sweep than the inputs in " + manifest_dir.string() +
                                            " (sweep id " + m->sweep_id + " against " + manifest->sweep_id + ")");
    } else if (m->shard_count != manifest->shard_count) {
      throw InputError(in.string(), "", "is of a " + std::to_string(m->shard_count) + "-way split; the inputs in " +
                                            manifest_dir.string() + " of a " +
                                            std::to_string(manifest->shard_count) + "-way split of the same sweep");
    }
  }
  if (spec && manifest && sweep_id(*spec) != manifest->sweep_id)
    throw InputError(options.sweep.string(), "",
                     "is not the sweep of " + (manifest_dir / kSweepManifestName).string() + " (its scenario, overrides "
                     "or values differ)");

  CsvTable merged;
  std::map<long, fs::path> source;
  std::optional<std::pair<int, fs::path>> split;  // the shard count of the shard files, and one of them
  for (const fs::path& in : inputs) {
    const CsvTable table = read_csv(in);
    if (table.header.empty() || table.header[0] != "run")
      throw InputError(in.string(), "", "not a sweep CSV (its first column is not \"run\")");
    if (merged.header.empty())
      merged.header = table.header;
    else if (table.header != merged.header)
      throw InputError(in.string(), "", "its columns differ from those of " + inputs.front().string());
    if (const std::optional<Shard> shard = shard_of_name(in)) {
      if (split && split->first != shard->count)
        throw InputError(in.string(), "", "is a shard of a " + std::to_string(shard->count) + "-way split, " +
                                              split->second.string() + " of a " + std::to_string(split->first) +
                                              "-way split: shards of different splits do not merge");
      if (manifest && manifest->shard_count != shard->count)
        throw InputError(in.string(), "", "is a shard of a " + std::to_string(shard->count) +
                                              "-way split; the sweep's manifest says " +
                                              std::to_string(manifest->shard_count));
      if (!split) split = {shard->count, in};
      for (const auto& [index, fields] : table.rows)
        if (index % shard->count != shard->index)
          throw InputError(in.string(), "run " + std::to_string(index),
                           "is not of shard " + std::to_string(shard->index + 1) + "/" + std::to_string(shard->count));
    }
    if (spec) {
      const std::vector<std::string> foreign = foreign_rows(table, *spec, nullptr);
      if (!foreign.empty()) throw InputError(in.string(), "", "rows that are not this sweep's: " + listed(foreign));
    }
    for (const auto& [index, fields] : table.rows) {
      const auto it = merged.rows.find(index);
      if (it == merged.rows.end()) {
        merged.rows[index] = fields;
        source[index] = in;
        continue;
      }
      // The same run twice (a shard run again): fine if only the wall time differs.
      std::vector<std::string> a = it->second, b = fields;
      a.back().clear();
      b.back().clear();
      if (a != b)
        throw InputError(in.string(), "run " + std::to_string(index),
                         "differs from the same run in " + source[index].string());
    }
  }
  if (merged.header.size() < 1 + std::size(kMetricColumns))
    throw InputError(inputs.front().string(), "", "not a sweep CSV (too few columns)");

  // Completeness: every run of the sweep, and none that is not.
  std::optional<std::size_t> runs;
  if (spec) runs = spec->values.size();
  if (manifest) runs = manifest->runs;
  std::vector<std::size_t> missing;
  if (runs) {
    for (const auto& [index, fields] : merged.rows)
      if (index < 0 || static_cast<std::size_t>(index) >= *runs)
        throw InputError(source[index].string(), "run " + std::to_string(index),
                         "is not a run of this sweep (" + std::to_string(*runs) + " runs)");
    for (std::size_t k = 0; k < *runs; ++k)
      if (!merged.rows.count(static_cast<long>(k))) missing.push_back(k);
  } else if (!options.partial) {
    throw InputError("", "--sweep",
                     "no sweep.manifest.json beside the inputs, so the number of runs is unknown: give the sweep "
                     "file as --sweep FILE, or --partial to merge what is there without the check");
  }
  if (!missing.empty() && !options.partial) {
    log_error(kMergeLog, "incomplete: " + std::to_string(missing.size()) + " of " + std::to_string(*runs) +
                             " runs missing (runs " + index_ranges(missing) +
                             "); nothing written. Run the missing shards again (`seabed sweep status DIR` lists "
                             "them), or give --partial to merge what is there");
    return 1;
  }

  // Never replace a result that holds runs this one does not.
  std::error_code error;
  if (fs::exists(fs::symlink_status(out, error))) {
    const CsvTable previous = read_csv(out);
    if (!previous.header.empty() && previous.header != merged.header)
      throw InputError(out.string(), "", "holds another table (its columns differ); choose another OUT");
    std::vector<std::size_t> lost;
    for (const auto& [index, fields] : previous.rows)
      if (!merged.rows.count(index)) lost.push_back(static_cast<std::size_t>(index));
    if (!lost.empty())
      throw InputError(out.string(), "",
                       "holds runs the inputs do not (" + index_ranges(lost) +
                           "): merging would lose them; list it among the inputs, or choose another OUT");
  }
  if (!out.parent_path().empty()) {
    fs::create_directories(out.parent_path(), error);
    if (error) throw OutputError(out.parent_path(), error.message());
  }
  write_file_durably(out, table_text(merged));
  fs::path html = out;
  html.replace_extension(".html");
  write_file_durably(html, sweep_html(merged, out.stem().string()));
  std::printf("seabed sweep merge: %zu runs from %zu files into %s (and %s)\n", merged.rows.size(), inputs.size(),
              out.string().c_str(), html.string().c_str());
  if (!missing.empty())
    log_warning(kMergeLog, "--partial: " + std::to_string(missing.size()) + " of " + std::to_string(*runs) +
                               " runs missing (runs " + index_ranges(missing) + ")");
  else if (!runs)
    log_warning(kMergeLog, "--partial: completeness not checked (no manifest, no --sweep)");
  return 0;
}

int sweep_status_command(const fs::path& dir) {
  const std::optional<SweepManifest> manifest = read_sweep_manifest(dir);
  if (!manifest)
    throw InputError((dir / kSweepManifestName).string(), "",
                     "no such file: not a sweep's output folder (the first `seabed sweep ... --out DIR` writes it)");
  std::printf("%s: %s, %zu runs, %d shard%s, sweep id %s\n", dir.string().c_str(), manifest->sweep_file.c_str(),
              manifest->runs, manifest->shard_count, manifest->shard_count == 1 ? "" : "s",
              manifest->sweep_id.c_str());
  std::set<long> all;
  std::printf("%-28s %8s %8s  %s\n", "shard", "done", "of", "missing runs");
  for (int k = 0; k < manifest->shard_count; ++k) {
    const Shard shard{k, manifest->shard_count};
    const fs::path csv = dir / sweep_csv_name(shard);
    std::size_t expected = 0;
    for (std::size_t r = static_cast<std::size_t>(k); r < manifest->runs; r += static_cast<std::size_t>(shard.count))
      ++expected;
    std::set<long> rows;
    std::string note;
    std::error_code error;
    if (fs::exists(fs::symlink_status(csv, error))) {
      try {
        const CsvTable table = read_csv(csv);
        for (const auto& [index, fields] : table.rows)
          if (index >= 0 && static_cast<std::size_t>(index) < manifest->runs && index % shard.count == shard.index)
            rows.insert(index);
        if (!table.clean) note = " (a partial or malformed line, redone on resume)";
      } catch (const InputError& e) {
        note = std::string(" (unreadable: ") + e.problem() + ")";
      }
    } else {
      note = " (not started)";
    }
    std::vector<std::size_t> missing;
    for (std::size_t r = static_cast<std::size_t>(k); r < manifest->runs; r += static_cast<std::size_t>(shard.count))
      if (!rows.count(static_cast<long>(r))) missing.push_back(r);
    all.insert(rows.begin(), rows.end());
    std::printf("%-28s %8zu %8zu  %s%s\n", csv.filename().string().c_str(), rows.size(), expected,
                missing.empty() ? "-" : index_ranges(missing, 8).c_str(), note.c_str());
  }
  const std::size_t done = all.size();
  std::printf("%s: %zu of %zu runs done%s\n", done == manifest->runs ? "complete" : "incomplete", done,
              manifest->runs, done == manifest->runs ? "" : "; the same sweep command runs the rest");
  return done == manifest->runs ? 0 : 1;
}

}  // namespace seabed
