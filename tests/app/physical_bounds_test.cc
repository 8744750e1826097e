// Positive quantities have physical lower bounds, not just "> 0", and no
// subnormal number from the user passes (a mass or a scale of 1e-320 used to
// validate and then diverge at once, a contact area of 1e-320 wrote "inf
// N/cm2", and a 0.4 ms run ran no period and passed). The loader in-process,
// and the built CLI for `run` and `hold`.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "app/scenario_loader.h"
#include "description/input_error.h"
#include "description/robot_description.h"
#include "tests/app/cli_runner.h"
#include "tests/support/test_folder.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;

const fs::path kRoot = SEABED_SOURCE_ROOT;
const fs::path kInline = kRoot / "tests/data/scenarios/inline.json";

const char* const kBody =
    R"("duration_s": 2,
       "trajectory": {"start_q_deg": [0, 30, 60, 90], "waypoints": [{"q_deg": [0, 40, 60, 80]}]})";

std::string with(const std::string& extra) {
  return std::string(R"({"name": "bounds", )") + kBody + (extra.empty() ? "" : ", " + extra) + "}";
}

std::string load_error(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_scenario(text, kInline, overrides);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

#define EXPECT_REFUSED(message, ...)                                                       \
  do {                                                                                     \
    const std::string m = (message);                                                       \
    for (const char* part : {__VA_ARGS__}) EXPECT_NE(m.find(part), std::string::npos) << part << " not in: " << m; \
  } while (false)

const char* const kPayload =
    R"("world": {"obstacles": [{"name": "p", "shape": "sphere", "radius_m": 0.03,
                               "position_m": [0.5, 0, 0.03], "mass_kg": %s}]})";
const char* const kPhantom =
    R"("world": {"phantoms": [{"name": "h", "region": "hand", "mode": "free", "radius_m": 0.05,
                              "position_m": [0.5, 0, 0.1], "contact_area_cm2": %s}]})";

std::string fill(const char* pattern, const std::string& value) {
  std::string s = pattern;
  s.replace(s.find("%s"), 2, value);
  return s;
}

TEST(PhysicalBounds, ASubnormalNumberIsRefusedWhereverItIs) {
  EXPECT_REFUSED(load_error(with(fill(kPayload, "1e-320"))), "/world/obstacles/0/mass_kg", "subnormal");
  // Even where 0 and small values are fine (a friction coefficient in [0, 10]).
  EXPECT_REFUSED(load_error(with(R"("world": {"obstacles": [{"name": "t", "shape": "box", "size_m": [1, 1, 0.1],
      "position_m": [0.5, 0, -0.05], "material": {"friction": 4e-310}}]})")),
                 "/world/obstacles/0/material/friction", "subnormal");
  EXPECT_REFUSED(load_error(with(""), {"model_errors.transmission_scale=1e-320"}), "transmission_scale",
                 "subnormal");
  EXPECT_REFUSED(load_error(with(""), {"model_errors.motor_offset_deg.1=-2e-315"}), "motor_offset_deg",
                 "subnormal");
}

TEST(PhysicalBounds, AMassHasALowerBoundInKg) {
  EXPECT_REFUSED(load_error(with(fill(kPayload, "1e-6"))), "/world/obstacles/0/mass_kg", "0.001", "kg");
  EXPECT_EQ(load_error(with(fill(kPayload, "0.001"))), "");
  EXPECT_EQ(load_error(with(fill(kPayload, "0"))), "");  // fixed in the world
}

TEST(PhysicalBounds, AContactAreaHasALowerBoundInSquareCentimetres) {
  EXPECT_REFUSED(load_error(with(fill(kPhantom, "0.001"))), "/world/phantoms/0/contact_area_cm2", "0.01", "cm^2");
  EXPECT_EQ(load_error(with(fill(kPhantom, "0.01"))), "");
}

TEST(PhysicalBounds, ModelErrorScalesStayWithinAPhysicalFactor) {
  for (const char* key : {"gravity_scale", "stiffness_scale", "transmission_scale", "friction_scale"}) {
    EXPECT_REFUSED(load_error(with(""), {std::string("model_errors.") + key + "=0.01"}), key, "[0.1, 10]");
    EXPECT_EQ(load_error(with(""), {std::string("model_errors.") + key + "=0.1"}), "") << key;
  }
}

TEST(PhysicalBounds, ARunShorterThanOneControlPeriodIsAnError) {
  EXPECT_REFUSED(load_error(with(""), {"duration_s=0.0004"}), "/duration_s", "one control period", "0.001 s");
  EXPECT_REFUSED(load_error(with(R"("physics": {"control_period_s": 0.005})"), {"duration_s=0.004"}),
                 "/duration_s", "0.005 s");
  EXPECT_EQ(load_error(with(""), {"duration_s=0.001"}), "");
}

TEST(PhysicalBounds, LengthsAndSegmentTimesHaveLowerBounds) {
  EXPECT_REFUSED(load_error(with(R"("world": {"obstacles": [{"name": "b", "shape": "sphere", "radius_m": 1e-9,
      "position_m": [0.5, 0, 0.5]}]})")),
                 "/world/obstacles/0/radius_m", "0.0001", "m");
  EXPECT_REFUSED(load_error(R"({"name": "w", "duration_s": 2, "trajectory": {"start_q_deg": [0, 30, 60, 90],
      "waypoints": [{"q_deg": [0, 40, 60, 80], "duration_s": 1e-9}]}})"),
                 "/trajectory/waypoints/0/duration_s", "0.001", "s");
}

class UrdfBounds : public testing::TestFolder {
 protected:
  UrdfBounds() : TestFolder("seabed_urdf_bounds_") {}

  // The one-joint robot with `from` replaced by `to` in its URDF.
  std::string load_error_with(const std::string& from, const std::string& to) {
    const fs::path source = kRoot / "tests/data/one_joint";
    fs::copy(source / "one_joint.drives.json", dir_, fs::copy_options::overwrite_existing);
    std::ifstream in(source / "one_joint.urdf");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    std::ofstream(dir_ / "one_joint.urdf") << text;
    try {
      load_robot_description(dir_ / "one_joint.urdf");
    } catch (const InputError& error) {
      return error.what();
    }
    return "";
  }
};

TEST_F(UrdfBounds, ALinkMassHasALowerBound) {
  EXPECT_REFUSED(load_error_with(R"(<mass value="1.0"/>)", R"(<mass value="1e-320"/>)"), "link 'arm'/inertial/mass",
                 "0.001 kg");
  EXPECT_REFUSED(load_error_with(R"(<mass value="1.0"/>)", R"(<mass value="1e-5"/>)"), "0.001 kg");
}

TEST_F(UrdfBounds, ASubnormalInertiaIsRefused) {
  EXPECT_REFUSED(load_error_with(R"(ixx="0.002")", R"(ixx="1e-320")"), "link 'arm'/inertial/inertia");
}

TEST_F(UrdfBounds, AVelocityLimitHasALowerBound) {
  EXPECT_REFUSED(load_error_with(R"(velocity="10.0")", R"(velocity="1e-320")"), "joint 'swing'/limit",
                 "rad/s");
}

class ShortRuns : public testing::TestFolder {
 protected:
  ShortRuns() : TestFolder("seabed_short_runs_") {}
  testing::CliResult seabed(const std::vector<std::string>& args) {
    testing::CliOptions options;
    options.cwd = dir_;
    return testing::run_seabed(args, options);
  }
};

TEST_F(ShortRuns, RunRefusesADurationBelowOnePeriodAndWritesNothing) {
  const testing::CliResult r = seabed({"run", (kRoot / "tests/data/scenarios/pick_short.json").string(), "--out",
                                       (dir_ / "o").string(), "--set", "duration_s=0.0004"});
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("/duration_s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0.001 s"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

TEST_F(ShortRuns, HoldRefusesADurationBelowOnePeriod) {
  const testing::CliResult r = seabed({"hold", "--duration", "0.0004"});
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("--duration"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0.001 s"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace seabed
