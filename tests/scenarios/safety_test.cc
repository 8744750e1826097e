// The ISO/TS 15066 scenarios closed-loop, with both controllers: the paper's
// basic one without contact mode (it has none) and the extended one with it.
// Figures printed; docs/safety.md explains them.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "control/robot_model.h"
#include "scenario_support.h"

namespace seabed {
namespace {


using testing::run_scenario;

std::vector<std::string> controller(const std::string& kind) {
  if (kind == "basic") return {"control.controller=basic", "control.contact_mode=false"};
  return {"control.controller=extended"};
}

// Each scenario and controller runs once for all the tests that read it (the
// sanitizer build runs them at a twentieth of the speed).
const testing::Run& cached(const std::string& scenario, const std::string& kind) {
  static std::map<std::string, testing::Run> runs;
  const std::string key = scenario + "/" + kind;
  auto it = runs.find(key);
  if (it == runs.end()) {
    std::vector<std::string> overrides = controller(kind == "unheld" ? "extended" : kind);
    if (kind == "unheld") overrides.push_back("control.contact_mode=false");
    it = runs.emplace(key, run_scenario(scenario, overrides)).first;
  }
  return it->second;
}

void print(const std::string& kind, const Metrics& m) {
  const PhantomContact& c = m.safety.at(0);
  std::printf("  %s %s: peak %.1f N at %.3f s (limit %.0f N), quasi-static %.1f N, energy %.4f J, "
              "impact %.3f m/s, HIC15 %.3f; contact %.3f s, contact mode %.3f s, delay %.1f ms, "
              "peak before detection %.1f N, false triggers %d -> %s\n",
              m.scenario.c_str(), kind.c_str(), c.peak_force_N, c.peak_time_s, c.limit_N,
              c.quasi_static_force_N, c.energy_J, c.impact_speed_m_per_s, c.hic15,
              m.detection.first_true_contact_s, m.detection.contact_mode_entered_s,
              1e3 * m.detection.detection_delay_s, m.detection.peak_force_before_detection_N,
              m.detection.false_triggers, c.verdict.c_str());
}

// The arm's effective mass at the contact point along the contact normal n,
// from the link inertias alone (the model of the controller, no rotors):
// 1 / (n^T J_p M^-1 J_p^T n), J_p the Jacobian of the contact point.
double arm_effective_mass_kg(const Session& session, double at_s, const Eigen::Vector3d& point,
                             const Eigen::Vector3d& n) {
  const RobotModel model(load_robot_description(session.scenario().robot));
  JointVector q;
  for (const Sample& s : session.samples())
    if (s.t_s < at_s) q = s.q_rad;  // the pose of the period before the contact
  JointMatrix M;
  model.mass_matrix(q, &M);
  ToolJacobian J;
  model.tool_jacobian(q, &J);
  const Eigen::Vector3d lever = point - model.tool_pose(q).translation();
  Eigen::Matrix3d skew;
  skew << 0, -lever.z(), lever.y(), lever.z(), 0, -lever.x(), -lever.y(), lever.x(), 0;
  const Eigen::MatrixXd Jp = J.topRows(3) - skew * J.bottomRows(3);
  return 1.0 / n.dot(Jp * M.inverse() * Jp.transpose() * n);
}

// The free-phantom peak v sqrt(k mu) with the arm's link-side effective mass
// and the normal speed of the contact point; returns the prediction.
double predicted_peak_N(const testing::Run& run) {
  const PhantomContact& c = run.metrics.safety.at(0);
  const PhantomSpec& spec = run.session->scenario().phantoms.at(0);
  const PhantomTrack& track = run.session->safety_record().phantoms().at(0);
  const double m_arm = arm_effective_mass_kg(*run.session, c.first_contact_s,
                                             track.impact_point_m, track.impact_normal);
  const double m_phantom = spec.region.effective_mass_kg;
  const double mu = m_arm * m_phantom / (m_arm + m_phantom);
  const double F = c.impact_normal_speed_m_per_s * std::sqrt(spec.stiffness_N_per_m * mu);
  std::printf("  normal speed %.3f m/s, arm effective mass (links) %.3f kg, phantom %.1f kg, "
              "mu %.3f kg: v sqrt(k mu) = %.1f N; the metrics: m_R %.3f kg, predicted %.1f N\n",
              c.impact_normal_speed_m_per_s, m_arm, m_phantom, mu, F, c.first_impact.arm_effective_mass_kg,
              c.first_impact.predicted_force_N);
  // Two computations of m_R: here the tool Jacobian with its lever to the
  // contact point, there KDL's Jacobian of the touching link moved to the
  // point where it was a period before. Within 0.5 %: the point moves about
  // 1 mm in that period, on a lever of some 0.5 m.
  EXPECT_NEAR(c.first_impact.arm_effective_mass_kg, m_arm, 0.005 * m_arm);
  EXPECT_NEAR(c.first_impact.predicted_force_N, F, 0.005 * F);
  return F;
}

// The hazard the supervisor had: after a hold, a release or re-entry took
// the controller's torque, which had wound up against the hand (the reference
// stays 7 cm inside it; the joint errors reach 1 rad), and the arm was flung
// off and back onto the hand: 901, 446 and 981 N at 8, 15 and 20 N thresholds.
// Now the command is continuous at an entry and the friction compensation is
// held: the largest force is the first impact (49 N), the same at every
// threshold, checked on Bullet's contact force, not the estimate.
TEST(SafetyScenarios, NoThresholdOfTheWindowAndAboveLetsTheArmStrikeTheClampedHandAgain) {
  const double first_impact_N = cached("hand_clamp", "extended").metrics.safety.at(0).peak_force_N;
  for (const char* threshold : {"8", "15", "20"}) {
    SCOPED_TRACE(threshold);
    const testing::Run run = run_scenario(
        "hand_clamp", {"control.controller=extended",
                       std::string("control.contact_threshold_N=") + threshold});
    const Metrics& m = run.metrics;
    ASSERT_TRUE(m.diverged.empty()) << m.diverged;
    print(std::string("threshold ") + threshold + " N", m);
    double peak_after_detection = 0.0;
    for (const Sample& s : run.session->samples())
      if (s.t_s > m.detection.contact_mode_entered_s + 0.05)
        peak_after_detection = std::max(peak_after_detection, s.f_contact_true_N.norm());
    std::printf("  largest true force once contact mode holds: %.1f N\n", peak_after_detection);
    EXPECT_GE(m.detection.contact_mode_entered_s, 0.0);
    // Once contact mode holds, the force stays near the held clamp (measured
    // 25-31 N), below the first impact and far below the 140 N of the hand.
    EXPECT_LT(peak_after_detection, first_impact_N);
    EXPECT_LT(m.safety.at(0).peak_force_N, 1.1 * first_impact_N);
  }
}

// One test for the three hand clamps (the paper's basic controller, the
// extended one with contact mode and without it), so that each runs once.
TEST(SafetyScenarios, HandClampStaysBelowTheHandLimitsAndContactModeHoldsTheClampLowest) {
  for (const char* kind : {"basic", "extended", "unheld"}) {
    SCOPED_TRACE(kind);
    const testing::Run& run = cached("hand_clamp", kind);
    const Metrics& m = run.metrics;
    print(kind, m);
    ASSERT_TRUE(m.diverged.empty()) << m.diverged;
    ASSERT_EQ(m.safety.size(), 1u);
    const PhantomContact& c = m.safety[0];
    EXPECT_EQ(c.kind, "quasi_static");
    EXPECT_EQ(c.limit_N, 140.0);
    EXPECT_TRUE(c.contact);
    // Even without contact mode the torque-limited arm stays far below 140 N.
    EXPECT_TRUE(c.pass) << c.verdict;
    // The impact peak comes from the moving links, not from the motor torque.
    EXPECT_LT(c.peak_force_N, 0.5 * c.limit_N);  // measured 42, 49 and 61 N
    if (std::string(kind) == "extended") {
      EXPECT_GT(c.peak_force_N, c.quasi_static_force_N);
      EXPECT_GE(m.detection.detection_delay_s, 0.0);
      EXPECT_LE(m.detection.detection_delay_s, 0.02);  // measured 9 ms
      // The observer's estimate against Bullet's force while the torque is held
      // (from 0.5 s after the first contact for 1.5 s): measured 16.6 N and 17.1 N.
      double estimated = 0.0, measured = 0.0;
      int n = 0;
      for (const Sample& s : run.session->samples()) {
        if (s.t_s < c.first_contact_s + 0.5 || s.t_s > c.first_contact_s + 2.0 || !s.in_contact)
          continue;
        estimated += s.f_ext_hat_N.norm();
        measured += s.f_contact_true_N.norm();
        ++n;
      }
      ASSERT_GT(n, 1000);
      std::printf("  held: estimated %.2f N, true %.2f N\n", estimated / n, measured / n);
      EXPECT_NEAR(estimated / n, measured / n, 0.15 * measured / n);
    } else {
      EXPECT_EQ(m.detection.contact_mode_entries, 0);
    }
  }
  const double b = cached("hand_clamp", "basic").metrics.safety.at(0).quasi_static_force_N;
  const double h = cached("hand_clamp", "extended").metrics.safety.at(0).quasi_static_force_N;
  const double u = cached("hand_clamp", "unheld").metrics.safety.at(0).quasi_static_force_N;
  std::printf("  quasi-static clamp: basic %.1f N, extended without contact mode %.1f N, with it %.1f N\n",
              b, u, h);
  // The basic controller presses until its integral hits integral_limit_Nm
  // (3 Nm): measured 24 N; the extended one without contact mode until a
  // joint limit does: 46 N.
  EXPECT_GT(b, 18.0);
  EXPECT_LT(b, 35.0);
  EXPECT_LT(h, 0.7 * b);  // measured 14 N against 24 N
  EXPECT_LT(h, 0.4 * u);  // measured 14 N against 46 N
}

class SafetyScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(SafetyScenario, ForearmStrikePeaksAtVRootKMuOfTheLinksAndPassesTheTransientLimit) {
  const testing::Run& run = cached("forearm_strike", GetParam());
  const Metrics& m = run.metrics;
  print(GetParam(), m);
  ASSERT_TRUE(m.diverged.empty()) << m.diverged;
  const PhantomContact& c = m.safety.at(0);
  EXPECT_EQ(c.kind, "transient");
  EXPECT_EQ(c.limit_N, 320.0);
  EXPECT_GT(c.impact_speed_m_per_s, 0.8);  // planned 0.92 m/s
  // The 10 % (measured within 1 %): the rotors sit behind the springs
  // and take no part in the 10 ms pulse.
  const double F = predicted_peak_N(run);
  EXPECT_NEAR(c.peak_force_N, F, 0.10 * F);
  EXPECT_TRUE(c.pass) << c.verdict;
  EXPECT_NEAR(c.energy_J, c.peak_force_N * c.peak_force_N / (2.0 * 40e3), 1e-9);
}

TEST_P(SafetyScenario, HeadImpactExceedsTheHeadLimitBeforeContactModeCanReact) {
  const testing::Run& run = cached("head_impact", GetParam());
  const Metrics& m = run.metrics;
  print(GetParam(), m);
  ASSERT_TRUE(m.diverged.empty()) << m.diverged;
  const PhantomContact& c = m.safety.at(0);
  EXPECT_EQ(c.limit_N, 130.0);  // no transient allowance for the head
  const double F = predicted_peak_N(run);
  EXPECT_NEAR(c.peak_force_N, F, 0.10 * F);
  EXPECT_FALSE(c.pass);  // about 3x the limit at 1.1 m/s
  // HIC15 from the phantom's acceleration: positive, and tiny against the
  // automotive 1000 (a 4.4 kg head, about 10 g for about 7 ms).
  EXPECT_GT(c.hic15, 0.1);
  EXPECT_LT(c.hic15, 20.0);
  if (GetParam() == "extended") {
    // Contact mode comes after the peak: detection takes about as long as the pulse.
    ASSERT_GE(m.detection.contact_mode_entered_s, 0.0);
    EXPECT_GE(m.detection.contact_mode_entered_s, c.peak_time_s - 0.002);
  }
}

INSTANTIATE_TEST_SUITE_P(BothControllers, SafetyScenario, ::testing::Values("basic", "extended"),
                         [](const auto& param_info) { return param_info.param; });

}  // namespace
}  // namespace seabed
