#pragma once
// The parts of `seabed sweep` that its files share; not an API (app/sweep.h
// is). The sweep is split by responsibility:
//   sweep_spec.cc    the sweep file: reading, the grid and random samples, the
//                    runs' overrides and checks, the sweep's id;
//   sweep_csv.cc     the CSV: columns, rows, reading back, rows that are not
//                    the sweep's;
//   sweep_report.cc  sweep.html;
//   sweep_shard.cc   shards: the identity rule, file names, the manifest;
//   sweep.cc         the commands: sweep, merge, status.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/metrics.h"
#include "app/sweep.h"

namespace seabed::sweep_detail {

// --- sweep_spec.cc
// Sweep files and CSVs are read with read_user_text_file
// (description/user_file.h) and this cap: a sweep's CSV may be larger than the
// 64 MiB of an input file (a million runs is about 200 MiB).
inline constexpr std::size_t kMaxSweepFileBytes = std::size_t{256} << 20;
// JSON with comments; a syntax error names its line and column, nesting too
// deep and a repeated key their JSON pointer (description/json_input.h).
nlohmann::ordered_json parse_json_file(const std::filesystem::path& file);
// FNV-1a, 64 bits: the same on every platform.
std::uint64_t fnv1a(const std::string& text, std::uint64_t hash = 0xcbf29ce484222325ULL);

// --- sweep_csv.cc
inline constexpr const char* kMetricColumns[] = {
    "joint_error_rms_norm_rad", "joint_error_max_norm_rad", "joint_error_final_norm_rad",
    "cartesian_error_max_m",    "cartesian_error_final_m",  "steady_state.joint_error_pp_max_rad",
    "steady_state.cartesian_error_pp_m", "execution_time_s",
    "contact.max_true_force_N", "contact.max_estimated_force_N", "contact.mode_entered_s",
    "detection.detection_delay_s", "detection.peak_force_before_detection_N",
    "detection.false_triggers", "safety.peak_force_N", "safety.quasi_static_force_N",
    "safety.pass",
    "sim_time_s",               "iso_verdict",              "verdict",
    "failed_expectations",
    "wall_time_s"};

// The place of a metric column among kMetricColumns (a name not there does
// not compile). A row holds "run", the parameters, then these columns.
consteval std::size_t metric_column(std::string_view name) {
  for (std::size_t i = 0; i < std::size(kMetricColumns); ++i)
    if (std::string_view(kMetricColumns[i]) == name) return i;
  throw "not a column of kMetricColumns";
}

// Row `fields`' value of metric column `column` (metric_column).
inline const std::string& metric_field(const std::vector<std::string>& fields, std::size_t column) {
  return fields[fields.size() - std::size(kMetricColumns) + column];
}

struct CsvTable {
  std::vector<std::string> header;
  std::map<long, std::vector<std::string>> rows;  // by run index
  bool clean = true;  // false: a partial or malformed line was dropped
};

std::vector<std::string> csv_header(const SweepSpec& spec);
std::string csv_line(const std::vector<std::string>& fields);
std::vector<std::string> parse_csv_line(const std::string& line);
CsvTable read_csv(const std::filesystem::path& file);
std::string table_text(const CsvTable& table);
std::string value_text(const nlohmann::json& value);
// Run `run`'s row: its metrics, or (m null) the error that stopped it.
std::vector<std::string> row_of(const SweepSpec& spec, std::size_t run, const Metrics* m, const std::string& error);
// The rows of `table` that are not this sweep's run (index past the end, or
// swept values that differ) or not of `shard` (when given); each with why.
std::vector<std::string> foreign_rows(const CsvTable& table, const SweepSpec& spec, const Shard* shard);

// --- sweep_report.cc
std::string sweep_html(const CsvTable& table, const std::string& title);

// --- sweep_shard.cc
int parse_positive(const std::string& text, const std::string& field);
inline constexpr const char* kManifestFormat = "seabed-sweep-manifest/1";
SweepManifest manifest_of(const SweepSpec& spec, int shard_count);
std::string manifest_text(const SweepManifest& m);
// "sweep.shard-K-of-M.csv" -> {K-1, M}; nullopt for any other name.
std::optional<Shard> shard_of_name(const std::filesystem::path& file);

}  // namespace seabed::sweep_detail
