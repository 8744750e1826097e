#pragma once
// A session: one run of a scenario. Builds the plant (truth), the controller
// (its own perturbed model), the contact-mode supervisor and the reference
// trajectory, and steps them once per control period:
//   readings -> estimate -> speed limit -> trajectory (and events) ->
//   reaction's reference -> controller -> supervisor -> drives -> plant
// (Session::step; docs/architecture.md has the steps one by one).
// Ground truth goes only to the metrics and the recorder. Stops at the
// scenario's duration or on divergence (the verdict says when and where);
// what was recorded stays.
//
// Live runs (seabed serve) make the session open-ended: past duration_s the
// trajectory holds its final reference and the run goes on until it diverges;
// samples are then not kept (last_sample() has the newest, and the server
// keeps its own bounded recording). A user push adds to the scripted
// disturbances, and the contact thresholds and feedback gains may change
// between control periods.

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "app/metrics.h"
#include "app/safety_recorder.h"
#include "app/scenario.h"
#include "control/controller.h"
#include "control/speed_limit.h"
#include "control/trajectory.h"
#include "engine/plant.h"
#include "safety/contact_supervisor.h"

namespace seabed {

// One control period as recorded (every period; preallocated for the run).
struct Sample {
  double t_s = 0.0;
  JointVector q_rad, q_dot_rad_per_s, q_d_rad, theta_j_rad, tau_m_Nm, tau_c_Nm, tau_el_true_Nm, tau_el_hat_Nm,
      tau_ext_hat_Nm;
  Eigen::Vector3d f_ext_hat_N = Eigen::Vector3d::Zero();
  // The true contact force on the arm's links from the bodies that are not
  // links (obstacles, phantoms, a payload), summed over the contact points;
  // world frame, as ContactPoint::force_on_a_N (Session::record).
  Eigen::Vector3d f_contact_true_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d tool_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d tool_d_m = Eigen::Vector3d::Zero();
  bool contact_mode = false;
  SupervisorMode supervisor_mode = SupervisorMode::kArmed;
  DisarmReason disarm_reason = DisarmReason::kNone;
  bool f_ext_valid = true;            // the Cartesian estimate is valid (ControlOutput)
  bool in_contact = false;                                       // true contact of arm and obstacle
  // A link or a grasped body touches an obstacle or a phantom (a payload the
  // scenario grasps does not count, held or not): the true contact the
  // verdict's "contact while disarmed" rule looks at (docs/safety.md).
  bool obstacle_contact = false;
  // The speed limit (safety.speed_limit): the trajectory's time rate and the
  // normal speed it allowed toward the zone that bound (-1: none near).
  double time_rate = 1.0;
  double speed_allowed_m_per_s = -1.0;
  bool trajectory_finished = false;   // past the trajectory's last waypoint
};

// Wall time of Session::step by part, summed over the periods while attached
// (Session::set_times; `seabed bench` reads it). The plant's part is split
// further in `plant` (Bullet's step against the drives, sensors and checks).
struct StepTimes {
  double step_s = 0.0;        // the whole of Session::step
  double controller_s = 0.0;  // estimate, speed limit, trajectory, controller update, motor command
  double supervisor_s = 0.0;  // the reaction's reference and ContactSupervisor::apply
  double recorder_s = 0.0;    // the sample and the safety record
  PlantTimes plant;           // Plant::step (step_s) and Bullet's part of it (bullet_s)
  long periods = 0;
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

  // Open-ended (live) mode, see above. Set before the first step.
  // Keeps neither samples nor the phantoms' safety record (both would grow).
  void set_open_ended(bool open_ended);
  bool open_ended() const { return open_ended_; }
  // The newest recorded period (all zero before the first step).
  const Sample& last_sample() const {
    return open_ended_ || samples_.empty() ? last_sample_ : samples_.back();
  }
  long periods_done() const { return periods_done_; }

  // Adds the wall time of each following period, by part, to *times (null:
  // none, the default). Reads the steady clock only; no result depends on it.
  void set_times(StepTimes* times);

  // A force [N, world frame] at a point of a body [m, in the body's frame],
  // on top of the scripted disturbances, until cleared. False (and nothing
  // held) when the body id is not in the world.
  bool set_user_push(BodyId body, const Eigen::Vector3d& force_world_N,
                     const Eigen::Vector3d& point_in_body_m);
  void clear_user_push() { user_push_body_ = -1; }

  // Live parameters, taken from a scenario validated by the loader: the
  // supervisor's thresholds (ContactSupervisor::set_params) and the
  // controller's feedback gains of kLiveGains (app/live_params.h).
  // Returns why the supervisor refused them (nothing changed then), else "".
  std::string apply_live_params(const SupervisorParams& supervision, const ControllerGains& gains);

  Plant& plant() { return *plant_; }
  Controller& controller() { return *controller_; }
  ContactSupervisor& supervisor() { return *supervisor_; }
  const Trajectory& trajectory() const { return *trajectory_; }
  const SafetyRecorder& safety_record() const { return *safety_; }
  // When each of the scenario's world events (in its order) fired [s]; -1: not yet.
  const std::vector<double>& event_fired_s() const { return event_fired_s_; }
  // The speed limit, when the scenario has it on (else null).
  const SpeedLimiter* speed_limiter() const { return speed_limiter_.get(); }

 private:
  // Fires the world events due at time t, in order: timed ones at their time,
  // bound ones once their stop point's gate has opened.
  void fire_due_events(double t);
  void record(const ControlOutput& control, const SupervisorState& supervision,
              const Reference& reference);

  Scenario scenario_;
  RobotDescription robot_;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<ContactSupervisor> supervisor_;
  std::unique_ptr<Trajectory> trajectory_;
  std::unique_ptr<SpeedLimiter> speed_limiter_;
  std::vector<BodyId> event_bodies_, disturbance_bodies_;
  std::vector<int> event_stops_;      // per event: its stop point's index (bound), else -1
  std::vector<double> event_fired_s_;
  std::size_t next_event_ = 0;
  MotorCommand command_;
  Reference override_reference_;   // the trajectory's, or the supervisor's reaction's
  std::vector<Sample> samples_;
  std::unique_ptr<SafetyRecorder> safety_;
  Metrics metrics_;
  std::chrono::steady_clock::time_point wall_start_;
  int periods_total_ = 0;
  long periods_done_ = 0;
  bool open_ended_ = false;
  Sample last_sample_;             // before the first period, and the newest when open-ended
  BodyId user_push_body_ = -1;
  Eigen::Vector3d user_push_force_N_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d user_push_point_m_ = Eigen::Vector3d::Zero();
  StepTimes* times_ = nullptr;
};

}  // namespace seabed
