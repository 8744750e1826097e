// Covers: app/scenario_reader.cc
#include "app/scenario_loader.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>
#include <set>
#include <string>
#include <vector>

#include "description/input_error.h"
#include "tests/support/test_folder.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;

const fs::path kRoot = SEABED_SOURCE_ROOT;
const fs::path kScenarios = kRoot / "tests/data/scenarios";
const fs::path kMalformed = kRoot / "tests/app/malformed";
const fs::path kBinary = fs::path(SEABED_BINARY_ROOT) / "app/seabed";
const fs::path kBioRob = kRoot / "assets/robots/biorob_x5/biorob_x5.urdf";

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
// Degrees to radians is one multiplication: the result is within an ulp or two.
constexpr double kConversionTolerance = 1e-14;
// Rotations are products of a few sines and cosines, each right to about 1e-16;
// a wrong axis or order errs by O(0.1) or more.
constexpr double kRotationTolerance = 1e-12;

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// The message of the InputError that loading throws; empty if it loads.
std::string load_error(const std::string& text, const std::vector<std::string>& overrides = {},
                       const fs::path& file = kScenarios / "inline.json") {
  try {
    parse_scenario(text, file, overrides);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

// A folder of its own for each test, removed afterwards.
class ScenarioPaths : public testing::TestFolder {
 protected:
  ScenarioPaths() : TestFolder("seabed_scenario_") {}
};

const char* const kMinimalBody =
    R"("duration_s": 2,
       "trajectory": {"start_q_deg": [0, 30, 60, 90], "waypoints": [{"q_deg": [0, 40, 60, 80]}]})";

std::string minimal_with(const std::string& extra) {
  return std::string(R"({"name": "inline", )") + kMinimalBody +
         (extra.empty() ? "" : ", " + extra) + "}";
}

TEST(ScenarioLoader, ConvertsEverySectionOfTheFullFixture) {
  const Scenario s = load_scenario(kScenarios / "full.json");
  EXPECT_EQ(s.name, "full");
  EXPECT_EQ(s.description, "Pick a payload from the table, push the arm on the way, put it back.");
  EXPECT_EQ(s.file, kScenarios / "full.json");
  EXPECT_EQ(s.robot, kBioRob.lexically_normal());
  EXPECT_EQ(s.duration_s, 6.5);
  EXPECT_EQ(s.control_period_s, 0.002);
  EXPECT_EQ(s.substeps, 4);
  EXPECT_EQ(s.gravity_m_per_s2, Eigen::Vector3d(0, 0, -9.5));
  EXPECT_EQ(s.spring_stiffness_scale, 2.0);
  EXPECT_EQ(s.solver_iterations, 40);
  EXPECT_EQ(s.solver_residual_threshold_N2s2, 1e-12);
  EXPECT_TRUE(s.adaptive_substeps);
  EXPECT_EQ(s.free_substeps, 1);
  EXPECT_EQ(s.adaptive_margin_m, 0.02);

  ASSERT_EQ(s.obstacles.size(), 6u);  // 4 obstacles, then the 2 phantoms
  const ObstacleSpec& table = s.obstacles[0];
  EXPECT_EQ(table.name, "table");
  EXPECT_EQ(table.shape, ObstacleSpec::Shape::kBox);
  EXPECT_EQ(table.box_size_m, Eigen::Vector3d(0.8, 1.2, 0.05));
  EXPECT_EQ(table.pose.translation(), Eigen::Vector3d(0.6, 0, -0.025));
  // Yaw 90 deg turns x into y.
  EXPECT_TRUE((table.pose.linear() * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), kRotationTolerance));
  EXPECT_EQ(table.mass_kg, 0.0);
  EXPECT_EQ(table.material.friction, 0.6);
  EXPECT_EQ(table.material.restitution, 0.1);
  EXPECT_EQ(table.material.stiffness_N_per_m, 2e5);
  EXPECT_EQ(table.material.damping_Ns_per_m, 80.0);
  const ObstacleSpec& payload = s.obstacles[1];
  EXPECT_EQ(payload.shape, ObstacleSpec::Shape::kSphere);
  EXPECT_EQ(payload.radius_m, 0.03);
  EXPECT_EQ(payload.mass_kg, 0.5);
  EXPECT_EQ(payload.material.friction, ContactMaterial{}.friction);  // default when absent
  const ObstacleSpec& post = s.obstacles[2];
  EXPECT_EQ(post.shape, ObstacleSpec::Shape::kCylinder);
  EXPECT_EQ(post.radius_m, 0.02);
  EXPECT_EQ(post.length_m, 0.2);
  // Roll 90 deg turns the cylinder's z axis into -y.
  EXPECT_TRUE((post.pose.linear() * Eigen::Vector3d::UnitZ())
                  .isApprox(-Eigen::Vector3d::UnitY(), kRotationTolerance));
  // Phantoms: the region's data from the ISO/TS 15066 table; an obstacle each.
  ASSERT_EQ(s.phantoms.size(), 2u);
  const PhantomSpec& hand = s.phantoms[0];
  EXPECT_EQ(hand.name, "left_hand");
  EXPECT_EQ(hand.region.name, "hand");
  EXPECT_EQ(hand.region.quasi_static_force_N, 140.0);
  EXPECT_TRUE(hand.clamped);
  EXPECT_EQ(hand.contact_area_cm2, 2.0);
  EXPECT_EQ(hand.stiffness_N_per_m, 75e3);
  const ObstacleSpec& hand_body = s.obstacles[4];
  EXPECT_EQ(hand_body.name, "left_hand");
  EXPECT_EQ(hand_body.shape, ObstacleSpec::Shape::kSphere);
  EXPECT_EQ(hand_body.radius_m, 0.2);
  EXPECT_EQ(hand_body.pose.translation(), Eigen::Vector3d(0.3, 0.4, -0.16));
  EXPECT_EQ(hand_body.mass_kg, 0.0);  // clamped: fixed, backed by the table
  EXPECT_FALSE(hand_body.gravity);
  EXPECT_EQ(hand_body.material.stiffness_N_per_m, 75e3);
  EXPECT_EQ(hand_body.material.damping_Ns_per_m, 150.0);
  EXPECT_EQ(hand_body.material.friction, 0.5);
  const PhantomSpec& head = s.phantoms[1];
  EXPECT_FALSE(head.clamped);
  EXPECT_EQ(head.region.name, "skull_forehead");
  const ObstacleSpec& head_body = s.obstacles[5];
  EXPECT_EQ(head_body.mass_kg, 4.4);  // free: the region's effective mass
  EXPECT_EQ(head_body.material.stiffness_N_per_m, 150e3);
  EXPECT_EQ(head_body.material.damping_Ns_per_m, 0.0);  // default: an undamped spring
  const ObstacleSpec& rock = s.obstacles[3];
  EXPECT_EQ(rock.shape, ObstacleSpec::Shape::kMesh);
  EXPECT_EQ(rock.mesh_path,
            (kRoot / "assets/robots/biorob_x5/meshes/link1.obj").lexically_normal());
  EXPECT_EQ(rock.mesh_scale, Eigen::Vector3d(0.5, 0.5, 0.5));
  EXPECT_EQ(rock.mass_kg, 1.5);
  {
    // URDF roll-pitch-yaw written out element by element (the URDF spec's
    // matrix), against the loader's product of axis rotations.
    const double r = 10 * kRadPerDeg, p = 20 * kRadPerDeg, y = 30 * kRadPerDeg;
    Eigen::Matrix3d expected;
    expected << std::cos(y) * std::cos(p),
        std::cos(y) * std::sin(p) * std::sin(r) - std::sin(y) * std::cos(r),
        std::cos(y) * std::sin(p) * std::cos(r) + std::sin(y) * std::sin(r),
        std::sin(y) * std::cos(p),
        std::sin(y) * std::sin(p) * std::sin(r) + std::cos(y) * std::cos(r),
        std::sin(y) * std::sin(p) * std::cos(r) - std::cos(y) * std::sin(r), -std::sin(p),
        std::cos(p) * std::sin(r), std::cos(p) * std::cos(r);
    EXPECT_TRUE(rock.pose.linear().isApprox(expected, kRotationTolerance)) << rock.pose.linear();
  }

  ASSERT_EQ(s.grasps.size(), 2u);
  EXPECT_EQ(s.grasps[0].kind, GraspEvent::Kind::kGrasp);
  EXPECT_EQ(s.grasps[0].time_s, 1.0);
  EXPECT_EQ(s.grasps[0].body, "payload");
  EXPECT_EQ(s.grasps[0].at_stop, "");
  EXPECT_EQ(s.grasps[1].kind, GraspEvent::Kind::kRelease);
  // Bound to P1: fires when its gate opens; time_s is its planned arrival
  // (1.5 s to "above", 1.0 s on to P1).
  EXPECT_EQ(s.grasps[1].at_stop, "P1");
  EXPECT_TRUE(s.grasps[1].bound());
  EXPECT_NEAR(s.grasps[1].time_s, 2.5, 1e-12);

  ASSERT_EQ(s.trajectory.start_q_rad.size(), 4);
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(s.trajectory.start_q_rad(i), (30.0 * i) * kRadPerDeg, kConversionTolerance);
  ASSERT_EQ(s.trajectory.waypoints.size(), 2u);
  const Waypoint& above = s.trajectory.waypoints[0];
  EXPECT_EQ(above.name, "above");
  EXPECT_EQ(above.kind, Waypoint::Kind::kJoint);
  EXPECT_EQ(above.duration_s, 1.5);
  EXPECT_NEAR(above.q_rad(1), 40 * kRadPerDeg, kConversionTolerance);
  EXPECT_FALSE(above.stop);
  const Waypoint& p1 = s.trajectory.waypoints[1];
  EXPECT_EQ(p1.kind, Waypoint::Kind::kCartesian);
  EXPECT_EQ(p1.position_m, Eigen::Vector3d(0.5, 0, 0.2));
  EXPECT_NEAR(p1.pitch_rad, std::numbers::pi, kConversionTolerance);
  EXPECT_TRUE(p1.stop);
  EXPECT_EQ(p1.tolerance_m, 0.002);
  EXPECT_EQ(p1.dwell_s, 0.2);

  EXPECT_EQ(s.controller.kind, ControllerKind::kBasic);
  EXPECT_EQ(s.controller.period_s, 0.002);
  EXPECT_FALSE(s.supervisor.enabled);
  EXPECT_EQ(s.supervisor.contact_threshold_N, 12.0);
  EXPECT_EQ(s.supervisor.hysteresis_N, 4.0);
  EXPECT_EQ(s.supervisor.min_dwell_s, 0.1);
  EXPECT_EQ(s.supervisor.release_distance_m, 0.01);
  EXPECT_EQ(s.supervisor.release_blend_s, 0.3);
  EXPECT_FALSE(s.supervisor.hold_friction);
  EXPECT_EQ(s.supervisor.detector, DetectorKind::kHighpass);
  EXPECT_EQ(s.supervisor.joint_contact_threshold_Nm, (JointVector(4) << 5, 5, 2.5, 1.2).finished());
  EXPECT_EQ(s.supervisor.joint_collision_threshold_Nm, JointVector::Constant(4, 15.0));
  EXPECT_TRUE(s.supervisor.joint_fallback);
  EXPECT_EQ(s.supervisor.highpass_time_constant_s, 0.8);
  EXPECT_EQ(s.supervisor.adaptive_speed_gain_Ns_per_m, 10.0);
  EXPECT_EQ(s.supervisor.startup_window_s, 0.2);
  EXPECT_EQ(s.supervisor.rearm_timeout_s, 0.4);
  EXPECT_EQ(s.supervisor.tare_settle_s, 0.1);
  EXPECT_EQ(s.supervisor.reaction, ReactionKind::kRetreat);
  EXPECT_EQ(s.supervisor.retreat_distance_m, 0.04);
  EXPECT_EQ(s.supervisor.retreat_time_s, 0.25);
  EXPECT_EQ(s.supervisor.hold_give_way_m, 0.015);
  const ControllerGains& g = s.controller.gains;
  EXPECT_EQ(g.k_theta_Nm_per_rad, JointVector(Eigen::Vector4d(110, 120, 50, 25)));
  EXPECT_EQ(g.d_theta_Nms_per_rad, JointVector(Eigen::Vector4d::Constant(2.5)));  // one for all
  EXPECT_EQ(g.k_q_Nm_per_rad, JointVector(Eigen::Vector4d(31, 32, 13, 7)));
  EXPECT_EQ(g.d_q_Nms_per_rad, JointVector(Eigen::Vector4d::Constant(0.5)));
  EXPECT_EQ(g.k_i_Nm_per_rad_s, JointVector(Eigen::Vector4d(1, 2, 3, 4)));
  EXPECT_EQ(g.integral_zone_m, 0.02);
  EXPECT_EQ(g.integral_limit_Nm, 2.0);
  EXPECT_EQ(g.velocity_filter_s, 0.004);
  EXPECT_EQ(g.tau_el_filter_s, 0.02);
  EXPECT_EQ(g.equilibrium_filter_s, 0.5);
  EXPECT_EQ(g.theta_d_dot_filter_s, 0.03);
  EXPECT_EQ(g.friction_observer_L_per_s, 40.0);
  EXPECT_EQ(g.momentum_observer_gain_per_s, 60.0);
  EXPECT_EQ(g.friction_ff_velocity_rad_per_s, 0.05);

  const ModelErrors& m = s.controller.model_errors;
  EXPECT_EQ(m.motor_offset_deg, JointVector(Eigen::Vector4d(2, -2, 1, 0)));  // kept in degrees
  EXPECT_NEAR(m.motor_offset_rad(1), -2 * kRadPerDeg, kConversionTolerance);
  EXPECT_EQ(m.gravity_scale, 1.2);
  EXPECT_EQ(m.stiffness_scale, 0.9);
  EXPECT_EQ(m.transmission_scale, 1.1);
  EXPECT_EQ(m.friction_scale, 1.5);

  EXPECT_EQ(s.sensors.joint_noise_std_rad, 0.0001);
  EXPECT_EQ(s.sensors.motor_offset_rad, JointVector(Eigen::Vector4d(0.5, -0.5, 1, 0)));
  EXPECT_FALSE(s.sensors.quantize);
  EXPECT_EQ(s.sensors.seed, 42u);

  ASSERT_EQ(s.disturbances.size(), 1u);
  EXPECT_EQ(s.disturbances[0].body, "link4");
  EXPECT_EQ(s.disturbances[0].force_N, Eigen::Vector3d(0, 0, -20));
  EXPECT_EQ(s.disturbances[0].point_m, Eigen::Vector3d(0, 0, 0.17));
  EXPECT_EQ(s.disturbances[0].start_s, 2.0);
  EXPECT_EQ(s.disturbances[0].end_s, 2.5);

  // safety.speed_limit: the two phantoms as zones, then the declared one;
  // each with its region's body model and the force limit that binds.
  const SpeedLimitParams& limit = s.speed_limit;
  EXPECT_FALSE(limit.enabled);
  EXPECT_EQ(limit.margin, 0.7);
  EXPECT_EQ(limit.distance_m, 0.25);
  EXPECT_EQ(limit.deceleration_m_per_s2, 1.5);
  EXPECT_EQ(limit.tool_radius_m, 0.05);
  ASSERT_EQ(limit.zones.size(), 3u);
  EXPECT_EQ(limit.zones[0].name, "left_hand");
  EXPECT_EQ(limit.zones[0].centre_m, Eigen::Vector3d(0.3, 0.4, -0.16));
  EXPECT_EQ(limit.zones[0].radius_m, 0.2);
  EXPECT_TRUE(std::isinf(limit.zones[0].human_mass_kg));  // clamped: backed
  EXPECT_EQ(limit.zones[0].force_limit_N, 280.0);         // 2 x 140 N below 2 x 190 N/cm2 x 2 cm2
  EXPECT_EQ(limit.zones[1].name, "head");
  EXPECT_EQ(limit.zones[1].human_mass_kg, 4.4);
  EXPECT_EQ(limit.zones[1].stiffness_N_per_m, 150e3);
  EXPECT_EQ(limit.zones[1].force_limit_N, 130.0);  // no 2x for the skull
  const SpeedLimitZone& op = limit.zones[2];
  EXPECT_EQ(op.name, "operator");
  EXPECT_EQ(op.region, "chest");
  EXPECT_EQ(op.centre_m, Eigen::Vector3d(0.6, 0.3, 0.3));
  EXPECT_EQ(op.radius_m, 0.15);
  EXPECT_TRUE(std::isinf(op.human_mass_kg));
  EXPECT_EQ(op.stiffness_N_per_m, 25e3);
  EXPECT_EQ(op.force_limit_N, 240.0);  // the pressure binds: 2 x 120 N/cm2 x 1 cm2 below 2 x 140 N

  // One expectation per comparison, in the order written.
  ASSERT_EQ(s.expect.size(), 5u);
  EXPECT_EQ(s.expect[0].metric, "contact.max_true_force_N");
  EXPECT_EQ(s.expect[0].op, "lt");
  EXPECT_EQ(s.expect[0].value, 40.0);
  EXPECT_EQ(s.expect[0].text, "contact.max_true_force_N < 40");
  EXPECT_EQ(s.expect[1].text, "joint_error_rms_rad.1 < 0.01");
  EXPECT_EQ(s.expect[2].text, "joint_error_rms_rad.1 > 0");
  EXPECT_EQ(s.expect[3].text, "sim_time_s >= 6.5");
  EXPECT_EQ(s.expect[4].text, "cartesian_error_final_m <= 0.001");
}

TEST(ScenarioLoader, GivesEveryAbsentKeyItsStructDefault) {
  const Scenario s = load_scenario(kScenarios / "minimal.json");
  const Scenario d;
  EXPECT_EQ(s.robot, kBioRob.lexically_normal());
  EXPECT_EQ(s.description, "");
  EXPECT_EQ(s.control_period_s, d.control_period_s);
  EXPECT_EQ(s.substeps, PlantConfig{}.substeps);
  EXPECT_EQ(s.gravity_m_per_s2, d.gravity_m_per_s2);
  EXPECT_EQ(s.solver_iterations, 50);
  EXPECT_EQ(s.solver_residual_threshold_N2s2, 1e-18);
  EXPECT_EQ(s.adaptive_substeps, PlantConfig{}.adaptive_substeps);
  EXPECT_EQ(s.free_substeps, PlantConfig{}.free_substeps);
  EXPECT_EQ(s.adaptive_margin_m, PlantConfig{}.adaptive_margin_m);
  EXPECT_TRUE(s.obstacles.empty());
  EXPECT_TRUE(s.grasps.empty());
  ASSERT_EQ(s.trajectory.waypoints.size(), 1u);
  const Waypoint w;
  EXPECT_EQ(s.trajectory.waypoints[0].duration_s, w.duration_s);
  EXPECT_EQ(s.trajectory.waypoints[0].tolerance_m, w.tolerance_m);
  EXPECT_EQ(s.trajectory.waypoints[0].stop, w.stop);
  EXPECT_EQ(s.controller.kind, ControllerKind::kExtended);
  const ControllerGains expected = ControllerGains::defaults(4);
  EXPECT_EQ(s.controller.gains.k_theta_Nm_per_rad, expected.k_theta_Nm_per_rad);
  EXPECT_EQ(s.controller.gains.k_i_Nm_per_rad_s, expected.k_i_Nm_per_rad_s);
  EXPECT_EQ(s.controller.gains.momentum_observer_gain_per_s, expected.momentum_observer_gain_per_s);
  const SupervisorParams p;
  EXPECT_EQ(s.supervisor.enabled, p.enabled);
  EXPECT_EQ(s.supervisor.contact_threshold_N, p.contact_threshold_N);
  EXPECT_EQ(s.supervisor.hysteresis_N, p.hysteresis_N);
  EXPECT_EQ(s.controller.model_errors.motor_offset_deg, ModelErrors{}.motor_offset_deg);
  EXPECT_EQ(s.controller.model_errors.gravity_scale, 1.0);
  EXPECT_EQ(s.sensors.motor_offset_rad.size(), 0);  // empty: no offset
  EXPECT_EQ(s.sensors.quantize, SensorConfig{}.quantize);
  EXPECT_EQ(s.sensors.seed, SensorConfig{}.seed);
  EXPECT_TRUE(s.disturbances.empty());
  EXPECT_TRUE(s.expect.empty());
}

TEST(ScenarioLoader, SizesPerJointValuesToTheRobotsJointCount) {
  const Scenario s = load_scenario(kScenarios / "two_link.json");
  EXPECT_EQ(s.robot, (kRoot / "tests/data/two_link/two_link.urdf").lexically_normal());
  EXPECT_EQ(s.trajectory.start_q_rad.size(), 2);
  EXPECT_EQ(s.controller.gains.k_q_Nm_per_rad, JointVector(Eigen::Vector2d(5, 6)));
  EXPECT_EQ(s.controller.gains.k_theta_Nm_per_rad, ControllerGains::defaults(2).k_theta_Nm_per_rad);
  // One number for all joints stays one number (the ModelErrors convention).
  ASSERT_EQ(s.controller.model_errors.motor_offset_deg.size(), 1);
  EXPECT_EQ(s.controller.model_errors.motor_offset_deg(0), 1.5);
}

TEST(ScenarioLoader, LoadsEveryScenarioThatShips) {
  // What must ship: the paper's four experiments (section V) and the three
  // ISO/TS 15066 collision scenarios; more may come, each with its golden
  // metrics (tests/data/golden/, one file per scenario: counted apart).
  const std::set<std::string> required = {"pick",       "table_contact", "payload_lift",  "inch_foot_inch",
                                          "hand_clamp", "head_impact",   "forearm_strike"};
  std::set<std::string> loaded;
  for (const auto& entry : fs::directory_iterator(kRoot / "assets/scenarios")) {
    const fs::path& path = entry.path();
    if (path.extension() != ".json" || path.filename().string().ends_with(".schema.json")) continue;
    try {
      EXPECT_EQ(load_scenario(path).name, path.stem().string()) << path << ": its name is not its file's";
      loaded.insert(path.stem().string());
    } catch (const InputError& error) {
      ADD_FAILURE() << error.what();
    }
  }
  std::size_t golden = 0;
  for (const auto& entry : fs::directory_iterator(kRoot / "tests/data/golden"))
    if (entry.path().extension() == ".json") ++golden;
  std::printf("%zu shipped scenarios load, %zu golden files\n", loaded.size(), golden);
  for (const std::string& name : required) EXPECT_TRUE(loaded.count(name)) << name << " does not ship or load";
  EXPECT_GE(loaded.size(), required.size());
  EXPECT_EQ(loaded.size(), golden) << "a shipped scenario without golden metrics, or the other way round";
}

TEST(ScenarioLoader, AllowsCommentsOfBothKinds) {
  EXPECT_EQ(load_error("// a line comment\n" + minimal_with(R"(/* a block */ "description": "x")")),
            "");
}

TEST(ScenarioLoader, ReportsTheLineAndColumnOfASyntaxError) {
  // The '2' after "duration_s" is on line 3, column 16 (counted by hand).
  const std::string text = "// comment\n{\"name\": \"x\",\n  \"duration_s\" 2}";
  EXPECT_NE(
      load_error(text).find("inline.json: line 3, column 16: syntax error while parsing object "
                            "separator - unexpected number literal; expected ':'"),
      std::string::npos)
      << load_error(text);
}

TEST(ScenarioLoader, CountsSyntaxErrorColumnsAsNlohmannDoesInMidLine) {
  // Mid-line (where nlohmann's own count is right) both must agree.
  const std::string text = "{\"name\": \"x\",\n \"duration_s\": [1, 2,}";
  std::string theirs;
  try {
    const nlohmann::json parsed = nlohmann::json::parse(text);
    ADD_FAILURE() << "parsed: " << parsed.dump();
  } catch (const nlohmann::json::parse_error& error) {
    theirs = error.what();
  }
  ASSERT_NE(theirs.find("line 2, column 22"), std::string::npos) << theirs;
  EXPECT_NE(load_error(text).find(": line 2, column 22: "), std::string::npos) << load_error(text);
}

TEST(ScenarioLoader, NamesTheFileThatDoesNotExist) {
  try {
    load_scenario(kScenarios / "no_such.json");
    FAIL() << "loaded a file that does not exist";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()), (kScenarios / "no_such.json").string() + ": no such file");
  }
}

TEST_F(ScenarioPaths, ResolvesRelativePathsBesideTheScenarioFirst) {
  // A copy of the robot (and a mesh) beside the scenario, at the same relative
  // path as the one in the project: the copy wins.
  const fs::path robot_dir = dir_ / "assets/robots/biorob_x5";
  fs::create_directories(robot_dir);
  fs::copy(kBioRob.parent_path() / "biorob_x5.urdf", robot_dir);
  fs::copy(kBioRob.parent_path() / "biorob_x5.drives.json", robot_dir);
  fs::copy(kBioRob.parent_path() / "meshes", robot_dir / "meshes");
  const std::string text = minimal_with(
      R"("robot": "assets/robots/biorob_x5/biorob_x5.urdf",
         "world": {"obstacles": [{"name": "rock", "shape": "mesh",
                                  "mesh": "assets/robots/biorob_x5/meshes/link2.obj"}]})");
  write(dir_ / "scenario.json", text);
  const Scenario s = load_scenario(dir_ / "scenario.json");
  EXPECT_EQ(s.robot, (robot_dir / "biorob_x5.urdf").lexically_normal());
  EXPECT_EQ(s.obstacles[0].mesh_path, (robot_dir / "meshes/link2.obj").lexically_normal());
}

TEST_F(ScenarioPaths, ResolvesRelativePathsAgainstTheProjectRootSecond) {
  write(dir_ / "scenario.json",
        minimal_with(R"("world": {"obstacles": [{"name": "rock", "shape": "mesh",
                                                 "mesh": "assets/robots/biorob_x5/meshes/link2.obj"}]})"));
  const Scenario s = load_scenario(dir_ / "scenario.json");
  EXPECT_EQ(s.robot, kBioRob.lexically_normal());
  EXPECT_EQ(s.obstacles[0].mesh_path,
            (kRoot / "assets/robots/biorob_x5/meshes/link2.obj").lexically_normal());
}

TEST_F(ScenarioPaths, NamesBothLocationsItTriedForAMissingFile) {
  write(dir_ / "scenario.json", minimal_with(R"("robot": "robots/none.urdf")"));
  const std::string message = [&] {
    try {
      load_scenario(dir_ / "scenario.json");
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string();
  }();
  EXPECT_NE(message.find((dir_ / "robots/none.urdf").lexically_normal().string() +
                         " (beside the scenario)"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find((kRoot / "robots/none.urdf").lexically_normal().string() +
                         " (the project root)"),
            std::string::npos)
      << message;
}

TEST(ScenarioLoader, AcceptsAnAbsoluteRobotPath) {
  const Scenario s = parse_scenario(minimal_with("\"robot\": \"" + kBioRob.string() + "\""),
                                    "/nowhere/inline.json");
  EXPECT_EQ(s.robot, kBioRob.lexically_normal());
}

TEST(ScenarioLoader, ChecksJointCountAndLimitsAgainstTheRobotInTheFile) {
  // Four angles are right for the BioRob, wrong for the two-link test arm.
  const std::string message =
      load_error(minimal_with(R"("robot": "tests/data/two_link/two_link.urdf")"));
  EXPECT_NE(message.find("/trajectory/start_q_deg: expected 2 joint angles in deg"),
            std::string::npos)
      << message;
}

TEST(ScenarioOverrides, SetValuesBeforeValidation) {
  const std::string full = read(kScenarios / "full.json");
  const Scenario s = parse_scenario(
      full, kScenarios / "full.json",
      {"control.contact_threshold_N=15", "trajectory.waypoints.1.duration_s=3",
       "control.gains.k_theta_Nm_per_rad.2=55", "control.controller=extended", "name=\"renamed\"",
       "physics={\"substeps\": 2}", "world.obstacles.1.material.friction=0.3"});
  EXPECT_EQ(s.supervisor.contact_threshold_N, 15.0);
  EXPECT_EQ(s.trajectory.waypoints[1].duration_s, 3.0);
  EXPECT_EQ(s.controller.gains.k_theta_Nm_per_rad, JointVector(Eigen::Vector4d(110, 120, 55, 25)));
  EXPECT_EQ(s.controller.kind, ControllerKind::kExtended);  // a bare word is a string
  EXPECT_EQ(s.name, "renamed");
  EXPECT_EQ(s.substeps, 2);
  EXPECT_EQ(s.control_period_s, Scenario{}.control_period_s);  // the whole object was replaced
  EXPECT_EQ(s.obstacles[1].material.friction, 0.3);
}

TEST(ScenarioOverrides, CreateOptionalKeysTheFileLacks) {
  const Scenario s = parse_scenario(
      minimal_with(""), "inline.json",
      {"sensors.seed=7", "control.gains.k_q_Nm_per_rad.2=5", "model_errors.motor_offset_deg.1=3",
       "expect.contact.max_true_force_N.lt=25", "expect.joint_error_rms_rad.1={\"gt\": 0}"});
  EXPECT_EQ(s.sensors.seed, 7u);
  JointVector k_q = ControllerGains::defaults(4).k_q_Nm_per_rad;
  k_q(2) = 5;
  EXPECT_EQ(s.controller.gains.k_q_Nm_per_rad, k_q);
  EXPECT_EQ(s.controller.model_errors.motor_offset_deg, JointVector(Eigen::Vector4d(0, 3, 0, 0)));
  ASSERT_EQ(s.expect.size(), 2u);
  EXPECT_EQ(s.expect[0].text, "contact.max_true_force_N < 25");
  EXPECT_EQ(s.expect[1].text, "joint_error_rms_rad.1 > 0");
}

TEST(ScenarioOverrides, SpreadOneNumberForAllJointsBeforeSettingAnElement) {
  const Scenario s = parse_scenario(read(kScenarios / "full.json"), kScenarios / "full.json",
                                    {"control.gains.d_theta_Nms_per_rad.0=9"});
  EXPECT_EQ(s.controller.gains.d_theta_Nms_per_rad, JointVector(Eigen::Vector4d(9, 2.5, 2.5, 2.5)));
}

TEST(ScenarioOverrides, RejectPathsOutsideTheFormat) {
  const std::string text = minimal_with("");
  EXPECT_NE(
      load_error(text, {"control.treshold_N=5"})
          .find("inline.json: --set control.treshold_N=5: unknown key \"treshold_N\" in /control"),
      std::string::npos);
  EXPECT_NE(load_error(text, {"trajectory.waypoints.3.duration_s=1"})
                .find("--set trajectory.waypoints.3.duration_s=1: index 3 out of range: "
                      "/trajectory/waypoints has 1 elements"),
            std::string::npos);
  EXPECT_NE(load_error(text, {"control.gains.k_q_Nm_per_rad.4=1"})
                .find("--set control.gains.k_q_Nm_per_rad.4=1: index 4 out of range: the robot has "
                      "4 joints"),
            std::string::npos);
  EXPECT_NE(load_error(text, {"name.first=x"}).find("/name is a value; it has no key \"first\""),
            std::string::npos);
  EXPECT_NE(load_error(text, {"world.obstacles.0.mass_kg=1"})
                .find("/world/obstacles is not in the file, so it has no element \"0\""),
            std::string::npos);
  EXPECT_NE(load_error(text, {"physics..substeps=2"}).find("expected a dotted path before '='"),
            std::string::npos);
}

TEST(ScenarioOverrides, RejectTextWithoutAnEqualsSign) {
  EXPECT_NE(load_error(minimal_with(""), {"control.contact_threshold_N"})
                .find("--set control.contact_threshold_N: expected path=value"),
            std::string::npos);
}

// Found by fuzz/set_override.cc: a bare-word value with a byte that is not
// UTF-8 became a JSON string, whose description in the message threw
// nlohmann's type_error 316 instead of an InputError.
TEST(ScenarioOverrides, RejectTextThatIsNotUtf8) {
  EXPECT_NE(load_error(minimal_with(""), {"control.detector.kind=\xeaoint"}).find("expected UTF-8 text"),
            std::string::npos);
  EXPECT_NE(load_error(minimal_with(""), {"control.\xff=1"}).find("expected UTF-8 text"), std::string::npos);
  EXPECT_NE(load_error(minimal_with(""), {"expect.\xc3.lt=1"}).find("expected UTF-8 text"), std::string::npos);
}

TEST(ScenarioOverrides, GetTheSameChecksAsTheFileAndSayWhereTheValueCameFrom) {
  const std::string message = load_error(minimal_with(""), {"physics.substeps=100"});
  EXPECT_NE(message.find("/physics/substeps: expected an integer in [1, 64], got 100 "
                         "(set by --set physics.substeps=100)"),
            std::string::npos)
      << message;
  EXPECT_NE(
      load_error(minimal_with(""), {"control.gains.k_q_Nm_per_rad.1=-3"})
          .find("/control/gains/k_q_Nm_per_rad/1: expected a gain in [0, 1e6] Nm/rad, got -3"),
      std::string::npos);
}

// The command line: runs the built `seabed` and captures what it printed.
struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

CliResult run_cli(const std::string& arguments) {
  const fs::path base =
      fs::temp_directory_path() / ("seabed_cli_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(base.parent_path());
  const std::string out = base.string() + ".out", err = base.string() + ".err";
  const std::string command =
      "'" + kBinary.string() + "' " + arguments + " >'" + out + "' 2>'" + err + "'";
  const int status = std::system(command.c_str());
  CliResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = read(out);
  result.err = read(err);
  fs::remove(out);
  fs::remove(err);
  return result;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

struct MalformedCase {
  std::string file;
  std::string field;  // "-": none
  std::string message;
};

// For test names and failure messages: the file, not the bytes.
void PrintTo(const MalformedCase& c, std::ostream* os) { *os << c.file; }

// tests/app/malformed/cases.tsv: file, field, message, schema verdict.
std::vector<MalformedCase> malformed_cases() {
  std::vector<MalformedCase> cases;
  std::istringstream lines(read(kMalformed / "cases.tsv"));
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> columns(1);
    for (const char c : line) {
      if (c == '\t')
        columns.emplace_back();
      else
        columns.back() += c;
    }
    if (columns.size() != 4)
      ADD_FAILURE() << "cases.tsv: not four columns: " << line;
    else
      cases.push_back({columns[0], columns[1], columns[2]});
  }
  return cases;
}

class MalformedScenario : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(MalformedScenario, IsRejectedByTheCliWithExitCodeTwoAndItsMessage) {
  const MalformedCase& c = GetParam();
  const fs::path file = kMalformed / c.file;
  const CliResult r = run_cli("validate " + quoted(file.string()));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const std::string expected = file.string() + ": " + (c.field == "-" ? "" : c.field + ": ");
  EXPECT_EQ(r.err.rfind(expected, 0), 0u)
      << "stderr: " << r.err << "\nexpected to start with: " << expected;
  EXPECT_NE(r.err.find(c.message), std::string::npos)
      << "stderr: " << r.err << "\nexpected: " << c.message;
  EXPECT_EQ(r.out, "");
}

INSTANTIATE_TEST_SUITE_P(Corpus, MalformedScenario, ::testing::ValuesIn(malformed_cases()),
                         [](const ::testing::TestParamInfo<MalformedCase>& param_info) {
                           return fs::path(param_info.param.file).stem().string();
                         });

TEST(MalformedCorpus, HoldsEveryFileOfTheFolderInItsTable) {
  std::vector<std::string> listed, present;
  for (const MalformedCase& c : malformed_cases()) listed.push_back(c.file);
  for (const auto& entry : fs::directory_iterator(kMalformed))
    if (entry.path().extension() == ".json") present.push_back(entry.path().filename().string());
  std::sort(listed.begin(), listed.end());
  std::sort(present.begin(), present.end());
  EXPECT_EQ(listed, present);
  EXPECT_GE(listed.size(), 20u);
}

TEST(ValidateCommand, PrintsTheNameOfAValidScenarioAndExitsZero) {
  const fs::path file = kScenarios / "full.json";
  const CliResult r = run_cli("validate " + quoted(file.string()));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, file.string() + ": valid scenario 'full'\n");
  EXPECT_EQ(r.err, "");
}

TEST(ValidateCommand, AppliesAValidOverride) {
  const fs::path file = kScenarios / "full.json";
  const CliResult r = run_cli("validate " + quoted(file.string()) +
                              " --set name=renamed --set control.contact_threshold_N=20");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, file.string() + ": valid scenario 'renamed'\n");
}

TEST(ValidateCommand, RejectsBadOverridesWithExitCodeTwo) {
  const fs::path file = kScenarios / "minimal.json";
  const std::string prefix = file.string() + ": ";
  struct Case {
    std::string set;
    std::string message;
  };
  const Case cases[] = {
      {"control.treshold_N=5",
       "--set control.treshold_N=5: unknown key \"treshold_N\" in /control"},
      {"control.contact_threshold_N=0",
       "/control/contact_threshold_N: expected a force in [0.1, 1000] N, got 0 "
       "(set by --set control.contact_threshold_N=0)"},
      {"duration_s", "--set duration_s: expected path=value"},
  };
  for (const Case& c : cases) {
    const CliResult r = run_cli("validate " + quoted(file.string()) + " --set " + quoted(c.set));
    EXPECT_EQ(r.exit_code, 2) << c.set;
    EXPECT_EQ(r.err.rfind(prefix + c.message, 0), 0u) << "stderr: " << r.err;
  }
}

}  // namespace
}  // namespace seabed
