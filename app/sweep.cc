#include "app/sweep.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "app/interrupt.h"
#include "app/output_file.h"
#include "app/report.h"
#include "app/run_command.h"
#include "app/scenario_loader.h"
#include "app/session.h"
#include "app/text_format.h"
#include "description/input_error.h"
#include "description/resources.h"
#include "description/user_file.h"
#include "description/json_input.h"
#include "web/web_assets.h"

namespace seabed {
namespace fs = std::filesystem;
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

constexpr std::size_t kMaxRuns = 1000000;

// What is wrong with `file` as a file to read, or "" when it is a regular
// file (description/user_file.h: "no such file", "is a directory", "too many
// levels of symbolic links", ...); never throws.
std::string unreadable_because(const fs::path& file) { return user_file_problem(file); }

// Sweep CSVs may be larger than the 64 MiB of an input file (a million runs
// is about 200 MiB), so they are read here with a cap of their own.
constexpr std::uintmax_t kMaxInputBytes = 256ull << 20;  // a sweep CSV of a million runs is ~200 MiB

std::string read_text(const fs::path& file) {
  const std::string problem = unreadable_because(file);
  if (!problem.empty()) throw InputError(file.string(), "", problem);
  std::error_code error;
  const std::uintmax_t size = fs::file_size(file, error);
  if (!error && size > kMaxInputBytes)
    throw InputError(file.string(), "", "is " + std::to_string(size >> 20) + " MiB; the limit is " +
                                            std::to_string(kMaxInputBytes >> 20) + " MiB");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw InputError(file.string(), "", std::string("cannot read the file: ") + std::strerror(errno));
  return text.str();
}

// JSON with comments; a syntax error names its line and column, nesting
// too deep and a repeated key their JSON pointer (description/json_input.h).
ordered_json parse_json_text(const std::string& text, const fs::path& file) {
  try {
    return parse_json_input<ordered_json>(text);
  } catch (const JsonInputError& error) {
    throw InputError(file.string(), error.field(), error.problem());
  }
}

ordered_json parse_json_file(const fs::path& file) { return parse_json_text(read_text(file), file); }

std::string describe(const ordered_json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return std::string(value.type_name()) + " " + text;
}

// A path of the sweep file, beside it first, then in the project root.
fs::path resolve(const fs::path& sweep_file, const std::string& name) {
  const fs::path path(name);
  const auto fail = [&](const std::string& problem) {
    throw InputError(sweep_file.string(), "/scenario", "scenario \"" + name + "\" " + problem);
  };
  if (path.is_absolute()) {
    const std::string problem = unreadable_because(path);
    if (!problem.empty()) fail(problem);
    return path;
  }
  const fs::path beside = (sweep_file.parent_path() / path).lexically_normal();
  const fs::path root = (resource_root() / path).lexically_normal();
  const std::string beside_problem = unreadable_because(beside);
  if (beside_problem.empty()) {
    std::error_code error;
    const fs::path absolute = fs::absolute(beside, error);
    return error ? beside : absolute;
  }
  // Something that exists beside the sweep file but cannot be read is that
  // file's problem, not "not found".
  if (!user_file_missing(beside)) fail("(" + beside.string() + ") " + beside_problem);
  const std::string root_problem = unreadable_because(root);
  if (root_problem.empty()) return root;
  if (!user_file_missing(root)) fail("(" + root.string() + ") " + root_problem);
  fail("not found: tried " + beside.string() + " (beside the sweep file) and " + root.string() +
       " (the project root)");
  return {};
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
      // A header cut short (a write that never finished) makes an empty table,
      // as a 0-byte file does: nothing of it was a row.
      if (!complete) {
        table.clean = false;
        break;
      }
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

void write_text_file(const fs::path& path, const std::string& text) { write_file_durably(path, text); }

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

SweepSpec load_sweep(const fs::path& file) { return load_sweep_text(read_text(file), file); }

SweepSpec load_sweep_text(const std::string& text, const fs::path& file) {
  const std::string f = file.string();
  const ordered_json doc = parse_json_text(text, file);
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

// --- the manifest ------------------------------------------------------------------

namespace {

// FNV-1a, 64 bits: the same on every platform.
std::uint64_t fnv1a(const std::string& text, std::uint64_t hash = 0xcbf29ce484222325ULL) {
  for (const unsigned char c : text) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

constexpr const char* kManifestFormat = "seabed-sweep-manifest/1";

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

// The rows of `table` that are not this sweep's run (index past the end, or
// swept values that differ) or not of `shard`; each with why.
std::vector<std::string> foreign_rows(const CsvTable& table, const SweepSpec& spec, const Shard* shard) {
  std::vector<std::string> problems;
  for (const auto& [index, fields] : table.rows) {
    if (index < 0 || static_cast<std::size_t>(index) >= spec.values.size()) {
      problems.push_back("run " + std::to_string(index) + " is not a run of this sweep (" +
                         std::to_string(spec.values.size()) + " runs)");
      continue;
    }
    if (shard != nullptr && index % shard->count != shard->index) {
      problems.push_back("run " + std::to_string(index) + " is not of shard " + std::to_string(shard->index + 1) +
                         "/" + std::to_string(shard->count));
      continue;
    }
    for (std::size_t p = 0; p < spec.parameters.size(); ++p) {
      const std::string expected = value_text(spec.values[static_cast<std::size_t>(index)][p]);
      if (fields[1 + p] != expected) {
        problems.push_back("run " + std::to_string(index) + " has " + spec.parameters[p] + " = " +
                           fields[1 + p].substr(0, 40) + ", the sweep " + expected.substr(0, 40));
        break;
      }
    }
  }
  return problems;
}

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

std::string sweep_id(const SweepSpec& spec) {
  std::string scenario_text;
  try {
    scenario_text = read_text(spec.scenario);
  } catch (const InputError&) {
    // load_sweep checked it; a file gone since changes the id, as it should
  }
  std::uint64_t h = fnv1a("seabed-sweep/1\n");
  h = fnv1a(scenario_text + "\n", h);
  for (const std::string& o : spec.overrides) h = fnv1a(o + "\n", h);
  for (const std::string& p : spec.parameters) h = fnv1a(p + "\n", h);
  for (const std::vector<json>& run : spec.values)
    for (const json& v : run) h = fnv1a(v.dump() + "\n", h);
  return printf_string("%016llx", static_cast<unsigned long long>(h));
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

// --- the commands -----------------------------------------------------------------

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
      std::printf("seabed sweep: --restart: the earlier results are in %s\n", aside.string().c_str());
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
  write_text_file(csv_path, table_text(existing));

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
    std::fprintf(stderr,
                 "seabed sweep: stopped: %s; the %zu runs recorded before are kept in %s, and the same command "
                 "runs the rest once the file can be written\n",
                 write_error->what(), table.rows.size(), csv_path.string().c_str());
    throw *write_error;
  }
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

namespace {

// "sweep.shard-K-of-M.csv" -> {K-1, M}; nullopt for any other name.
std::optional<Shard> shard_of_name(const fs::path& file) {
  static const std::regex pattern(R"(sweep\.shard-([0-9]{1,6})-of-([0-9]{1,6})\.csv)");
  std::smatch match;
  const std::string name = file.filename().string();
  if (!std::regex_match(name, match, pattern)) return std::nullopt;
  const int k = std::stoi(match[1].str()), m = std::stoi(match[2].str());
  if (k < 1 || k > m) return std::nullopt;
  return Shard{k - 1, m};
}

}  // namespace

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
    std::fprintf(stderr,
                 "seabed sweep merge: incomplete: %zu of %zu runs missing (runs %s); nothing written. Run the "
                 "missing shards again (`seabed sweep status DIR` lists them), or give --partial to merge what "
                 "is there\n",
                 missing.size(), *runs, index_ranges(missing).c_str());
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
  write_text_file(out, table_text(merged));
  fs::path html = out;
  html.replace_extension(".html");
  write_text_file(html, sweep_html(merged, out.stem().string()));
  std::printf("seabed sweep merge: %zu runs from %zu files into %s (and %s)\n", merged.rows.size(), inputs.size(),
              out.string().c_str(), html.string().c_str());
  if (!missing.empty())
    std::fprintf(stderr, "seabed sweep merge: --partial: %zu of %zu runs missing (runs %s)\n", missing.size(), *runs,
                 index_ranges(missing).c_str());
  else if (!runs)
    std::fprintf(stderr, "seabed sweep merge: --partial: completeness not checked (no manifest, no --sweep)\n");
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
