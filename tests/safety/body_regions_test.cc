#include "safety/body_regions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "description/input_error.h"

namespace seabed {
namespace {

// ISO/TS 15066:2016 Annex A, typed in from the standard's tables apart from
// the data file: Table A.2 (maximum permissible quasi-static force per body
// region, and the quasi-static pressure per specific area of it) and Table A.3
// (effective mass m_H and effective spring constant K). The pressures decide
// verdicts; the masses and spring constants decide the phantoms' impacts.
struct Expected {
  double force_N;
  std::vector<double> area_pressures_N_per_cm2;  // Table A.2, each specific area of the region
  double mass_kg;
  double k_N_per_mm;
  bool transient;  // Annex A's 2x transient allowance (none for skull, face, neck)
};

const std::map<std::string, Expected>& iso_table() {
  static const std::map<std::string, Expected> values = {
      // 1 middle of forehead, 2 temple
      {"skull_forehead", {130, {130, 110}, 4.4, 150, false}},
      // 3 masticatory muscle
      {"face", {65, {110}, 4.4, 75, false}},
      // 4 neck muscle, 5 seventh neck muscle
      {"neck", {150, {140, 210}, 1.2, 50, false}},
      // 6 shoulder joint, 7 fifth lumbar vertebra
      {"back_shoulders", {210, {160, 210}, 40, 35, true}},
      // 8 sternum, 9 pectoral muscle
      {"chest", {140, {120, 170}, 40, 25, true}},
      // 10 abdominal muscle
      {"abdomen", {110, {140}, 40, 10, true}},
      // 11 pelvic bone
      {"pelvis", {180, {210}, 40, 25, true}},
      // 12 deltoid muscle, 13 humerus
      {"upper_arm", {150, {190, 220}, 3, 30, true}},
      // 14 radial bone, 15 forearm muscle, 16 arm nerve
      {"forearm", {160, {190, 180, 180}, 2, 40, true}},
      // 17-25 forefinger pad D/ND, forefinger end joint D/ND, thenar eminence,
      // palm D/ND, back of the hand D/ND
      {"hand", {140, {300, 270, 280, 220, 200, 260, 260, 200, 190}, 0.6, 75, true}},
      // 26 thigh muscle, 27 kneecap
      {"thigh", {220, {250, 220}, 75, 50, true}},
      // 28 middle of the shin, 29 calf muscle
      {"lower_leg", {130, {220, 210}, 75, 60, true}}};
  return values;
}

TEST(BodyRegions, TheShippedTableHoldsIsoTs15066sForcesPressuresMassesAndSpringConstants) {
  const BodyRegionTable& table = iso_ts_15066();
  ASSERT_EQ(table.regions.size(), iso_table().size());
  EXPECT_NE(table.source.find("ISO/TS 15066:2016"), std::string::npos);
  for (const auto& [name, e] : iso_table()) {
    SCOPED_TRACE(name);
    const BodyRegion* r = table.find(name);
    ASSERT_NE(r, nullptr);
    EXPECT_EQ(r->quasi_static_force_N, e.force_N);
    // A region's pressure limit is its most sensitive area's (the lowest).
    const double lowest = *std::min_element(e.area_pressures_N_per_cm2.begin(), e.area_pressures_N_per_cm2.end());
    EXPECT_EQ(r->quasi_static_pressure_N_per_cm2, lowest);
    EXPECT_EQ(r->effective_mass_kg, e.mass_kg);
    EXPECT_EQ(r->spring_constant_N_per_m, 1e3 * e.k_N_per_mm);
    EXPECT_EQ(r->transient_allowed, e.transient);
    EXPECT_EQ(r->transient_force_N(), e.transient ? 2.0 * e.force_N : e.force_N);
    EXPECT_EQ(r->transient_pressure_N_per_cm2(), e.transient ? 2.0 * lowest : lowest);
  }
}

const char* kValid = R"({"format": "seabed-body-regions/1", "source": "test",
  "regions": [{"name": "hand", "title": "Hands", "quasi_static_force_N": 140,
               "quasi_static_pressure_N_per_cm2": 190, "transient_allowed": true,
               "effective_mass_kg": 0.6, "spring_constant_N_per_mm": 75}]})";

std::string replaced(const std::string& what, const std::string& with) {
  std::string text = kValid;
  const auto at = text.find(what);
  EXPECT_NE(at, std::string::npos) << what;
  return text.replace(at, what.size(), with);
}

void expect_error(const std::string& text, const std::string& field, const std::string& words) {
  try {
    parse_body_region_table(text, "regions.json");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), "regions.json");
    EXPECT_EQ(error.field(), field);
    EXPECT_NE(error.problem().find(words), std::string::npos) << error.problem();
  }
}

TEST(BodyRegions, ATableFileIsParsedWithItsSpringConstantInNPerM) {
  const BodyRegionTable table = parse_body_region_table(kValid, "regions.json");
  ASSERT_EQ(table.regions.size(), 1u);
  EXPECT_EQ(table.regions[0].spring_constant_N_per_m, 75000.0);
  EXPECT_EQ(table.find("forearm"), nullptr);
}

TEST(BodyRegions, BadTablesAreRejectedNamingTheFileAndTheField) {
  expect_error(replaced("\"quasi_static_force_N\": 140", "\"quasi_static_force_N\": -1"),
               "/regions/0/quasi_static_force_N", "positive number");
  expect_error(replaced("\"transient_allowed\": true", "\"transient_allowed\": 1"),
               "/regions/0/transient_allowed", "true or false");
  expect_error(replaced("\"effective_mass_kg\": 0.6, ", ""), "/regions/0",
               "missing required key \"effective_mass_kg\"");
  expect_error(replaced("\"title\"", "\"titel\""), "/regions/0/titel", "unknown key");
  expect_error(replaced("seabed-body-regions/1", "other/2"), "/format", "seabed-body-regions/1");
  expect_error(replaced("\"source\": \"test\",", "\"source\": \"test\", \"extra\": 1,"), "/extra",
               "unknown key");
  expect_error("[1]", "", "JSON object");
  expect_error("{", "", "not valid JSON");
}

}  // namespace
}  // namespace seabed
