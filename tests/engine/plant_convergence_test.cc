// The convergence test that defends PlantConfig::substeps: the gripper thrown
// by the arm's springs onto ISO/TS 15066 phantoms (free spheres of a body
// region's mass on its spring constant, as the safety scenarios build them)
// and onto a table, the peak contact force computed at 4 to 64 physics
// substeps per 1 ms control period.
//
// What the figures show (printed per substep count): on a phantom the peak
// converges from below at first order, each doubling halving the change
// (head: +4.4, +2.3, +1.2, +0.6 % from 4 to 64), so Richardson's extrapolation
// from 16, 32 and 64 gives the converged peak and the error of each count.
// The error is about 0.85 omega dt with omega = sqrt(k / mu) of the contact,
// whatever the speed. At the default 8 substeps it is 2-5 % (the peaks and the
// safety verdicts come out low by that much; HIC ~ F^2.5 by 2.5 times as
// much); 1 % needs 32 substeps. The test holds the default to the plant's
// 5 % (engine/plant.h): every target within 5 % of its converged peak at the
// default, and the stiffest beyond 5 % at half the default, so the default is
// neither loose nor more than it needs; and the first order that makes the
// extrapolation valid.
// The table (a box face on a box, several contact points coming and going)
// converges less regularly: held to 5 % of its 64-substep peak.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "control/robot_model.h"
#include "engine/plant.h"
#include "test_support.h"

namespace seabed {
namespace {

constexpr double kBound = 0.05;  // engine/plant.h: the peak force within 5 % at the default step
constexpr int kFinest = 64;

struct Target {
  std::string name;
  double mass_kg;  // 0: a fixed table
  double k_N_per_m;
};

// One throw of the gripper onto a target: the peak, and how the adaptive
// substeps (PlantConfig::adaptive_substeps) went.
struct Impact {
  double peak_N = 0.0;
  long free_periods = 0;         // periods run at free_substeps
  int first_contact_period = -1;  // the first period with a contact on the target
  bool contact_at_full_steps = true;  // every period with a contact, and the one before the first, at `substeps`
};

// Peak summed normal force on the target at `substeps` physics steps per
// 1 ms period: the braked rotors stepped to hold the arm 0.06 rad lower in the
// shoulder and the elbow (about 4 cm at the tool), so that the springs throw
// the gripper from `gap_m` (1 cm) above onto the target; 120 periods cover the impact.
Impact impact(const RobotDescription& robot, int substeps, const Target& target, bool adaptive = false,
              double gap_m = 0.01) {
  const JointVector above = (JointVector(4) << 0.0, 0.9, 1.2, 0.9).finished();
  RobotModel model(robot);
  const Eigen::Vector3d tool = model.tool_pose(above).translation();
  PlantConfig config;
  config.substeps = substeps;
  config.adaptive_substeps = adaptive;
  config.initial_q_rad = above;
  config.drive_mode = DriveMode::kLocked;
  ObstacleSpec o;
  o.name = "target";
  if (target.mass_kg == 0.0) {
    o.box_size_m = Eigen::Vector3d(0.6, 0.8, 0.04);
    o.pose.translation() = Eigen::Vector3d(0.55, 0.0, tool.z() - gap_m - 0.02);
  } else {
    // As the scenario loader builds a free phantom: no gravity, the region's
    // spring as the contact's stiffness, undamped, frictionless.
    o.shape = ObstacleSpec::Shape::kSphere;
    o.radius_m = 0.05;
    o.mass_kg = target.mass_kg;
    o.gravity = false;
    o.material.friction = 0.0;
    o.material.stiffness_N_per_m = target.k_N_per_m;
    o.material.damping_Ns_per_m = 0.0;
    o.pose.translation() = tool - Eigen::Vector3d(0.0, 0.0, gap_m + o.radius_m);
  }
  config.obstacles.push_back(o);
  Plant plant(robot, config);
  JointVector below = above;
  below(1) += 0.06;
  below(2) += 0.06;
  JointVector g;
  model.gravity(below, &g);
  plant.drives().reset(plant.drives().equilibrium_rotor_positions(below, g));
  const MotorCommand none{JointVector::Zero(4)};
  const BodyId id = plant.world().find_body("target");
  Impact result;
  int previous_substeps = substeps;
  for (int k = 0; k < 120; ++k) {
    EXPECT_TRUE(plant.step(none));
    const double force = plant.truth().peak_normal_force_N[id];
    result.peak_N = std::max(result.peak_N, force);
    const bool full = plant.last_period_substeps() == substeps;
    if (force > 0.0) {
      if (result.first_contact_period < 0) {
        result.first_contact_period = k;
        if (previous_substeps != substeps) result.contact_at_full_steps = false;
      }
      if (!full) result.contact_at_full_steps = false;
    }
    previous_substeps = plant.last_period_substeps();
  }
  result.free_periods = plant.free_periods();
  return result;
}

double impact_peak_force_N(const RobotDescription& robot, int substeps, const Target& target) {
  return impact(robot, substeps, target).peak_N;
}

TEST(PlantConvergence, TheDefaultSubstepsKeepEveryImpactPeakWithinFivePercentAndHalfOfThemDoNot) {
  const RobotDescription robot = load_robot_description(testing::biorob_urdf());
  const int n_default = PlantConfig{}.substeps;
  ASSERT_GE(n_default, 2);
  ASSERT_LE(2 * n_default, kFinest / 2) << "the sequence must reach well past the default";
  // ISO/TS 15066 Table A.3: the stiffest region (skull), the lightest (hand), a soft one (forearm).
  const std::vector<Target> targets = {
      {"head", 4.4, 150e3}, {"hand", 0.6, 75e3}, {"forearm", 2.0, 40e3}, {"table", 0.0, 0.0}};
  double worst_at_half = 0.0;
  for (const Target& target : targets) {
    SCOPED_TRACE(target.name);
    std::map<int, double> peak;
    for (int n = n_default / 2; n <= kFinest; n *= 2) peak[n] = impact_peak_force_N(robot, n, target);
    ASSERT_GT(peak[kFinest], 20.0) << "no impact happened: the test would prove nothing";
    double converged = peak[kFinest];
    if (target.mass_kg > 0.0) {
      // Richardson from the three finest: the observed order p and the limit.
      const double d1 = peak[kFinest / 2] - peak[kFinest / 4], d2 = peak[kFinest] - peak[kFinest / 2];
      ASSERT_GT(d1, 0.0);
      ASSERT_GT(d2, 0.0);
      const double p = std::log2(d1 / d2);
      converged = peak[kFinest] + d2 / (std::pow(2.0, p) - 1.0);
      std::printf("%s (%.1f kg, %.0f N/mm): observed order %.2f, converged peak %.2f N\n", target.name.c_str(),
                  target.mass_kg, target.k_N_per_m / 1e3, p, converged);
      // First order: the contact spring is Bullet's implicit (ERP/CFM) spring.
      EXPECT_GT(p, 0.7);
      EXPECT_LT(p, 1.3);
    } else {
      std::printf("%s (fixed): against the %d-substep peak %.2f N\n", target.name.c_str(), kFinest, converged);
    }
    for (const auto& [n, f] : peak) {
      const double error = (f - converged) / converged;
      std::printf("  %3d substeps: %8.2f N, %+6.2f %% against converged", n, f, 100.0 * error);
      if (peak.count(2 * n)) std::printf(", %+6.2f %% when doubled", 100.0 * (peak.at(2 * n) - f) / f);
      std::printf("%s\n", n == n_default ? "   <- default" : "");
      if (target.mass_kg > 0.0 && peak.count(2 * n)) {
        EXPECT_GT(peak.at(2 * n), f) << "a phantom's peak grows with every doubling (convergence from below)";
      }
    }
    const double at_default = std::abs(peak[n_default] - converged) / converged;
    EXPECT_LT(at_default, kBound) << n_default << " substeps: " << peak[n_default] << " N against a converged "
                                  << converged << " N";
    worst_at_half = std::max(worst_at_half, std::abs(peak[n_default / 2] - converged) / converged);
  }
  EXPECT_GE(worst_at_half, kBound) << n_default / 2 << " substeps would keep every peak within "
                                   << 100.0 * kBound << " %: lower the default (engine/plant.h)";
}

}  // namespace
}  // namespace seabed

namespace seabed {
namespace {

// Adaptive substeps (free_substeps at its default) on the same throws, from
// 1 cm and from 3 cm above (where the first periods are free: farther than
// the 1 cm margin): each impact's peak is the fixed step's within
// kSameAsFixed, and within the 5 % of the judge against the 16-substep
// answer; the impact's first period with a contact and the period before it
// ran the full substeps, and so did every period with a contact. From 1 cm the
// peaks are the fixed step's to the bit (free periods come only after the
// phantom flew off); from 3 cm the free periods of the spring-driven throw
// change the impact speed a little: -0.30 % (head), -0.26 % (hand), -0.30 %
// (forearm), +0.64 % (table) at 2 free substeps. kSameAsFixed: 1 %.
TEST(PlantConvergence, AdaptiveSubstepsLeaveEveryImpactPeakAsTheFixedStepHasIt) {
  constexpr double kSameAsFixed = 0.01;
  const RobotDescription robot = load_robot_description(testing::biorob_urdf());
  const int n = PlantConfig{}.substeps;
  const std::vector<Target> targets = {
      {"head", 4.4, 150e3}, {"hand", 0.6, 75e3}, {"forearm", 2.0, 40e3}, {"table", 0.0, 0.0}};
  long free_periods_from_3_cm = 0;
  for (const Target& target : targets) {
    for (const double gap_m : {0.01, 0.03}) {
      SCOPED_TRACE(target.name + " from " + std::to_string(gap_m) + " m");
      const Impact fixed = impact(robot, n, target, false, gap_m);
      const Impact adaptive = impact(robot, n, target, true, gap_m);
      const Impact fine = impact(robot, 2 * n, target, false, gap_m);
      ASSERT_GT(fixed.peak_N, 20.0) << "no impact happened: the test would prove nothing";
      std::printf("%s from %.0f cm: fixed %.3f N, adaptive %.3f N (%+.4f %%), %d substeps %.3f N (adaptive %+.2f %%); "
                  "%ld free periods, first contact in period %d\n",
                  target.name.c_str(), 100.0 * gap_m, fixed.peak_N, adaptive.peak_N,
                  100.0 * (adaptive.peak_N - fixed.peak_N) / fixed.peak_N, 2 * n, fine.peak_N,
                  100.0 * (adaptive.peak_N - fine.peak_N) / fine.peak_N, adaptive.free_periods,
                  adaptive.first_contact_period);
      EXPECT_NEAR(adaptive.peak_N, fixed.peak_N, kSameAsFixed * fixed.peak_N);
      EXPECT_LT(std::abs(adaptive.peak_N - fine.peak_N), kBound * fine.peak_N);
      EXPECT_TRUE(adaptive.contact_at_full_steps);
      EXPECT_EQ(fixed.free_periods, 0);
      if (gap_m > 0.02) free_periods_from_3_cm += adaptive.free_periods;
    }
  }
  EXPECT_GT(free_periods_from_3_cm, 0) << "no period ran free: the test would prove nothing";
}

}  // namespace
}  // namespace seabed
