#pragma once
// What the safety metrics need from the ground truth, recorded once per
// control period beside the session's samples (preallocated; no allocation
// while the run goes): per phantom the normal force on it (peak over the
// period's physics steps), its velocity and position, and the start of every
// contact event (the arm just before it touched: pose and joint rates; where
// and along which normal it touched; what it carried); per period whether the
// arm (a link or a grasped body) touches anything; the pose of every body the
// scenario grasps. After the run, compute_safety_metrics() turns that and the
// samples into metrics.json's `safety` and `detection`, with the arm's
// effective mass at each contact from the true link inertias (the plant's
// model: this is ground truth, never seen by the controller).

#include <vector>

#include "app/metrics.h"
#include "app/scenario.h"
#include "control/robot_model.h"
#include "engine/plant.h"

namespace seabed {

struct Sample;

// The start of one contact event with a phantom: its first control period
// with force (contact_event_starts() of collision_metrics.h, found online).
struct ContactEventRecord {
  std::size_t period = 0;                 // index of that period
  bool arm_contact = false;               // a link or a grasped body touched (else another body)
  int link = -1;                          // the touching link (a grasped body: the last link)
  // At the end of the first period in contact (the last physics step of it).
  Eigen::Vector3d point_in_link_m = Eigen::Vector3d::Zero();  // contact point, link frame
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // world, from the arm into the phantom
  // At the end of the period before: the arm still free.
  JointVector q_rad, q_dot_rad_per_s;
  Eigen::Vector3d phantom_velocity_m_per_s = Eigen::Vector3d::Zero();
  // What the last link carried then (grasped bodies, combined rigidly): mass,
  // centre of mass and inertia about it, in the last link's frame.
  double payload_mass_kg = 0.0;
  Eigen::Vector3d payload_com_in_link_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d payload_inertia_in_link_kgm2 = Eigen::Matrix3d::Zero();
};

struct PhantomTrack {
  BodyId body = -1;
  std::string name;
  std::vector<double> force_N;
  std::vector<Eigen::Vector3d> velocity_m_per_s;
  std::vector<Eigen::Vector3d> position_m;    // its centre, world
  // In time order; at most kMaxRecordedEvents (later events are still found
  // from the force, without impact figures: `unrecorded_events` counts them).
  std::vector<ContactEventRecord> events;
  int unrecorded_events = 0;
  // The first event's contact, for convenience (as in `events.front()`).
  double impact_speed_m_per_s = 0.0;          // |v| of the arm's point at the end of that period
  double impact_normal_speed_m_per_s = 0.0;   // its component along the contact normal
  Eigen::Vector3d impact_point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d impact_normal = Eigen::Vector3d::Zero();
  bool touched = false;
  // Online event detection: periods without force since the last with force.
  std::size_t zero_periods = 0;
};

// Contact events per phantom whose start is recorded (preallocated).
inline constexpr std::size_t kMaxRecordedEvents = 1024;

// A body the scenario grasps (world.events), tracked all run long.
struct ObjectTrack {
  BodyId body = -1;
  std::string name;
  std::vector<Eigen::Isometry3d> pose;        // world
  std::vector<char> grasped;                  // held by the gripper in that period
};

class SafetyRecorder {
 public:
  SafetyRecorder(const Scenario& scenario, const World& world, int periods);

  // After each control period, in step with Session's samples.
  void record(const Plant& plant);

  const std::vector<PhantomTrack>& phantoms() const { return phantoms_; }
  const std::vector<ObjectTrack>& objects() const { return objects_; }
  // Per period: a link or a grasped body touches a body that is neither.
  const std::vector<char>& touching() const { return touching_; }
  // The plant's rigid-body model of the arm (the true link inertias), for the
  // effective masses. Not thread-safe: the recording thread's.
  const RobotModel& model() const { return model_; }
  const Eigen::Isometry3d& base_pose() const { return base_pose_; }

 private:
  void start_event(PhantomTrack* track, const Plant& plant);

  RobotModel model_;
  Eigen::Isometry3d base_pose_ = Eigen::Isometry3d::Identity();
  double period_s_ = 1.0e-3;
  std::vector<PhantomTrack> phantoms_;
  std::vector<ObjectTrack> objects_;
  std::vector<char> touching_;
  // The arm and the phantoms' velocities at the end of the previous period.
  JointVector q_prev_, q_dot_prev_;
  std::vector<Eigen::Vector3d> phantom_velocity_prev_;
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

// The impact figures of a recorded event start: the arm's contact point
// relative to the phantom just before it touched, and the arm's effective
// mass along the normal there (link side, with what it carried), from `model`
// (the true one for the metrics).
struct EventImpact {
  double speed_m_per_s = 0.0;
  double normal_speed_m_per_s = 0.0;      // approach component (> 0: closing)
  double arm_effective_mass_kg = 0.0;     // 0: no arm contact
};
EventImpact event_impact(const RobotModel& model, const Eigen::Isometry3d& base_pose,
                         const ContactEventRecord& event);

// The power-and-force-limiting figures of a phantom for the arm as it is now
// (the stream's `phantoms[]`): the tool point's approach toward the phantom's
// centre, the arm's effective mass at the tool point along that line, and the
// permissible speed for it (ISO/TS 15066 Annex A, collision_metrics.h).
struct PhantomApproach {
  double arm_effective_mass_kg = 0.0;     // m_R
  double normal_speed_m_per_s = 0.0;      // > 0: closing in
  double permissible_speed_m_per_s = 0.0; // v_max
};
PhantomApproach phantom_approach(const RobotModel& model, const Eigen::Isometry3d& base_pose,
                                 const GroundTruth& truth, const PhantomSpec& phantom,
                                 const Eigen::Vector3d& phantom_position_m,
                                 const Eigen::Vector3d& phantom_velocity_m_per_s);

void compute_safety_metrics(const Scenario& scenario, const SafetyRecorder& recorder,
                            const std::vector<Sample>& samples, Metrics* metrics);

}  // namespace seabed
