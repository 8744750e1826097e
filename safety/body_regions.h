#pragma once
// Biomechanical limits and body model per body region of ISO/TS 15066:2016
// Annex A (Table A.2: permissible quasi-static force and pressure; Table A.3:
// effective mass and spring constant), loaded from a data file that names its
// sources (assets/safety/iso_ts_15066.json).
//
// Transient limits are twice the quasi-static ones where the standard allows
// it (not for the skull/forehead, the face and the neck: there the transient
// limit used here is the quasi-static one).

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace seabed {

struct BodyRegion {
  std::string name;                          // "hand", the key scenarios use
  std::string title;                         // "Hands and fingers"
  double quasi_static_force_N = 0.0;
  double quasi_static_pressure_N_per_cm2 = 0.0;
  bool transient_allowed = true;             // the 2x transient factor applies
  double effective_mass_kg = 0.0;
  double spring_constant_N_per_m = 0.0;      // the file gives N/mm
  std::string pressure_area;                 // the specific area whose pressure this is
  // Per value (the file's key), the ids of the table's sources it was checked against.
  std::map<std::string, std::vector<std::string>> sources;

  double transient_force_N() const {
    return transient_allowed ? 2.0 * quasi_static_force_N : quasi_static_force_N;
  }
  double transient_pressure_N_per_cm2() const {
    return transient_allowed ? 2.0 * quasi_static_pressure_N_per_cm2
                             : quasi_static_pressure_N_per_cm2;
  }
};

struct BodyRegionTable {
  std::string source;
  std::map<std::string, std::string> sources;  // id -> citation
  std::filesystem::path file;
  std::vector<BodyRegion> regions;

  // nullptr when there is no such region.
  const BodyRegion* find(const std::string& name) const;
  std::vector<std::string> names() const;
};

// Strict: unknown or missing keys, wrong types, non-positive values,
// duplicate names and a value citing a source the file does not list throw
// InputError naming the file and the field. `sources` (top level and per
// region) and `pressure_area` are optional.
BodyRegionTable parse_body_region_table(const std::string& text,
                                        const std::filesystem::path& file);
BodyRegionTable load_body_region_table(const std::filesystem::path& file);

// assets/safety/iso_ts_15066.json of the source tree, loaded once.
const std::filesystem::path& iso_ts_15066_path();
const BodyRegionTable& iso_ts_15066();

}  // namespace seabed
