#include <regex>

#include "app/sweep_internal.h"
#include "app/text_format.h"
#include "description/input_error.h"

namespace seabed {
namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace sweep_detail {

int parse_positive(const std::string& text, const std::string& field) {
  const std::optional<std::uint64_t> value = parse_unsigned(text, 999999999);
  if (!value) throw InputError("", field, "expected a non-negative integer, got \"" + text + "\"");
  return static_cast<int>(*value);
}

SweepManifest manifest_of(const SweepSpec& spec, int shard_count) {
  SweepManifest m;
  m.sweep_id = sweep_id(spec);
  m.runs = spec.values.size();
  m.shard_count = shard_count;
  m.sweep_file = spec.file.string();
  m.parameters = spec.parameters;
  return m;
}

std::string manifest_text(const SweepManifest& m) {
  ordered_json j;
  j["format"] = kManifestFormat;
  j["sweep_id"] = m.sweep_id;
  j["runs"] = m.runs;
  j["shard_count"] = m.shard_count;
  j["parameters"] = m.parameters;
  j["sweep_file"] = m.sweep_file;
  return j.dump(2) + "\n";
}

std::optional<Shard> shard_of_name(const fs::path& file) {
  static const std::regex pattern(R"(sweep\.shard-([0-9]{1,6})-of-([0-9]{1,6})\.csv)");
  std::smatch match;
  const std::string name = file.filename().string();
  if (!std::regex_match(name, match, pattern)) return std::nullopt;
  const int k = std::stoi(match[1].str()), m = std::stoi(match[2].str());
  if (k < 1 || k > m) return std::nullopt;
  return Shard{k - 1, m};
}

}  // namespace sweep_detail

using namespace sweep_detail;

Shard select_shard(const std::string& shard_option, int shard_count,
                   const std::function<const char*(const char*)>& getenv, int manifest_count) {
  if (!shard_option.empty()) {
    const std::size_t slash = shard_option.find('/');
    const std::string problem = "expected K/M with 1 <= K <= M, e.g. 2/4, got \"" + shard_option + "\"";
    if (slash == std::string::npos) throw InputError("", "--shard", problem);
    const int k = parse_positive(shard_option.substr(0, slash), "--shard");
    const int m = parse_positive(shard_option.substr(slash + 1), "--shard");
    if (k < 1 || m < 1 || k > m) throw InputError("", "--shard", problem);
    if (shard_count > 0 && shard_count != m)
      throw InputError("", "--shard-count", std::to_string(shard_count) + " disagrees with --shard " + shard_option);
    return {k - 1, m};
  }
  // A batch index is the shard's 0-based index, whatever the array's size:
  // Slurm's SLURM_ARRAY_TASK_COUNT and _MIN describe the submission, which a
  // retry of one task (--array=K) changes, so they are not read.
  const char* slurm_id = getenv("SLURM_ARRAY_TASK_ID");
  const char* completion_index = getenv("JOB_COMPLETION_INDEX");
  if (slurm_id != nullptr || completion_index != nullptr) {
    const std::string variable = slurm_id != nullptr ? "SLURM_ARRAY_TASK_ID" : "JOB_COMPLETION_INDEX";
    const std::string value = slurm_id != nullptr ? slurm_id : completion_index;
    const int count = shard_count > 0 ? shard_count : manifest_count;
    if (count < 1)
      throw InputError("", "--shard-count",
                       variable + " is set: give the number of shards as --shard-count M (the first task of "
                                  "the sweep writes it into the output folder's sweep.manifest.json, which "
                                  "later tasks and retries then follow)");
    if (shard_count > 0 && manifest_count > 0 && shard_count != manifest_count)
      throw InputError("", "--shard-count",
                       std::to_string(shard_count) + " shards asked for, but the output folder's "
                       "sweep.manifest.json splits this sweep " + std::to_string(manifest_count) +
                       " ways; use the same count or another --out");
    const int index = parse_positive(value, variable);
    if (index >= count)
      throw InputError("", variable,
                       value + " is not a shard of " + std::to_string(count) + ": the index is the shard's, from 0 to " +
                           std::to_string(count - 1) + " (an array numbered from 1 passes --shard \"$" + variable +
                           "/" + std::to_string(count) + "\" instead)");
    return {index, count};
  }
  if (shard_count > 0)
    throw InputError("", "--shard-count",
                     "needs SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX in the environment (or use --shard K/M)");
  return {0, 1};
}

std::string sweep_csv_name(const Shard& shard) {
  if (shard.count == 1) return "sweep.csv";
  return "sweep.shard-" + std::to_string(shard.index + 1) + "-of-" + std::to_string(shard.count) + ".csv";
}

std::optional<SweepManifest> read_sweep_manifest(const fs::path& dir) {
  const fs::path file = dir / kSweepManifestName;
  std::error_code error;
  if (!fs::exists(fs::symlink_status(file, error))) return std::nullopt;
  const ordered_json j = parse_json_file(file);
  const std::string f = file.string();
  if (!j.is_object() || j.value("format", "") != kManifestFormat)
    throw InputError(f, "/format", std::string("expected \"") + kManifestFormat + "\": not a seabed sweep manifest");
  SweepManifest m;
  try {
    m.sweep_id = j.at("sweep_id").get<std::string>();
    m.runs = j.at("runs").get<std::size_t>();
    m.shard_count = j.at("shard_count").get<int>();
    m.parameters = j.at("parameters").get<std::vector<std::string>>();
    m.sweep_file = j.at("sweep_file").get<std::string>();
  } catch (const json::exception& e) {
    throw InputError(f, "", std::string("a field is missing or of the wrong type: ") + e.what());
  }
  if (m.shard_count < 1 || m.runs < 1) throw InputError(f, "", "runs and shard_count must be >= 1");
  return m;
}

std::vector<std::vector<std::string>> read_sweep_result(const SweepOptions& options) {
  const std::optional<SweepManifest> manifest = read_sweep_manifest(options.out_dir);
  const Shard shard = select_shard(options.shard, options.shard_count, [](const char* name) { return std::getenv(name); },
                                   manifest ? manifest->shard_count : 0);
  const CsvTable table = read_csv(options.out_dir / sweep_csv_name(shard));
  std::vector<std::vector<std::string>> result = {table.header};
  for (const auto& [index, fields] : table.rows) result.push_back(fields);
  return result;
}

}  // namespace seabed
