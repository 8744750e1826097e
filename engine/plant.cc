#include "engine/plant.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "description/check.h"
#include "description/sea_transmission.h"

namespace seabed {

Plant::Plant(const RobotDescription& description, const PlantConfig& config)
    : Plant(description, config, DriveParams::from(description)) {}

Plant::Plant(const RobotDescription& description, const PlantConfig& config, DriveParams drives)
    : config_(config),
      world_(description, config.world),
      drives_(std::move(drives)),
      sensors_(description, config.sensors) {
  SEABED_CHECK(config_.substeps >= 1 && config_.control_period_s > 0.0);
  SEABED_CHECK(!config_.adaptive_substeps || (config_.free_substeps >= 1 && config_.adaptive_margin_m > 0.0));
  divergence_limits_.resize(description.dof());
  for (int i = 0; i < description.dof(); ++i)
    divergence_limits_(i) = description.joints[i].velocity_limit_rad_per_s * config_.divergence_velocity_margin;
  for (const ObstacleSpec& obstacle : config_.obstacles) world_.add_obstacle(obstacle);
  initialise();
}

void Plant::initialise() {
  const int n = dof();
  q_ = config_.initial_q_rad.size() == n ? config_.initial_q_rad : JointVector(JointVector::Zero(n));
  q_dot_.setZero(n);
  tau_m_reflected_.setZero(n);
  motor_torque_.setZero(n);
  world_.set_arm_state(q_, q_dot_);
  JointVector g;
  if (config_.start_in_equilibrium)
    world_.gravity_torques(&g);
  else
    g.setZero(n);
  drives_.reset(drives_.equilibrium_rotor_positions(q_, g));
  drives_.set_mode(config_.drive_mode);
  drives_.update_springs(q_, q_dot_);
  if (config_.start_held_by_motors) drives_.hold_rotors();
  truth_.contacts.reserve(256);
  truth_.peak_normal_force_N.assign(world_.bodies().size(), 0.0);
  summed_force_.assign(world_.bodies().size(), 0.0);
  publish();
}

bool Plant::step(const MotorCommand& command) {
  if (status_.diverged) return false;
  using Clock = std::chrono::steady_clock;
  const bool timed = times_ != nullptr;
  const Clock::time_point step_start = timed ? Clock::now() : Clock::time_point();
  const int n = dof();
  SEABED_CHECK(command.motor_torque_Nm.size() == n);
  const JointVector& reduction = drives_.params().reduction;
  for (int i = 0; i < n; ++i) tau_m_reflected_(i) = command.motor_torque_Nm(i) * reduction(i);
  const int substeps = period_substeps();
  const double dt = config_.control_period_s / substeps;
  const double full_dt = config_.control_period_s / config_.substeps;
  const long period_start = physics_steps_;
  std::fill(truth_.peak_normal_force_N.begin(), truth_.peak_normal_force_N.end(), 0.0);
  for (int s = 0; s < substeps; ++s) {
    world_.arm_state(&q_, &q_dot_);
    world_.add_joint_torques(drives_.update_springs(q_, q_dot_));
    for (int k = 0; k < push_count_; ++k)
      world_.add_body_force(pushes_[k].body, pushes_[k].force_N, pushes_[k].point_m);
    drives_.step_rotors(dt, tau_m_reflected_);
    if (timed) {
      const Clock::time_point bullet_start = Clock::now();
      world_.step(dt);
      times_->bullet_s += std::chrono::duration<double>(Clock::now() - bullet_start).count();
      ++times_->substeps;
    } else {
      world_.step(dt);
    }
    track_peak_forces();
    if (substeps == config_.substeps) {
      ++physics_steps_;
      time_s_ = static_cast<double>(physics_steps_) * dt;
    } else {
      time_s_ = static_cast<double>(period_start) * full_dt + static_cast<double>(s + 1) * dt;
    }
    check_state();
    if (status_.diverged) break;
  }
  if (substeps != config_.substeps && !status_.diverged) {
    physics_steps_ = period_start + config_.substeps;
    time_s_ = static_cast<double>(physics_steps_) * full_dt;
  }
  last_period_substeps_ = substeps;
  ++periods_;
  if (substeps != config_.substeps) ++free_periods_;
  world_.arm_state(&q_, &q_dot_);
  drives_.update_springs(q_, q_dot_);
  publish();
  if (timed) times_->step_s += std::chrono::duration<double>(Clock::now() - step_start).count();
  return !status_.diverged;
}

int Plant::period_substeps() {
  if (!config_.adaptive_substeps || config_.free_substeps >= config_.substeps) return config_.substeps;
  // No contact can begin within the period: no pair is nearer than the margin
  // now, and the margin is at least twice what any relative motion of two
  // bodies covers in the period (the arm's bound, and a free obstacle's both
  // ways: against the arm and against another free one). The speed grows the
  // margin instead of forcing the full count, so that a fast swing far from
  // everything does not switch the step (a state-dependent switch of the step
  // breaks symplectic Euler's energy bound: docs/performance.md).
  const double speed = world_.arm_point_speed_bound() + 2.0 * world_.obstacle_point_speed_bound();
  const double margin = std::max(config_.adaptive_margin_m, 2.0 * speed * config_.control_period_s);
  return world_.any_pair_within(margin) ? config_.substeps : config_.free_substeps;
}

void Plant::check_state() {
  world_.arm_state(&q_, &q_dot_);
  const DriveState& d = drives_.state();
  for (int i = 0; i < dof(); ++i) {
    const double limit = divergence_limits_(i);
    const char* what = nullptr;
    double speed = -1.0;  // the runaway velocity, when that is what it is
    if (!std::isfinite(q_(i)) || !std::isfinite(q_dot_(i)))
      what = "non-finite joint state";
    else if (!std::isfinite(d.phi_rad(i)) || !std::isfinite(d.phi_dot_rad_per_s(i)))
      what = "non-finite rotor state";
    else if (std::abs(q_dot_(i)) > limit) {
      what = "joint velocity beyond the divergence limit";
      speed = std::abs(q_dot_(i));
    } else if (std::abs(d.phi_dot_rad_per_s(i)) > limit) {
      what = "rotor velocity beyond the divergence limit";
      speed = std::abs(d.phi_dot_rad_per_s(i));
    }
    if (what != nullptr) {
      status_.diverged = true;
      status_.time_s = time_s_;
      status_.joint = i;
      std::ostringstream reason;
      reason.precision(4);
      reason << std::fixed << "diverged at t = " << time_s_ << " s in joint " << i + 1 << ": "
             << what;
      if (speed >= 0.0)
        reason << std::setprecision(1) << " (" << speed << " rad/s, limit " << limit << " rad/s)";
      status_.reason = reason.str();
      return;
    }
  }
}

void Plant::publish() {
  const DriveState& d = drives_.state();
  const JointVector& reduction = drives_.params().reduction;
  for (int i = 0; i < dof(); ++i) motor_torque_(i) = d.tau_m_Nm(i) / reduction(i);
  truth_.time_s = time_s_;
  truth_.q_rad = q_;
  truth_.q_dot_rad_per_s = q_dot_;
  truth_.phi_rad = d.phi_rad;
  truth_.phi_dot_rad_per_s = d.phi_dot_rad_per_s;
  truth_.theta_motor_rad = d.phi_rad.cwiseProduct(reduction);
  joint_side_motor_position(reduction, drives_.params().coupling, truth_.theta_motor_rad, q_,
                            &truth_.theta_j_rad);
  truth_.tau_el_Nm = d.tau_el_Nm;
  truth_.tau_joint_Nm = d.tau_joint_Nm;
  truth_.tau_f_Nm = d.tau_f_Nm;
  truth_.tau_m_Nm = d.tau_m_Nm;
  truth_.contacts.clear();
  for (const ContactPoint& c : world_.contacts())
    if (truth_.contacts.size() < truth_.contacts.capacity()) truth_.contacts.push_back(c);
  truth_.tool_pose = world_.tool_pose();
  truth_.body_poses.resize(world_.bodies().size());  // allocates only when a body was added
  for (std::size_t b = 0; b < truth_.body_poses.size(); ++b)
    truth_.body_poses[b] = world_.body_pose(static_cast<BodyId>(b));
  sensors_.read(time_s_, truth_.theta_motor_rad, q_, motor_torque_, &readings_);
}

void Plant::track_peak_forces() {
  if (summed_force_.size() != world_.bodies().size()) {  // an obstacle was added since
    summed_force_.resize(world_.bodies().size(), 0.0);
    truth_.peak_normal_force_N.resize(world_.bodies().size(), 0.0);
  }
  std::fill(summed_force_.begin(), summed_force_.end(), 0.0);
  for (const ContactPoint& c : world_.contacts()) {
    summed_force_[c.body_a] += std::abs(c.normal_force_N);
    summed_force_[c.body_b] += std::abs(c.normal_force_N);
  }
  for (std::size_t b = 0; b < summed_force_.size(); ++b)
    truth_.peak_normal_force_N[b] = std::max(truth_.peak_normal_force_N[b], summed_force_[b]);
}

void Plant::set_push(BodyId body, const Eigen::Vector3d& force_world_N,
                     const Eigen::Vector3d& point_in_body_m) {
  clear_push();
  add_push(body, force_world_N, point_in_body_m);
}

bool Plant::add_push(BodyId body, const Eigen::Vector3d& force_world_N,
                     const Eigen::Vector3d& point_in_body_m) {
  if (body < 0 || push_count_ >= kMaxPushes) return false;
  pushes_[push_count_++] = Push{body, force_world_N, point_in_body_m};
  return true;
}

void Plant::clear_push() { push_count_ = 0; }

}  // namespace seabed
