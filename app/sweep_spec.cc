#include <cmath>

#include "app/scenario_loader.h"
#include "app/sweep_internal.h"
#include "app/text_format.h"
#include "description/input_error.h"
#include "description/json_input.h"
#include "description/user_file.h"

namespace seabed {
namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace sweep_detail {

// parse_json_file's parse, from text.
ordered_json parse_json_text(const std::string& text, const fs::path& file) {
  try {
    return parse_json_input<ordered_json>(text);
  } catch (const JsonInputError& error) {
    throw InputError(file.string(), error.field(), error.problem());
  }
}

ordered_json parse_json_file(const fs::path& file) {
  return parse_json_text(read_user_text_file(file, "", kMaxSweepFileBytes), file);
}

std::uint64_t fnv1a(const std::string& text, std::uint64_t hash) {
  for (const unsigned char c : text) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

}  // namespace sweep_detail

using namespace sweep_detail;

namespace {

constexpr std::size_t kMaxRuns = 1000000;

// The scenario of the sweep file: beside it first, then in the project root
// (resolve_user_path, description/user_file.h).
fs::path resolve(const fs::path& sweep_file, const std::string& name) {
  std::string problem;
  const fs::path found = resolve_user_path(sweep_file, name, "scenario", "the sweep file", &problem);
  if (!problem.empty()) throw InputError(sweep_file.string(), "/scenario", problem);
  return found;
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
                     "{\"control.contact_threshold_N\": [5, 10, 15]}, got " + describe_json(grid));
  std::size_t total = 1;
  std::vector<std::vector<json>> axes;
  for (const auto& [path, values] : grid.items()) {
    const std::string field = "/grid/" + json_pointer_token(path);
    if (!values.is_array() || values.empty())
      throw InputError(file.string(), field, "expected a non-empty array of values, got " + describe_json(values));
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
                                       describe_json(random));
  for (const auto& [key, value] : random.items())
    if (key != "seed" && key != "count" && key != "ranges")
      throw InputError(f, "/random/" + json_pointer_token(key), "unknown key \"" + key + "\"; keys: seed, count, ranges");
  for (const char* key : {"seed", "count", "ranges"})
    if (!random.contains(key)) throw InputError(f, "/random", std::string("missing \"") + key + "\"");
  const ordered_json& seed = random["seed"];
  if (!is_integer(seed) || seed.get<double>() < 0 || seed.get<double>() > 9007199254740992.0)
    throw InputError(f, "/random/seed", "expected an integer in [0, 2^53], got " + describe_json(seed));
  const ordered_json& count = random["count"];
  if (!is_integer(count) || count.get<double>() < 1 || count.get<double>() > static_cast<double>(kMaxRuns))
    throw InputError(f, "/random/count", "expected an integer in [1, " + std::to_string(kMaxRuns) + "], got " +
                                             describe_json(count));
  const ordered_json& ranges = random["ranges"];
  if (!ranges.is_object() || ranges.empty())
    throw InputError(f, "/random/ranges", "expected an object of swept paths, each with [lo, hi], got " +
                                              describe_json(ranges));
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
      throw InputError(f, field, "expected [lo, hi], two finite numbers with lo <= hi, got " + describe_json(range));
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

}  // namespace

bool is_sweep_file(const fs::path& file) {
  try {
    const ordered_json doc = parse_json_input<ordered_json>(read_user_text_file(file, "", kMaxSweepFileBytes));
    return doc.is_object() && (doc.contains("grid") || doc.contains("random"));
  } catch (const std::exception&) {
    return false;
  }
}

SweepSpec load_sweep(const fs::path& file) {
  return load_sweep_text(read_user_text_file(file, "", kMaxSweepFileBytes), file);
}

SweepSpec load_sweep_text(const std::string& text, const fs::path& file) {
  const std::string f = file.string();
  const ordered_json doc = parse_json_text(text, file);
  if (!doc.is_object())
    throw InputError(f, "", "expected a JSON object with \"scenario\" and \"grid\" or \"random\", got " +
                                describe_json(doc));
  for (const auto& [key, value] : doc.items())
    if (key != "scenario" && key != "grid" && key != "random" && key != "overrides" && key != "description")
      throw InputError(f, "/" + json_pointer_token(key),
                       "unknown key \"" + key + "\"; keys: scenario, grid, random, overrides, description");
  SweepSpec spec;
  spec.file = file;
  if (!doc.contains("scenario") || !doc["scenario"].is_string() || doc["scenario"].get<std::string>().empty())
    throw InputError(f, "/scenario", "expected the path of a scenario file (a string)" +
                                         (doc.contains("scenario") ? ", got " + describe_json(doc["scenario"]) : ""));
  spec.scenario = resolve(file, doc["scenario"].get<std::string>());
  if (doc.contains("grid") == doc.contains("random"))
    throw InputError(f, "", "expected exactly one of \"grid\" and \"random\"");
  if (doc.contains("overrides")) {
    const ordered_json& overrides = doc["overrides"];
    if (!overrides.is_object())
      throw InputError(f, "/overrides", "expected an object {path: value}, got " + describe_json(overrides));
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

std::string sweep_id(const SweepSpec& spec) {
  std::string scenario_text;
  try {
    scenario_text = read_user_text_file(spec.scenario, "", kMaxSweepFileBytes);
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

}  // namespace seabed
