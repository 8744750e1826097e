#include "safety/body_regions.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "description/input_error.h"
#include "description/resources.h"
#include "description/user_file.h"
#include "description/json_input.h"

namespace seabed {
namespace {

using Json = nlohmann::json;

const std::set<std::string>& region_keys() {
  static const std::set<std::string> keys = {
      "name", "title", "quasi_static_force_N", "quasi_static_pressure_N_per_cm2",
      "transient_allowed", "effective_mass_kg", "spring_constant_N_per_mm", "sources",
      "pressure_area"};
  return keys;
}

// The values a region's `sources` may speak for.
const std::set<std::string>& sourced_keys() {
  static const std::set<std::string> keys = {"quasi_static_force_N", "quasi_static_pressure_N_per_cm2",
                                             "transient_allowed", "effective_mass_kg",
                                             "spring_constant_N_per_mm"};
  return keys;
}

class Reader {
 public:
  explicit Reader(std::filesystem::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw InputError(file_.string(), field, problem);
  }

  const Json& member(const Json& object, const std::string& key, const std::string& at) const {
    const auto it = object.find(key);
    if (it == object.end()) fail(at, "missing required key \"" + key + "\"");
    return *it;
  }

  std::string text(const Json& object, const std::string& key, const std::string& at) const {
    const Json& value = member(object, key, at);
    if (!value.is_string() || value.get_ref<const std::string&>().empty())
      fail(at + "/" + key, "expected a non-empty string, got " + value.dump());
    return value.get<std::string>();
  }

  double positive(const Json& object, const std::string& key, const std::string& at) const {
    const Json& value = member(object, key, at);
    if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() <= 0.0)
      fail(at + "/" + key, "expected a positive number, got " + value.dump());
    return value.get<double>();
  }

  bool boolean(const Json& object, const std::string& key, const std::string& at) const {
    const Json& value = member(object, key, at);
    if (!value.is_boolean()) fail(at + "/" + key, "expected true or false, got " + value.dump());
    return value.get<bool>();
  }

 private:
  std::filesystem::path file_;
};

}  // namespace

const BodyRegion* BodyRegionTable::find(const std::string& name) const {
  for (const BodyRegion& r : regions)
    if (r.name == name) return &r;
  return nullptr;
}

std::vector<std::string> BodyRegionTable::names() const {
  std::vector<std::string> out;
  for (const BodyRegion& r : regions) out.push_back(r.name);
  return out;
}

BodyRegionTable parse_body_region_table(const std::string& text,
                                        const std::filesystem::path& file) {
  const Reader reader(file);
  Json document;
  try {
    document = parse_json_input<Json>(text);
  } catch (const JsonInputError& error) {
    // A syntax error's line and column go in the text; depth and a repeated key name their pointer.
    if (error.kind() == JsonInputError::Kind::kSyntax) reader.fail("", "not valid JSON: " + error.message());
    reader.fail(error.field(), "not valid JSON: " + error.problem());
  }
  if (!document.is_object()) reader.fail("", "expected a JSON object at the top level");
  for (auto it = document.begin(); it != document.end(); ++it)
    if (it.key() != "format" && it.key() != "source" && it.key() != "provenance" &&
        it.key() != "sources" && it.key() != "regions")
      reader.fail("/" + it.key(), "unknown key (keys: format, source, provenance, sources, regions)");
  if (reader.text(document, "format", "") != "seabed-body-regions/1")
    reader.fail("/format", "expected \"seabed-body-regions/1\"");
  BodyRegionTable table;
  table.file = file;
  table.source = reader.text(document, "source", "");
  if (document.contains("sources")) {
    const Json& sources = document["sources"];
    if (!sources.is_object()) reader.fail("/sources", "expected an object of source ids and citations");
    for (auto it = sources.begin(); it != sources.end(); ++it) table.sources[it.key()] = reader.text(sources, it.key(), "/sources");
  }
  const Json& regions = reader.member(document, "regions", "");
  if (!regions.is_array() || regions.empty())
    reader.fail("/regions", "expected a non-empty array of body regions");
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const std::string at = "/regions/" + std::to_string(i);
    const Json& r = regions[i];
    if (!r.is_object()) reader.fail(at, "expected an object, got " + r.dump());
    for (auto it = r.begin(); it != r.end(); ++it)
      if (!region_keys().contains(it.key()))
        reader.fail(at + "/" + it.key(), "unknown key of a body region");
    BodyRegion region;
    region.name = reader.text(r, "name", at);
    if (table.find(region.name) != nullptr)
      reader.fail(at + "/name", "a region named \"" + region.name + "\" exists already");
    region.title = reader.text(r, "title", at);
    region.quasi_static_force_N = reader.positive(r, "quasi_static_force_N", at);
    region.quasi_static_pressure_N_per_cm2 =
        reader.positive(r, "quasi_static_pressure_N_per_cm2", at);
    region.transient_allowed = reader.boolean(r, "transient_allowed", at);
    region.effective_mass_kg = reader.positive(r, "effective_mass_kg", at);
    region.spring_constant_N_per_m = 1.0e3 * reader.positive(r, "spring_constant_N_per_mm", at);
    if (r.contains("pressure_area")) region.pressure_area = reader.text(r, "pressure_area", at);
    if (r.contains("sources")) {
      const Json& sources = r["sources"];
      if (!sources.is_object())
        reader.fail(at + "/sources", "expected an object: per value, an array of source ids");
      for (auto it = sources.begin(); it != sources.end(); ++it) {
        const std::string where = at + "/sources/" + it.key();
        if (!sourced_keys().contains(it.key())) reader.fail(where, "not a value of the region");
        if (!it.value().is_array()) reader.fail(where, "expected an array of source ids");
        for (const Json& id : it.value()) {
          if (!id.is_string() || !table.sources.contains(id.get<std::string>()))
            reader.fail(where, "expected ids of /sources, got " + id.dump());
          region.sources[it.key()].push_back(id.get<std::string>());
        }
      }
    }
    table.regions.push_back(std::move(region));
  }
  return table;
}

BodyRegionTable load_body_region_table(const std::filesystem::path& file) {
  return parse_body_region_table(read_user_text_file(file, "body-region table"), file);
}

const std::filesystem::path& iso_ts_15066_path() {
  static const std::filesystem::path path =
      resource_root() / "assets/safety/iso_ts_15066.json";
  return path;
}

const BodyRegionTable& iso_ts_15066() {
  static const BodyRegionTable table = load_body_region_table(iso_ts_15066_path());
  return table;
}

}  // namespace seabed
