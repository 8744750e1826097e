#pragma once
// What the safety metrics need from the ground truth, recorded once per
// control period beside the session's samples (preallocated; no allocation
// while the run goes): per phantom the normal force on it (peak over the
// period's physics steps) and its velocity, the speed of the arm's point that
// first touched it; per period whether the arm (a link or a grasped body)
// touches anything. After the run, compute_safety_metrics() turns that and the
// samples into metrics.json's `safety` and `detection`.

#include <vector>

#include "app/metrics.h"
#include "app/scenario.h"
#include "engine/plant.h"

namespace seabed {

struct Sample;

struct PhantomTrack {
  BodyId body = -1;
  std::vector<double> force_N;
  std::vector<Eigen::Vector3d> velocity_m_per_s;
  double impact_speed_m_per_s = 0.0;          // |v| of the arm's point
  double impact_normal_speed_m_per_s = 0.0;   // its component along the contact normal
  Eigen::Vector3d impact_point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d impact_normal = Eigen::Vector3d::Zero();
  bool touched = false;
};

class SafetyRecorder {
 public:
  SafetyRecorder(const Scenario& scenario, const World& world, int periods);

  // After each control period, in step with Session's samples.
  void record(const Plant& plant);

  const std::vector<PhantomTrack>& phantoms() const { return phantoms_; }
  // Per period: a link or a grasped body touches a body that is neither.
  const std::vector<char>& touching() const { return touching_; }

 private:
  std::vector<PhantomTrack> phantoms_;
  std::vector<char> touching_;
};

// The period's "touching" of the detection metrics: a link or a grasped body
// touches a body that is neither (contacts within the arm and its grasp do
// not count).
bool arm_touches(const World& world, const GroundTruth& truth);

// How long before a contact-mode entry a true contact still explains it: the
// momentum observer lags the force by its time constant (tens of ms).
inline constexpr double kFalseTriggerLookback_s = 0.1;

// How contact mode met the first true contact (DetectionMetrics), from the
// samples, the per-period `touching` flags and the phantoms' forces.
DetectionMetrics detect_contact(const std::vector<Sample>& samples, const std::vector<char>& touching,
                                const std::vector<const std::vector<double>*>& phantom_forces,
                                double period_s);

void compute_safety_metrics(const Scenario& scenario, const SafetyRecorder& recorder,
                            const std::vector<Sample>& samples, Metrics* metrics);

}  // namespace seabed
