// Golden metrics: every shipped scenario (assets/scenarios/*.json) run as
// shipped, its metrics.json compared with tests/data/golden/NAME.json by the
// per-metric tolerances of golden_comparator.h (what each metric means
// decides; the machine's own figures, wall_time_s and real_time_factor, are
// left out). A metric on one side only fails, so a new metric comes with
// regenerated golden files; a golden file whose scenario is gone fails too.
//
// Not only regenerated: some golden figures are pinned to what physics
// predicts from the run's own state, so a regeneration that writes a wrong
// figure fails: the free phantoms' first-impact peak to the energy model
// v sqrt(k mu) and their HIC15 to the half-sine pulse it implies, the clamped
// hand's quasi-static force to the statics of the arm's spring torques.
//
// The comparator's self-test bumps every golden value by +-10 % and requires
// a failure for every safety figure (the table it prints is the evidence).
//
// To regenerate after an intended change (never in CI: with CI set this
// fails): SEABED_UPDATE_GOLDEN=1 build/tests/scenarios/scenario_tests
// --gtest_filter='Shipped/GoldenMetrics.*', then review the diff of
// tests/data/golden/ like code and say in the commit message which values
// changed and why. A new metric key gets the rule its name selects; if its
// 10 % change goes unseen, the self-test names it: add a rule to
// golden_comparator.cc.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "app/recorder.h"
#include "app/scenario_loader.h"
#include "app/session.h"
#include "control/robot_model.h"
#include "golden_comparator.h"
#include "safety/collision_metrics.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::compare_with_golden;
using testing::golden_tolerance_for;

const fs::path kScenarios = fs::path(SEABED_SOURCE_ROOT) / "assets/scenarios";
const fs::path kGolden = fs::path(SEABED_SOURCE_ROOT) / "tests/data/golden";

std::vector<std::string> stems(const fs::path& folder) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
    const fs::path& p = e.path();
    if (p.extension() == ".json" && !p.filename().string().ends_with(".schema.json"))
      names.push_back(p.stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

json read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return json();
  return json::parse(in);
}

// CI is set (as .ci/run and CI services set it): not empty, not 0/false/no.
bool ci() {
  const char* value = std::getenv("CI");
  if (value == nullptr) return false;
  const std::string v = value;
  return !v.empty() && v != "0" && v != "false" && v != "no";
}

// --- the analytic pins -----------------------------------------------------

// The pose of the period before `at_s`.
JointVector pose_before(const Session& session, double at_s) {
  JointVector q;
  for (const Sample& s : session.samples())
    if (s.t_s < at_s) q = s.q_rad;
  return q;
}

// The Jacobian of the arm's point `point` (world) at q: the tool Jacobian
// shifted by the lever from the tool point.
Eigen::MatrixXd point_jacobian(const RobotModel& model, const JointVector& q, const Eigen::Vector3d& point) {
  ToolJacobian J;
  model.tool_jacobian(q, &J);
  const Eigen::Vector3d lever = point - model.tool_pose(q).translation();
  Eigen::Matrix3d skew;
  skew << 0, -lever.z(), lever.y(), lever.z(), 0, -lever.x(), -lever.y(), lever.x(), 0;
  return J.topRows(3) - skew * J.bottomRows(3);
}

// HIC15 of a half-sine acceleration pulse, peak `peak_g` [g], duration
// `duration_s` (< 15 ms): the largest (t2 - t1) * mean(a)^2.5 over windows
// inside the pulse, searched on a fine grid. The mean over [t1, t2] of
// A sin(pi t / T) is A T (cos(pi t1 / T) - cos(pi t2 / T)) / (pi (t2 - t1)).
double half_sine_hic15(double peak_g, double duration_s) {
  const int n = 400;
  double best = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j <= n; ++j) {
      const double t1 = duration_s * i / n, t2 = duration_s * j / n, w = t2 - t1;
      const double mean = peak_g * duration_s *
                          (std::cos(std::numbers::pi * t1 / duration_s) - std::cos(std::numbers::pi * t2 / duration_s)) /
                          (std::numbers::pi * w);
      best = std::max(best, w * std::pow(mean, 2.5));
    }
  return best;
}

// A free phantom is the standard's two-body model: the arm's point (its
// link-side effective mass along the contact normal; the rotors sit behind
// the springs and take no part in a pulse of a few ms) strikes the region's
// mass through its spring. Peak force v sqrt(k mu) (ISO/TS 15066 A.3), a
// half-sine pulse of duration pi sqrt(mu / k), the phantom's acceleration
// F / m_H. The 10 % covers what the model leaves out: the controller's torque
// during the pulse and the arm's motion across the contact normal.
void expect_free_phantom_follows_the_energy_model(const Session& session, std::size_t i,
                                                  const json& golden) {
  const PhantomSpec& spec = session.scenario().phantoms.at(i);
  const PhantomTrack& track = session.safety_record().phantoms().at(i);
  const double first_contact_s = golden.at("first_contact_s").get<double>();
  ASSERT_TRUE(track.touched) << spec.name << ": no contact, nothing to pin";
  const RobotModel model(load_robot_description(session.scenario().robot));
  const JointVector q = pose_before(session, first_contact_s);
  JointMatrix M;
  model.mass_matrix(q, &M);
  const Eigen::MatrixXd Jp = point_jacobian(model, q, track.impact_point_m);
  const Eigen::Vector3d& n = track.impact_normal;
  const double m_arm = 1.0 / n.dot(Jp * M.inverse() * Jp.transpose() * n);
  const double m_h = spec.region.effective_mass_kg, k = spec.stiffness_N_per_m;
  const double mu = m_arm * m_h / (m_arm + m_h);
  const double v = golden.at("impact_normal_speed_m_per_s").get<double>();
  const double predicted_N = v * std::sqrt(k * mu);
  // The first impact's peak: a re-contact carries the controller's push too
  // (the chest's re-contacts reach 7 % above the model).
  const double golden_N = golden.at("first_impact").at("peak_force_N").get<double>();
  std::printf("  pin %s: arm %.3f kg, phantom %.1f kg, mu %.3f kg, v_n %.3f m/s: v sqrt(k mu) %.1f N, golden %.1f N\n",
              spec.name.c_str(), m_arm, m_h, mu, v, predicted_N, golden_N);
  EXPECT_NEAR(golden_N, predicted_N, 0.10 * predicted_N) << spec.name << ": golden first_impact.peak_force_N";
  const double golden_hic = golden.at("hic15").get<double>();
  if (golden_hic < 0.0) return;  // no HIC for this region
  // The pulse of the golden peak (its shape and duration are what is pinned):
  // HIC ~ T A^2.5 and T ~ sqrt(mu); the 10 % on the peak is 20 % on mu, 10 %
  // on the duration. HIC15 is over the whole run, so its pulse is the largest
  // of all contacts (on the chest a re-contact's).
  const double largest_N = golden.at("peak_force_N").get<double>();
  const double duration_s = std::numbers::pi * std::sqrt(mu / k);
  const double hic = half_sine_hic15(largest_N / m_h / 9.81, duration_s);
  std::printf("  pin %s: half-sine of %.1f ms at %.2f g: HIC15 %.4g, golden %.4g\n", spec.name.c_str(),
              1e3 * duration_s, largest_N / m_h / 9.81, hic, golden_hic);
  EXPECT_NEAR(golden_hic, hic, 0.10 * hic) << spec.name << ": golden hic15";
}

// A clamped phantom at rest carries what the arm's springs hold beyond its
// weight: J^T w = g(q) - J_t^T tau_el for the wrench w = (f, m) on the tool
// (the links' statics; the motors sit behind the springs, the pulleys' torques
// reach the joints through the tendon coupling J_t). The gripper touches with
// a face whose centre of pressure moves as it slides, so the moment is
// unknown too, about the pitch axis that joints 2-4 share: four joints, four
// unknowns. The median of f along the contact normal over the window the
// metric uses (from kQuasiStaticAfter_s after the first contact, while
// touching), against the golden quasi-static force. Measured within 1.5 % for
// both controllers, with contact mode and without, at thresholds of 8 to 15 N;
// 5 % for the arm's slow slide (its dynamics) and the normal turning on the
// phantom's curved top.
void expect_clamp_follows_the_statics(const Session& session, std::size_t i, const json& golden) {
  const PhantomSpec& spec = session.scenario().phantoms.at(i);
  const PhantomTrack& track = session.safety_record().phantoms().at(i);
  const double golden_N = golden.at("quasi_static_force_N").get<double>();
  ASSERT_GT(golden_N, 0.0) << spec.name << ": no quasi-static force, nothing to pin";
  const double first_contact_s = golden.at("first_contact_s").get<double>();
  const RobotDescription robot = load_robot_description(session.scenario().robot);
  const RobotModel model(robot);
  ASSERT_EQ(model.dof(), 4) << "the statics below are for the yaw-pitch-pitch-pitch arm";
  std::vector<double> held;
  const std::vector<Sample>& samples = session.samples();
  for (std::size_t k = 0; k < samples.size() && k < track.force_N.size(); ++k) {
    const Sample& s = samples[k];
    if (s.t_s < first_contact_s + kQuasiStaticAfter_s || track.force_N[k] <= 0.0) continue;
    JointVector g;
    model.gravity(s.q_rad, &g);
    ToolJacobian J;
    model.tool_jacobian(s.q_rad, &J);
    const Eigen::Vector3d pitch_axis = model.link_pose(s.q_rad, 1).linear() * Eigen::Vector3d::UnitY();
    Eigen::Matrix4d A;
    A.leftCols(3) = J.topRows(3).transpose();
    A.col(3) = J.bottomRows(3).transpose() * pitch_axis;
    // The pulleys' spring torques reach the joints through the tendon coupling.
    const JointVector tau_joint = robot.tendon_coupling.transpose() * s.tau_el_true_Nm;
    const Eigen::Vector4d w = A.colPivHouseholderQr().solve(g - tau_joint);
    held.push_back(w.head<3>().dot(track.impact_normal));
  }
  ASSERT_GT(held.size(), 100u) << spec.name << ": held for less than 0.1 s";
  std::nth_element(held.begin(), held.begin() + held.size() / 2, held.end());
  const double predicted_N = std::abs(held[held.size() / 2]);
  std::printf("  pin %s: statics of the spring torques %.2f N, golden quasi-static %.2f N\n", spec.name.c_str(),
              predicted_N, golden_N);
  EXPECT_NEAR(golden_N, predicted_N, 0.05 * predicted_N) << spec.name << ": golden quasi_static_force_N";
}

// --- the golden comparison -------------------------------------------------

class GoldenMetrics : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenMetrics, MatchTheShippedScenarioWithinTheStatedTolerances) {
  const std::string name = GetParam();
  const bool update = std::getenv("SEABED_UPDATE_GOLDEN") != nullptr;
  ASSERT_FALSE(update && ci()) << "SEABED_UPDATE_GOLDEN is refused when CI is set: golden files are "
                                  "regenerated by a person and reviewed, never by CI";
  Session session(load_scenario(kScenarios / (name + ".json")));
  const json actual = metrics_document(session.run());
  const fs::path golden_file = kGolden / (name + ".json");
  if (update) {
    json written = actual;
    written.erase("wall_time_s");
    written.erase("real_time_factor");
    fs::create_directories(kGolden);
    std::ofstream(golden_file) << written.dump(2) << "\n";
  }
  const json golden = read_json(golden_file);
  ASSERT_FALSE(golden.is_null()) << "no golden metrics for " << name << ": " << golden_file
                                 << " (SEABED_UPDATE_GOLDEN=1, see this file's header)";
  std::string all;
  for (const std::string& p : compare_with_golden(actual, golden)) all += "\n  " + p;
  EXPECT_TRUE(all.empty()) << name << " moved:" << all;

  // The pins, on the golden values.
  for (std::size_t i = 0; i < session.scenario().phantoms.size(); ++i) {
    SCOPED_TRACE("safety/" + std::to_string(i));
    const json& entry = golden.at("safety").at(i);
    if (!entry.at("contact").get<bool>()) continue;
    if (session.scenario().phantoms[i].clamped)
      expect_clamp_follows_the_statics(session, i, entry);
    else
      expect_free_phantom_follows_the_energy_model(session, i, entry);
  }
  if (update) GTEST_SKIP() << "wrote " << golden_file << ": review its diff";
}

INSTANTIATE_TEST_SUITE_P(Shipped, GoldenMetrics, ::testing::ValuesIn(stems(kScenarios)),
                         [](const ::testing::TestParamInfo<std::string>& param) { return param.param; });

TEST(GoldenFiles, EachBelongsToAShippedScenario) {
  const std::vector<std::string> scenarios = stems(kScenarios), golden = stems(kGolden);
  ASSERT_FALSE(golden.empty()) << kGolden << " holds no golden file";
  for (const std::string& g : golden)
    EXPECT_TRUE(std::binary_search(scenarios.begin(), scenarios.end(), g))
        << "tests/data/golden/" << g << ".json has no scenario assets/scenarios/" << g
        << ".json: remove it with the scenario it was for";
  // The other way round is GoldenMetrics' "no golden metrics for".
}

// --- the comparator --------------------------------------------------------

// Every numeric leaf of `doc`: its JSON pointer and its own key.
void numeric_leaves(const json& doc, const std::string& pointer, const std::string& key,
                    std::vector<std::pair<std::string, std::string>>* out) {
  if (doc.is_object()) {
    for (const auto& [k, v] : doc.items()) numeric_leaves(v, pointer + "/" + k, k, out);
  } else if (doc.is_array()) {
    for (std::size_t i = 0; i < doc.size(); ++i) numeric_leaves(doc[i], pointer + "/" + std::to_string(i), key, out);
  } else if (doc.is_number()) {
    out->emplace_back(pointer, key);
  }
}

TEST(GoldenComparator, ATenPercentChangeOfAnySafetyFigureFailsNamingItsKey) {
  // Every value of every golden file, changed by +10 % and by -10 %, must
  // fail, with exactly one message naming its pointer. Required of the safety
  // figures; the others are printed with the verdict. A value that is zero in
  // substance (|x| < 1e-9: a drift that is exactly held) has no 10 % to see.
  int required = 0, missed = 0, others_missed = 0;
  std::printf("%-16s %-52s %14s %12s %s\n", "golden", "key", "value", "allowed", "10 % caught");
  for (const std::string& name : stems(kGolden)) {
    const json golden = read_json(kGolden / (name + ".json"));
    std::vector<std::pair<std::string, std::string>> leaves;
    numeric_leaves(golden, "", "", &leaves);
    for (const auto& [pointer, key] : leaves) {
      if (testing::golden_ignores(key)) continue;
      const json::json_pointer at(pointer);
      const double value = golden.at(at).get<double>();
      if (std::abs(value) < 1e-9) continue;
      bool caught = true;
      for (const double factor : {1.1, 0.9}) {
        json bumped = golden;
        bumped[at] = value * factor;
        const std::vector<std::string> problems = compare_with_golden(bumped, golden);
        const bool named = problems.size() == 1 && problems[0].rfind(pointer + ": ", 0) == 0;
        EXPECT_TRUE(problems.size() <= 1 && (problems.empty() || named))
            << name << pointer << ": the message does not name the key alone";
        caught = caught && named;
      }
      const bool safety = testing::safety_relevant(pointer, key);
      std::printf("%-16s %-52s %14.6g %12.3g %s%s\n", name.c_str(), pointer.c_str(), value,
                  golden_tolerance_for(key).allowed(value), caught ? "yes" : "NO",
                  safety ? " (safety)" : "");
      if (safety) {
        ++required;
        if (!caught) ++missed;
        EXPECT_TRUE(caught) << name << pointer << " = " << value
                            << ": a 10 % change goes unseen (rule " << golden_tolerance_for(key).rule
                            << "): tighten or add a rule in golden_comparator.cc";
      } else if (!caught) {
        ++others_missed;
      }
    }
  }
  std::printf("safety figures: %d, a 10 %% change caught for %d; other figures not caught: %d\n", required,
              required - missed, others_missed);
  EXPECT_GT(required, 50) << "the golden files hold hardly any safety figures: were they emptied?";
}

TEST(GoldenComparator, RulesFollowWhatTheMetricMeans) {
  // Event times: one control period of slack, not a share of the time.
  EXPECT_EQ(golden_tolerance_for("mode_entered_s").allowed(2.44), 1.5e-3);
  EXPECT_EQ(golden_tolerance_for("peak_time_s").allowed(2.154), 1.5e-3);
  // A delay is whole periods: a 4 ms delay may not become 5 ms.
  EXPECT_LT(golden_tolerance_for("detection_delay_s").allowed(0.004), 0.4e-3);
  EXPECT_EQ(golden_tolerance_for("time_in_contact_mode_s").rule, "time_*_s");
  EXPECT_EQ(golden_tolerance_for("impact_speed_m_per_s").rule, "*_m_per_s");
  EXPECT_EQ(golden_tolerance_for("contact_force_drift_N_per_s").rule, "*_N_per_s");
  EXPECT_EQ(golden_tolerance_for("contact_force_drift_per_s").rule, "*_per_s");
  EXPECT_EQ(golden_tolerance_for("peak_pressure_N_per_cm2").rule, "*_N_per_cm2");
  EXPECT_EQ(golden_tolerance_for("hic15").rule, "hic*");
  // A free-motion force estimate of 3.6 N is held to 3 %, not to 0.5 N.
  EXPECT_NEAR(golden_tolerance_for("max_estimated_force_N").allowed(3.6), 0.108, 1e-12);
  EXPECT_EQ(golden_tolerance_for("max_estimated_force_N").allowed(0.0), 0.05);
  // A 0.4 mm end error is held to 5 % of itself.
  EXPECT_NEAR(golden_tolerance_for("cartesian_error_final_m").allowed(4e-4), 2e-5, 1e-15);
  // A new key gets the rule of its unit; an unknown one is exact.
  EXPECT_EQ(golden_tolerance_for("m_R_kg").rule, "*_kg");
  EXPECT_EQ(golden_tolerance_for("time_disarmed_s").rule, "time_*_s");
  EXPECT_EQ(golden_tolerance_for("joint_limit_hits").allowed(3), 1e-9);
  EXPECT_EQ(golden_tolerance_for("longest_at_torque_limit_s").rule, "*at_torque_limit_s");
  EXPECT_EQ(golden_tolerance_for("max_velocity_ratio").rule, "*_ratio");
  // A map keyed by names takes its rule from the map's key: a disarm reason's
  // time is a duration (2 %), not a count.
  const json golden = {{"supervisor", {{"time_disarmed_by_reason_s", {{"biased_estimate", 1.0}}}}}};
  json actual = golden;
  actual["supervisor"]["time_disarmed_by_reason_s"]["biased_estimate"] = 1.01;
  EXPECT_TRUE(compare_with_golden(actual, golden).empty());
  actual["supervisor"]["time_disarmed_by_reason_s"]["biased_estimate"] = 1.1;
  EXPECT_EQ(compare_with_golden(actual, golden).size(), 1u);
}

TEST(GoldenComparator, SaysWhichKeyMovedByHowMuchAndWhatWasAllowed) {
  const json golden = {{"safety", {{{"peak_force_N", 100.0}, {"kind", "transient"}}}}, {"entries", 3}};
  json actual = golden;
  actual["safety"][0]["peak_force_N"] = 110.0;
  std::vector<std::string> problems = compare_with_golden(actual, golden);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0],
            "/safety/0/peak_force_N: 110 (golden 100): moved +10 (+10 %), allowed +-3 (rule *_N, a force: 3 % or 0.05)");
  actual = golden;
  actual["safety"][0]["peak_force_N"] = 102.9;  // inside 3 %
  EXPECT_TRUE(compare_with_golden(actual, golden).empty());
  actual["entries"] = 4;
  actual["safety"][0]["kind"] = "quasi_static";
  problems = compare_with_golden(actual, golden);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0], "/entries: 4 (golden 3): moved +1 (+33.3333 %), allowed +-1e-09 (rule *, a count, flag or index: exact to 1e-09)");
  EXPECT_EQ(problems[1], "/safety/0/kind: \"quasi_static\" (golden \"transient\")");
  // A metric on one side only, either side.
  actual = golden;
  actual.erase("entries");
  actual["new_N"] = 1.0;
  problems = compare_with_golden(actual, golden);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0], "/entries: in the golden file, not in the run (golden 3)");
  EXPECT_EQ(problems[1], "/new_N: in the run, not in the golden file (run 1.0)");
  // The machine's own figures are not compared.
  actual = golden;
  actual["wall_time_s"] = 12.0;
  EXPECT_TRUE(compare_with_golden(actual, golden).empty());
}

TEST(GoldenPins, TheHalfSineHicLiesAboveTheWholePulseAndScalesAsTAToThe2Point5) {
  // Over the whole pulse the mean is 2 A / pi, so HIC >= T (2 A / pi)^2.5; the
  // best window is shorter, around the peak (1.28 times that, computed apart).
  const double A = 10.0, T = 0.008;
  const double whole = T * std::pow(2.0 * A / std::numbers::pi, 2.5);
  const double hic = half_sine_hic15(A, T);
  EXPECT_GT(hic, 1.2 * whole);
  EXPECT_LT(hic, 1.35 * whole);
  EXPECT_NEAR(half_sine_hic15(2.0 * A, T) / hic, std::pow(2.0, 2.5), 1e-9);
  EXPECT_NEAR(half_sine_hic15(A, 0.5 * T) / hic, 0.5, 1e-9);
}

}  // namespace
}  // namespace seabed
