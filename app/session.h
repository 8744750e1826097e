#pragma once
// A session: one run of a scenario. Builds the plant (truth), the controller
// (its own perturbed model), the contact-mode supervisor and the reference
// trajectory, and steps them once per control period:
//   readings -> trajectory -> controller -> supervisor -> drives -> plant.
// Ground truth goes only to the metrics and the recorder. Stops at the
// scenario's duration or on divergence (the verdict says when and where);
// what was recorded stays.

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "app/metrics.h"
#include "app/safety_recorder.h"
#include "app/scenario.h"
#include "control/controller.h"
#include "control/trajectory.h"
#include "engine/plant.h"
#include "safety/contact_supervisor.h"

namespace seabed {

// One control period as recorded (every period; preallocated for the run).
struct Sample {
  double t_s = 0.0;
  JointVector q_rad, q_d_rad, theta_j_rad, tau_m_Nm, tau_c_Nm, tau_el_true_Nm, tau_el_hat_Nm,
      tau_ext_hat_Nm;
  Eigen::Vector3d f_ext_hat_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_contact_true_N = Eigen::Vector3d::Zero();  // on the arm, summed
  Eigen::Vector3d tool_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d tool_d_m = Eigen::Vector3d::Zero();
  bool contact_mode = false;
  bool in_contact = false;                                       // true contact of arm and obstacle
};

class Session {
 public:
  explicit Session(const Scenario& scenario);
  ~Session();

  // One control period; false once the run is over (duration reached or diverged).
  bool step();
  // Runs to the end and computes the metrics.
  const Metrics& run();
  // Metrics of what ran so far (marks them incomplete if the run is not over).
  const Metrics& finish();

  const Scenario& scenario() const { return scenario_; }
  const std::vector<Sample>& samples() const { return samples_; }
  double time_s() const { return plant_->time_s(); }
  bool over() const;

  Plant& plant() { return *plant_; }
  Controller& controller() { return *controller_; }
  ContactSupervisor& supervisor() { return *supervisor_; }
  const Trajectory& trajectory() const { return *trajectory_; }
  const SafetyRecorder& safety_record() const { return *safety_; }

 private:
  void record(const ControlOutput& control, const SupervisorState& supervision,
              const Reference& reference);

  Scenario scenario_;
  RobotDescription robot_;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<ContactSupervisor> supervisor_;
  std::unique_ptr<Trajectory> trajectory_;
  std::vector<BodyId> event_bodies_, disturbance_bodies_;
  std::size_t next_event_ = 0;
  MotorCommand command_;
  std::vector<Sample> samples_;
  std::unique_ptr<SafetyRecorder> safety_;
  Metrics metrics_;
  std::chrono::steady_clock::time_point wall_start_;
  int periods_total_ = 0;
  int periods_done_ = 0;
};

}  // namespace seabed
