#pragma once
// The plant: the Bullet world with the arm, its series-elastic drives and its
// sensors, stepped together. Once per control period it takes a MotorCommand,
// runs `substeps` physics steps (drives and Bullet in lockstep, see
// sea_drive.h), and hands out SensorReadings for the controller and, apart,
// the GroundTruth for metrics, recorder, viewer and tests.
//
// Faults: a non-finite or runaway state (a joint, or a rotor reflected to the
// joint side, faster than its URDF velocity limit times
// `divergence_velocity_margin`) stops the plant; status() says when and in
// which joint, and step() refuses to go on. Nothing throws on the control path.

#include <array>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "description/robot_description.h"
#include "description/signals.h"
#include "engine/sea_drive.h"
#include "engine/sensors.h"
#include "engine/world.h"

namespace seabed {

// The default divergence margin over the URDF velocity limits (PlantConfig).
inline constexpr double kDivergenceVelocityMargin = 30.0;

struct PlantConfig {
  double control_period_s = 1.0e-3;
  // Physics steps per control period. Default from the convergence test
  // (tests/engine/plant_convergence_test.cc): at 8, the peak force of an
  // impact on a phantom is within 5 % of its converged value (4.6 % low on the
  // head), at 4 it is not (8.7 %).
  int substeps = 8;
  // Adaptive substeps (docs/performance.md, "Adaptive substeps"): a control
  // period that starts with no pair of bodies that can collide nearer than
  // the margin (World::any_pair_within) runs free_substeps physics steps (at
  // most substeps); every other period runs `substeps`. The margin is the
  // larger of adaptive_margin_m and twice what the fastest point can cover in
  // the period (World::arm_point_speed_bound, obstacle_point_speed_bound, at
  // the period's start): a period that starts farther than it from every
  // contact cannot reach one before it ends, so a contact's first physics
  // step, and all its steps, run at `substeps`. 1 cm: above the 7.7 mm that
  // the BioRob's speed bound at its 3 rad/s joint limits (all four at once,
  // 7.65 m/s) covers in a 1 ms period; the fixed part covers what the speed
  // at the period's start does not: accelerations within it. Off by default.
  bool adaptive_substeps = false;
  int free_substeps = 2;
  double adaptive_margin_m = 0.01;
  WorldConfig world;
  SensorConfig sensors;
  std::vector<ObstacleSpec> obstacles;
  JointVector initial_q_rad;          // empty: all zero
  // Start with the rotors where the springs hold the arm still at initial_q
  // (else with the rotors at zero deflection).
  bool start_in_equilibrium = true;
  // The motors hold the rotors before the start: the torque delivered
  // before the first period (the readings' motor torque) is the spring
  // torque (SeaDrives::hold_rotors); else none was (a brake held them). A
  // controller's bumpless start takes over from it (control.bumpless_start).
  bool start_held_by_motors = false;
  DriveMode drive_mode = DriveMode::kTorque;
  // Divergence: a joint or rotor (reflected) faster than the joint's URDF
  // velocity limit times this margin is a numerical blow-up, and the run
  // stops. 30: 90 rad/s for the BioRob's 3 rad/s, far above what any motion,
  // impact or a viewer's mouse push (35 N for 0.5 s on a link, seabed serve)
  // reaches (docs/safety.md, "Verdict"), well below a blow-up, which grows
  // without bound within a few periods. A velocity over the limit but under
  // this is not a divergence: the run's verdict fails it (app/metrics.h).
  double divergence_velocity_margin = kDivergenceVelocityMargin;
};

struct GroundTruth {
  double time_s = 0.0;
  JointVector q_rad;
  JointVector q_dot_rad_per_s;
  JointVector theta_motor_rad;        // motor shaft angles
  JointVector phi_rad;                // rotor angles reflected through n_g n_t
  JointVector phi_dot_rad_per_s;
  JointVector theta_j_rad;            // joint-side motor positions (through J_t)
  JointVector tau_el_Nm;              // spring torques per pulley
  JointVector tau_joint_Nm;           // J_t^T tau_el on the link joints
  JointVector tau_f_Nm;               // rotor friction
  JointVector tau_m_Nm;               // applied motor torques, reflected
  std::vector<ContactPoint> contacts; // of the last physics step
  // Per body (by BodyId): the largest summed normal contact force on it over
  // the physics steps of the last control period [N]; catches impact peaks
  // shorter than a control period.
  std::vector<double> peak_normal_force_N;
  Eigen::Isometry3d tool_pose = Eigen::Isometry3d::Identity();
  // Pose of every body (by BodyId: base, links as URDF frames, obstacles).
  std::vector<Eigen::Isometry3d> body_poses;
};

struct PlantStatus {
  bool diverged = false;
  double time_s = 0.0;
  int joint = -1;                     // 0-based joint index
  std::string reason;
};

// Wall time spent in Plant::step, summed over the periods while it is
// attached (Plant::set_times; `seabed bench` uses it). Measuring reads the
// steady clock and changes nothing of the simulation.
struct PlantTimes {
  double step_s = 0.0;     // the whole of Plant::step
  double bullet_s = 0.0;   // World::step (Bullet's stepSimulation and the contact read-out)
  long substeps = 0;
};

class Plant {
 public:
  Plant(const RobotDescription& description, const PlantConfig& config);
  // Same, with drive parameters other than the description's (analytic tests).
  Plant(const RobotDescription& description, const PlantConfig& config, DriveParams drives);

  // One control period. Returns false (and does nothing) once diverged.
  bool step(const MotorCommand& command);

  const SensorReadings& readings() const { return readings_; }
  const GroundTruth& truth() const { return truth_; }
  const PlantStatus& status() const { return status_; }
  double time_s() const { return time_s_; }
  const PlantConfig& config() const { return config_; }
  // Physics steps of the last control period (config().substeps, or
  // free_substeps when adaptive and no contact was near), and the control
  // periods run so far at free_substeps and in all.
  int last_period_substeps() const { return last_period_substeps_; }
  long free_periods() const { return free_periods_; }
  long periods() const { return periods_; }
  // Per joint: the velocity beyond which the plant diverges [rad/s], the URDF
  // limit times config().divergence_velocity_margin.
  const JointVector& divergence_velocity_limits() const { return divergence_limits_; }
  int dof() const { return world_.dof(); }

  World& world() { return world_; }
  const World& world() const { return world_; }
  SeaDrives& drives() { return drives_; }
  const SeaDrives& drives() const { return drives_; }

  // A force on a body held over the following control periods until cleared
  // (the scripted or mouse push). Point in the body's frame. set_push replaces
  // every push with this one; add_push adds one (up to kMaxPushes at once:
  // scripted disturbances overlapping in time and the viewer's push) and
  // returns false, adding nothing, when that many are held already.
  static constexpr int kMaxPushes = 8;
  void set_push(BodyId body, const Eigen::Vector3d& force_world_N,
                const Eigen::Vector3d& point_in_body_m);
  bool add_push(BodyId body, const Eigen::Vector3d& force_world_N,
                const Eigen::Vector3d& point_in_body_m);
  void clear_push();

  // Adds the wall time of each following step to *times (null: no timing,
  // the default). For measurements only: no result depends on it.
  void set_times(PlantTimes* times) { times_ = times; }

 private:
  void initialise();
  int period_substeps();
  void check_state();
  void publish();
  void track_peak_forces();

  PlantConfig config_;
  JointVector divergence_limits_;
  World world_;
  SeaDrives drives_;
  Sensors sensors_;
  SensorReadings readings_;
  GroundTruth truth_;
  PlantStatus status_;
  double time_s_ = 0.0;
  long physics_steps_ = 0;            // time is steps x dt, not a running sum (in steps of
                                      // period / substeps, also at free_substeps)
  int last_period_substeps_ = 0;
  long free_periods_ = 0;
  long periods_ = 0;
  JointVector q_, q_dot_, tau_m_reflected_, motor_torque_;
  std::vector<double> summed_force_;  // scratch of track_peak_forces, per body
  struct Push {
    BodyId body = -1;
    Eigen::Vector3d force_N = Eigen::Vector3d::Zero();
    Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  };
  std::array<Push, kMaxPushes> pushes_;
  int push_count_ = 0;
  PlantTimes* times_ = nullptr;
};

}  // namespace seabed
