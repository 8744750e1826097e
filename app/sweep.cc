#include "app/sweep.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "app/interrupt.h"
#include "app/report.h"
#include "app/run_command.h"
#include "app/scenario_loader.h"
#include "app/session.h"
#include "app/text_format.h"
#include "description/input_error.h"
#include "description/json_input.h"
#include "web/web_assets.h"

namespace seabed {
namespace fs = std::filesystem;
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

constexpr std::size_t kMaxRuns = 1000000;

std::string read_text(const fs::path& file) {
  std::error_code error;
  if (!fs::is_regular_file(file, error)) throw InputError(file.string(), "", "no such file");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw InputError(file.string(), "", "cannot read the file");
  return text.str();
}

// JSON with comments; a syntax error names its line and column, nesting
// too deep and a repeated key their JSON pointer (description/json_input.h).
ordered_json parse_json_file(const fs::path& file) {
  const std::string text = read_text(file);
  try {
    return parse_json_input<ordered_json>(text);
  } catch (const JsonInputError& error) {
    throw InputError(file.string(), error.field(), error.problem());
  }
}

std::string describe(const ordered_json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return std::string(value.type_name()) + " " + text;
}

// A path of the sweep file, beside it first, then in the project root.
fs::path resolve(const fs::path& sweep_file, const std::string& name) {
  const fs::path path(name);
  if (path.is_absolute()) {
    if (!fs::is_regular_file(path))
      throw InputError(sweep_file.string(), "/scenario", "scenario \"" + name + "\" not found");
    return path;
  }
  const fs::path beside = (sweep_file.parent_path() / path).lexically_normal();
  const fs::path root = (fs::path(SEABED_SOURCE_ROOT) / path).lexically_normal();
  if (fs::is_regular_file(beside)) return fs::absolute(beside);
  if (fs::is_regular_file(root)) return root;
  throw InputError(sweep_file.string(), "/scenario",
                   "scenario \"" + name + "\" not found: tried " + beside.string() +
                       " (beside the sweep file) and " + root.string() + " (the project root)");
}

bool is_integer(const ordered_json& v) {
  return v.is_number_integer() || (v.is_number_float() && std::isfinite(v.get<double>()) &&
                                   std::floor(v.get<double>()) == v.get<double>());
}

// SplitMix64: a small generator whose numbers are the same everywhere.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)

 private:
  std::uint64_t state_;
};

void read_grid(const fs::path& file, const ordered_json& grid, SweepSpec* spec) {
  if (!grid.is_object() || grid.empty())
    throw InputError(file.string(), "/grid",
                     "expected an object of swept paths, each with an array of values, e.g. "
                     "{\"control.contact_threshold_N\": [5, 10, 15]}, got " + describe(grid));
  std::size_t total = 1;
  std::vector<std::vector<json>> axes;
  for (const auto& [path, values] : grid.items()) {
    const std::string field = "/grid/" + json_pointer_token(path);
    if (!values.is_array() || values.empty())
      throw InputError(file.string(), field, "expected a non-empty array of values, got " + describe(values));
    if (total > kMaxRuns / values.size())
      throw InputError(file.string(), field, "the grid has more than " + std::to_string(kMaxRuns) + " runs");
    total *= values.size();
    spec->parameters.push_back(path);
    std::vector<json> axis;
    for (const auto& v : values) axis.push_back(json::parse(v.dump()));
    axes.push_back(std::move(axis));
  }
  // Cartesian product, the last parameter fastest.
  spec->values.resize(total);
  for (std::size_t run = 0; run < total; ++run) {
    std::size_t rest = run;
    std::vector<json> values(axes.size());
    for (std::size_t p = axes.size(); p-- > 0;) {
      values[p] = axes[p][rest % axes[p].size()];
      rest /= axes[p].size();
    }
    spec->values[run] = std::move(values);
  }
}

void read_random(const fs::path& file, const ordered_json& random, SweepSpec* spec) {
  const std::string f = file.string();
  if (!random.is_object())
    throw InputError(f, "/random", "expected {\"seed\": .., \"count\": .., \"ranges\": {path: [lo, hi]}}, got " +
                                       describe(random));
  for (const auto& [key, value] : random.items())
    if (key != "seed" && key != "count" && key != "ranges")
      throw InputError(f, "/random/" + json_pointer_token(key), "unknown key \"" + key + "\"; keys: seed, count, ranges");
  for (const char* key : {"seed", "count", "ranges"})
    if (!random.contains(key)) throw InputError(f, "/random", std::string("missing \"") + key + "\"");
  const ordered_json& seed = random["seed"];
  if (!is_integer(seed) || seed.get<double>() < 0 || seed.get<double>() > 9007199254740992.0)
    throw InputError(f, "/random/seed", "expected an integer in [0, 2^53], got " + describe(seed));
  const ordered_json& count = random["count"];
  if (!is_integer(count) || count.get<double>() < 1 || count.get<double>() > static_cast<double>(kMaxRuns))
    throw InputError(f, "/random/count", "expected an integer in [1, " + std::to_string(kMaxRuns) + "], got " +
                                             describe(count));
  const ordered_json& ranges = random["ranges"];
  if (!ranges.is_object() || ranges.empty())
    throw InputError(f, "/random/ranges", "expected an object of swept paths, each with [lo, hi], got " +
                                              describe(ranges));
  struct Range {
    double lo, hi;
    bool integer;
  };
  std::vector<Range> bounds;
  for (const auto& [path, range] : ranges.items()) {
    const std::string field = "/random/ranges/" + json_pointer_token(path);
    if (!range.is_array() || range.size() != 2 || !range[0].is_number() || !range[1].is_number() ||
        !std::isfinite(range[0].get<double>()) || !std::isfinite(range[1].get<double>()) ||
        range[0].get<double>() > range[1].get<double>())
      throw InputError(f, field, "expected [lo, hi], two finite numbers with lo <= hi, got " + describe(range));
    spec->parameters.push_back(path);
    bounds.push_back({range[0].get<double>(), range[1].get<double>(),
                      range[0].is_number_integer() && range[1].is_number_integer()});
  }
  SplitMix64 generator(static_cast<std::uint64_t>(seed.get<double>()));
  spec->values.resize(static_cast<std::size_t>(count.get<double>()));
  for (std::vector<json>& run : spec->values) {
    for (const Range& r : bounds) {
      const double u = generator.uniform();
      if (r.integer) {
        const double span = r.hi - r.lo + 1.0;
        run.emplace_back(static_cast<std::int64_t>(std::min(r.hi, r.lo + std::floor(u * span))));
      } else {
        run.emplace_back(r.lo + u * (r.hi - r.lo));
      }
    }
  }
}

// --- the CSV -----------------------------------------------------------------

const char* const kMetricColumns[] = {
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

std::vector<std::string> csv_header(const SweepSpec& spec) {
  std::vector<std::string> h = {"run"};
  h.insert(h.end(), spec.parameters.begin(), spec.parameters.end());
  h.insert(h.end(), std::begin(kMetricColumns), std::end(kMetricColumns));
  return h;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"')
      out += "\"\"";
    else
      out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

std::string csv_line(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) line += ',';
    line += csv_field(fields[i]);
  }
  return line + "\n";
}

// One line (no newline) into fields; quotes as csv_field writes them.
std::vector<std::string> parse_csv_line(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

struct CsvTable {
  std::vector<std::string> header;
  std::map<long, std::vector<std::string>> rows;  // by run index
  bool clean = true;  // false: a partial or malformed line was dropped
};

bool parse_index(const std::string& text, long* index) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return false;
  *index = std::stol(text);
  return true;
}

CsvTable read_csv(const fs::path& file) {
  CsvTable table;
  const std::string text = read_text(file);
  std::istringstream lines(text);
  std::string line;
  bool first = true;
  std::size_t consumed = 0;
  while (std::getline(lines, line)) {
    consumed += line.size() + 1;
    const bool complete = consumed <= text.size();  // the last line had its newline
    if (first) {
      table.header = parse_csv_line(line);
      first = false;
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> fields = parse_csv_line(line);
    long index = 0;
    if (!complete || fields.size() != table.header.size() || !parse_index(fields[0], &index)) {
      table.clean = false;
      continue;
    }
    table.rows[index] = std::move(fields);
  }
  return table;
}

void write_text_file(const fs::path& path, const std::string& text) {
  const fs::path temporary = path.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw InputError("", "--out", "cannot write " + temporary.string());
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) throw InputError("", "--out", "cannot write " + path.string() + ": " + error.message());
}

std::string table_text(const CsvTable& table) {
  std::string text = csv_line(table.header);
  for (const auto& [index, fields] : table.rows) text += csv_line(fields);
  return text;
}

std::string shortest(double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
  return json(value).dump();
}

std::string value_text(const json& value) { return value.is_string() ? value.get<std::string>() : value.dump(); }

std::vector<std::string> row_of(const SweepSpec& spec, std::size_t run, const Metrics* m,
                                const std::string& error) {
  std::vector<std::string> r = {std::to_string(run)};
  for (const json& v : spec.values[run]) r.push_back(value_text(v));
  if (m == nullptr) {
    r.insert(r.end(), std::size(kMetricColumns) - 3, "");
    r.push_back("error");
    r.push_back(error);
    r.push_back("");
    return r;
  }
  r.push_back(shortest(joint_norm(m->joint_error_rms_rad)));
  r.push_back(shortest(joint_norm(m->joint_error_max_rad)));
  r.push_back(shortest(joint_norm(m->joint_error_final_rad)));
  r.push_back(shortest(m->cartesian_error_max_m));
  r.push_back(shortest(m->cartesian_error_final_m));
  const std::vector<double>& pp = m->steady_state.joint_error_pp_rad;
  r.push_back(shortest(pp.empty() ? 0.0 : *std::max_element(pp.begin(), pp.end())));
  r.push_back(shortest(m->steady_state.cartesian_error_pp_m));
  r.push_back(shortest(m->execution_time_s));
  r.push_back(shortest(m->contact.max_true_force_N));
  r.push_back(shortest(m->contact.max_estimated_force_N));
  r.push_back(shortest(m->contact.mode_entered_s));
  r.push_back(shortest(m->detection.detection_delay_s));
  r.push_back(shortest(m->detection.peak_force_before_detection_N));
  r.push_back(std::to_string(m->detection.false_triggers));
  // Over the phantoms: the largest forces, and whether every verdict passed.
  double peak = 0.0, held = 0.0;
  bool safe = true;
  for (const PhantomContact& c : m->safety) {
    peak = std::max(peak, c.peak_force_N);
    held = std::max(held, c.quasi_static_force_N);
    safe = safe && c.pass;
  }
  r.push_back(shortest(peak));
  r.push_back(shortest(held));
  r.push_back(m->safety.empty() ? "" : (safe ? "1" : "0"));
  r.push_back(shortest(m->sim_time_s));
  r.push_back(m->safety.empty() ? "none" : (safe ? "pass" : "fail"));
  r.push_back(m->pass ? "pass" : "fail");
  std::string failed;
  for (const std::string& f : m->failed_expectations) failed += (failed.empty() ? "" : "; ") + f;
  r.push_back(failed);
  r.push_back(printf_string("%.3f", m->wall_time_s));
  return r;
}

// --- sweep.html ----------------------------------------------------------------

std::string sweep_html(const CsvTable& table, const std::string& title) {
  // The parameters are the columns between "run" and the metrics.
  const std::size_t parameters = table.header.size() - 1 - std::size(kMetricColumns);
  json rows = json::array();
  for (const auto& [index, fields] : table.rows) rows.push_back(fields);
  const json data = {{"title", title},
                     {"columns", table.header},
                     {"parameters", parameters},
                     {"rows", rows}};
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<title>" << escape_markup("seabed sweep: " + title) << "</title>\n"
    << "<!-- uPlot, inlined below:\n" << web_assets::uplot_license() << "-->\n"
    << "<style>\n" << web_assets::uplot_css() << "\n</style>\n"
    << "<style>\n" << web_assets::report_css() << "\n</style>\n</head>\n<body>\n"
    << "<header><h1>" << escape_markup(title) << " <small>sweep of " << table.rows.size()
    << " runs</small></h1></header>\n"
    << "<section><h2>Metrics against " << escape_markup(parameters > 0 ? table.header[1] : "run")
    << "</h2><div id=\"sweep-plots\" class=\"plots\"></div></section>\n"
    << "<section><h2>Runs</h2><table><thead><tr>";
  for (const std::string& c : table.header) h << "<th>" << escape_markup(c) << "</th>";
  h << "</tr></thead><tbody>\n";
  const std::size_t verdict_column = table.header.size() - 3, iso_column = verdict_column - 1;
  for (const auto& [index, fields] : table.rows) {
    h << "<tr>";
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const bool verdict = i == verdict_column || (i == iso_column && (fields[i] == "pass" || fields[i] == "fail"));
      h << (verdict ? (fields[i] == "pass" ? "<td class=\"pass\">" : "<td class=\"fail\">") : "<td>")
        << escape_markup(fields[i]) << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</tbody></table></section>\n"
    << "<script type=\"application/json\" id=\"seabed-sweep\">" << json_for_script(data.dump())
    << "</script>\n<script>\n" << web_assets::uplot_js() << "\n</script>\n<script>\n"
    << web_assets::sweep_js() << "\n</script>\n</body>\n</html>\n";
  return h.str();
}

// --- progress ------------------------------------------------------------------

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

int parse_positive(const std::string& text, const std::string& field) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos)
    throw InputError("", field, "expected a non-negative integer, got \"" + text + "\"");
  return std::stoi(text);
}

}  // namespace

// --- the sweep file ------------------------------------------------------------------

bool is_sweep_file(const fs::path& file) {
  try {
    const ordered_json doc = parse_json_input<ordered_json>(read_text(file));
    return doc.is_object() && (doc.contains("grid") || doc.contains("random"));
  } catch (const std::exception&) {
    return false;
  }
}

SweepSpec load_sweep(const fs::path& file) {
  const std::string f = file.string();
  const ordered_json doc = parse_json_file(file);
  if (!doc.is_object())
    throw InputError(f, "", "expected a JSON object with \"scenario\" and \"grid\" or \"random\", got " +
                                describe(doc));
  for (const auto& [key, value] : doc.items())
    if (key != "scenario" && key != "grid" && key != "random" && key != "overrides" && key != "description")
      throw InputError(f, "/" + json_pointer_token(key),
                       "unknown key \"" + key + "\"; keys: scenario, grid, random, overrides, description");
  SweepSpec spec;
  spec.file = file;
  if (!doc.contains("scenario") || !doc["scenario"].is_string() || doc["scenario"].get<std::string>().empty())
    throw InputError(f, "/scenario", "expected the path of a scenario file (a string)" +
                                         (doc.contains("scenario") ? ", got " + describe(doc["scenario"]) : ""));
  spec.scenario = resolve(file, doc["scenario"].get<std::string>());
  if (doc.contains("grid") == doc.contains("random"))
    throw InputError(f, "", "expected exactly one of \"grid\" and \"random\"");
  if (doc.contains("overrides")) {
    const ordered_json& overrides = doc["overrides"];
    if (!overrides.is_object())
      throw InputError(f, "/overrides", "expected an object {path: value}, got " + describe(overrides));
    for (const auto& [path, value] : overrides.items()) spec.overrides.push_back(path + "=" + value.dump());
  }
  if (doc.contains("grid")) {
    spec.kind = "grid";
    read_grid(file, doc["grid"], &spec);
  } else {
    spec.kind = "random";
    read_random(file, doc["random"], &spec);
  }
  return spec;
}

std::vector<std::string> sweep_run_overrides(const SweepSpec& spec, std::size_t run) {
  std::vector<std::string> overrides = spec.overrides;
  for (std::size_t p = 0; p < spec.parameters.size(); ++p)
    overrides.push_back(spec.parameters[p] + "=" + spec.values[run][p].dump());
  return overrides;
}

void check_sweep_runs(const SweepSpec& spec, const std::vector<std::size_t>& runs) {
  std::vector<std::size_t> all;
  if (runs.empty())
    for (std::size_t k = 0; k < spec.values.size(); ++k) all.push_back(k);
  for (const std::size_t run : runs.empty() ? all : runs) {
    try {
      load_scenario(spec.scenario, sweep_run_overrides(spec, run));
    } catch (const InputError& error) {
      std::string values;
      for (std::size_t p = 0; p < spec.parameters.size(); ++p)
        values += (p ? ", " : "") + spec.parameters[p] + "=" + spec.values[run][p].dump();
      throw InputError(spec.file.string(), "/" + spec.kind,
                       "run " + std::to_string(run) + " (" + values + "): " + error.what());
    }
  }
}

Shard select_shard(const std::string& shard_option, int shard_count,
                   const std::function<const char*(const char*)>& getenv) {
  Shard shard;
  if (!shard_option.empty()) {
    const std::size_t slash = shard_option.find('/');
    const std::string problem = "expected K/M with 1 <= K <= M, e.g. 2/4, got \"" + shard_option + "\"";
    if (slash == std::string::npos) throw InputError("", "--shard", problem);
    const int k = parse_positive(shard_option.substr(0, slash), "--shard");
    const int m = parse_positive(shard_option.substr(slash + 1), "--shard");
    if (k < 1 || m < 1 || k > m) throw InputError("", "--shard", problem);
    return {k - 1, m};
  }
  const char* slurm_id = getenv("SLURM_ARRAY_TASK_ID");
  const char* slurm_count = getenv("SLURM_ARRAY_TASK_COUNT");
  if (slurm_id != nullptr && slurm_count != nullptr) {
    const char* slurm_min = getenv("SLURM_ARRAY_TASK_MIN");
    const int id = parse_positive(slurm_id, "SLURM_ARRAY_TASK_ID");
    const int min = slurm_min != nullptr ? parse_positive(slurm_min, "SLURM_ARRAY_TASK_MIN") : 0;
    shard.count = parse_positive(slurm_count, "SLURM_ARRAY_TASK_COUNT");
    shard.index = id - min;
    if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count)
      throw InputError("", "SLURM_ARRAY_TASK_ID", "task " + std::string(slurm_id) + " (min " +
                                                      std::to_string(min) + ") is not one of " +
                                                      std::string(slurm_count) + " contiguous tasks");
    return shard;
  }
  const char* completion_index = getenv("JOB_COMPLETION_INDEX");
  if (completion_index != nullptr) {
    if (shard_count < 1)
      throw InputError("", "--shard-count",
                       "JOB_COMPLETION_INDEX is set: give the Job's completions as --shard-count M");
    shard.index = parse_positive(completion_index, "JOB_COMPLETION_INDEX");
    shard.count = shard_count;
    if (shard.index >= shard.count)
      throw InputError("", "JOB_COMPLETION_INDEX", std::string(completion_index) + " is not below --shard-count " +
                                                       std::to_string(shard_count));
    return shard;
  }
  if (shard_count > 0)
    throw InputError("", "--shard-count", "needs JOB_COMPLETION_INDEX in the environment (or use --shard K/M)");
  return shard;
}

std::string sweep_csv_name(const Shard& shard) {
  if (shard.count == 1) return "sweep.csv";
  return "sweep.shard-" + std::to_string(shard.index + 1) + "-of-" + std::to_string(shard.count) + ".csv";
}

// --- the commands -----------------------------------------------------------------

int sweep_command(const SweepOptions& options) {
  const InterruptGuard guard;
  if (options.jobs < 1) throw InputError("", "--jobs", "expected an integer >= 1");
  const SweepSpec spec = load_sweep(options.sweep);
  const Shard shard = select_shard(options.shard, options.shard_count, [](const char* name) { return std::getenv(name); });
  std::vector<std::size_t> mine;
  for (std::size_t k = 0; k < spec.values.size(); ++k)
    if (static_cast<int>(k % static_cast<std::size_t>(shard.count)) == shard.index) mine.push_back(k);
  check_sweep_runs(spec, mine);
  const std::string scenario_name = load_scenario(spec.scenario, spec.overrides).name;

  std::error_code error;
  fs::create_directories(options.out_dir, error);
  if (error || !fs::is_directory(options.out_dir))
    throw InputError("", "--out", "cannot create the folder " + options.out_dir.string());
  const fs::path csv_path = options.out_dir / sweep_csv_name(shard);
  const std::vector<std::string> header = csv_header(spec);
  std::set<long> done;
  if (fs::exists(csv_path)) {
    CsvTable existing = read_csv(csv_path);
    if (existing.header != header)
      throw InputError(csv_path.string(), "",
                       "its columns are not this sweep's (" + csv_line(existing.header).substr(0, 80) +
                           "...): it belongs to another sweep; use another --out");
    for (const auto& [index, fields] : existing.rows) done.insert(index);
    if (!existing.clean) write_text_file(csv_path, table_text(existing));  // drop a partial last line
  } else {
    write_text_file(csv_path, csv_line(header));
  }
  std::vector<std::size_t> pending;
  for (const std::size_t k : mine)
    if (!done.count(static_cast<long>(k))) pending.push_back(k);

  std::printf("seabed sweep: %s over %s, %zu runs", spec.file.string().c_str(), scenario_name.c_str(),
              spec.values.size());
  if (shard.count > 1) std::printf(", shard %d/%d: %zu runs", shard.index + 1, shard.count, mine.size());
  std::printf("; %zu already in %s, %zu to run with %d job%s\n", mine.size() - pending.size(),
              csv_path.string().c_str(), pending.size(), options.jobs, options.jobs == 1 ? "" : "s");
  std::fflush(stdout);

  std::ofstream csv(csv_path, std::ios::binary | std::ios::app);
  std::mutex csv_mutex;
  std::atomic<std::size_t> next{0};
  std::atomic<int> errors{0};
  Progress progress(pending.size(), ::isatty(STDOUT_FILENO) != 0);
  const auto worker = [&]() {
    for (;;) {
      const std::size_t slot = next++;
      if (slot >= pending.size() || InterruptGuard::signal_received() != 0) return;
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
        csv << csv_line(row);
        csv.flush();
      }
      progress.done(run, verdict, wall_s);
    }
  };
  std::vector<std::thread> workers;
  const int jobs = std::min<int>(options.jobs, std::max<int>(1, static_cast<int>(pending.size())));
  for (int j = 0; j < jobs; ++j) workers.emplace_back(worker);
  for (std::thread& w : workers) w.join();
  csv.close();

  const CsvTable table = read_csv(csv_path);
  if (InterruptGuard::signal_received() != 0) {
    std::printf("\nseabed sweep: interrupted; %zu of %zu runs in %s; run the same command again to resume\n",
                table.rows.size(), mine.size(), csv_path.string().c_str());
    return kInterruptedExitCode;
  }
  write_text_file(csv_path, table_text(table));  // in run order
  fs::path html_path = csv_path;
  html_path.replace_extension(".html");
  write_text_file(html_path, sweep_html(table, scenario_name));
  int failed = 0, unsafe = 0;
  for (const auto& [index, fields] : table.rows) {
    failed += fields[fields.size() - 3] == "pass" ? 0 : 1;
    unsafe += fields[fields.size() - 4] == "fail" ? 1 : 0;
  }
  std::printf("seabed sweep: %zu runs in %s (%d not passing, %d over an ISO/TS 15066 limit), summary in %s\n",
              table.rows.size(), csv_path.string().c_str(), failed, unsafe, html_path.string().c_str());
  // As `seabed run`: a run that does not pass (its verdict rules, its
  // expectations, or it could not be run) fails the sweep.
  return failed > 0 || errors > 0 ? 1 : 0;
}

int sweep_merge_command(const fs::path& out, const std::vector<fs::path>& inputs) {
  if (inputs.empty()) throw InputError("", "IN.csv", "expected at least one CSV to merge");
  CsvTable merged;
  std::map<long, fs::path> source;
  for (const fs::path& in : inputs) {
    const CsvTable table = read_csv(in);
    if (table.header.empty() || table.header[0] != "run")
      throw InputError(in.string(), "", "not a sweep CSV (its first column is not \"run\")");
    if (merged.header.empty())
      merged.header = table.header;
    else if (table.header != merged.header)
      throw InputError(in.string(), "", "its columns differ from those of " + inputs.front().string());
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
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
  write_text_file(out, table_text(merged));
  fs::path html = out;
  html.replace_extension(".html");
  write_text_file(html, sweep_html(merged, out.stem().string()));
  std::printf("seabed sweep merge: %zu runs from %zu files into %s (and %s)\n", merged.rows.size(), inputs.size(),
              out.string().c_str(), html.string().c_str());
  return 0;
}

}  // namespace seabed
