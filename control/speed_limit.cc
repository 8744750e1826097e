#include "control/speed_limit.h"

#include <algorithm>
#include <cmath>

namespace seabed {
namespace {

// The rate never quite stops the trajectory: at 1 % it creeps on, and the
// plan's full-rate velocity stays known (the reference's velocity over its rate).
constexpr double kMinRate = 0.01;
// Below this speed a velocity has no direction worth the name [m/s].
constexpr double kStill_m_per_s = 1e-3;
// The rate's slew is a / |v|, with |v| at least this [m/s]: a plan at rest
// may change its rate quickly, it moves nothing.
constexpr double kSlewSpeedFloor_m_per_s = 0.05;

double reduced_mass(double arm_kg, double human_kg) {
  if (!std::isfinite(human_kg)) return arm_kg;
  return arm_kg * human_kg / (arm_kg + human_kg);
}

}  // namespace

std::string SpeedLimitParams::validate() const {
  if (!(margin > 0.0 && margin <= 1.0)) return "margin: expected a number in (0, 1]";
  if (!(distance_m >= 0.0) || !std::isfinite(distance_m)) return "distance_m: expected a distance >= 0";
  if (!(deceleration_m_per_s2 > 0.0) || !std::isfinite(deceleration_m_per_s2))
    return "deceleration_m_per_s2: expected a positive deceleration";
  if (!(tool_radius_m >= 0.0) || !std::isfinite(tool_radius_m)) return "tool_radius_m: expected a radius >= 0";
  for (const SpeedLimitZone& z : zones) {
    if (!(z.radius_m >= 0.0) || !z.centre_m.allFinite()) return "zone " + z.name + ": bad position or radius";
    if (!(z.human_mass_kg > 0.0) || !(z.stiffness_N_per_m > 0.0) || !(z.force_limit_N > 0.0))
      return "zone " + z.name + ": its body model needs a positive mass, spring constant and force limit";
  }
  return "";
}

SpeedLimiter::SpeedLimiter(const SpeedLimitParams& params, const RobotModel& model)
    : params_(params), model_(model) {
  mass_.setZero(model.dof(), model.dof());
  jacobian_.setZero(3, model.dof());
  reference_jacobian_.setZero(3, model.dof());
}

SpeedLimiter::SpeedLimiter(const SpeedLimitParams& params, const RobotModel& model,
                           const TrajectorySpec& trajectory, const RobotDescription& description)
    : SpeedLimiter(params, model) {
  if (!params_.enabled || params_.zones.empty()) return;
  // The plan at full rate, every stop gate taken to open at once (the tool on
  // its reference), sampled at kPlanStep_s or finer than kPlanSamples per segment.
  constexpr double kPlanStep_s = 2e-3;
  constexpr double kPlanSamples = 4000.0;
  Trajectory plan(trajectory, model, description);
  segment_rates_.assign(trajectory.waypoints.size(), 1.0);
  const int last = model.dof() - 1;
  double t = 0.0;
  Eigen::Vector3d tool = model.tool_pose(trajectory.start_q_rad).translation();
  SpeedLimitState scratch;
  for (std::size_t k = 0; k < trajectory.waypoints.size(); ++k) {
    const Waypoint& w = trajectory.waypoints[k];
    const double step = std::max(kPlanStep_s, w.duration_s / kPlanSamples);
    const double end = t + w.duration_s + w.dwell_s;
    for (; t < end - 1e-12; t += step) {
      const Reference& r = plan.update(t, tool);
      tool = model.tool_pose(r.q_d_rad).translation();
      if (r.finished || r.segment != static_cast<int>(k)) continue;
      model.point_jacobian(r.q_d_rad, last, tool, &reference_jacobian_);
      const Eigen::Vector3d planned = reference_jacobian_ * r.q_dot_d_rad_per_s;
      jacobian_ = reference_jacobian_;
      const double rate = binding_rate(r.q_d_rad, tool, planned, planned, 1.0, &scratch);
      segment_rates_[k] = std::min(segment_rates_[k], rate);
    }
    t = end;
  }
}

double SpeedLimiter::binding_rate(const JointVector& q, const Eigen::Vector3d& tool,
                                  const Eigen::Vector3d& planned, const Eigen::Vector3d& measured,
                                  double rate_now, SpeedLimitState* s) {
  // jacobian_: the tool point's at q (set by the caller).
  s->zone = -1;
  s->gap_m = s->allowed_m_per_s = s->permissible_m_per_s = -1.0;
  s->arm_mass_kg = s->planned_normal_m_per_s = s->measured_normal_m_per_s = 0.0;
  model_.mass_matrix(q, &mass_);
  const Eigen::Vector3d motion = planned.norm() > kStill_m_per_s    ? Eigen::Vector3d(planned.normalized())
                                 : measured.norm() > kStill_m_per_s ? Eigen::Vector3d(measured.normalized())
                                                                    : Eigen::Vector3d::Zero();
  const double motion_mass_kg = motion.isZero() ? 0.0 : effective_mass_kg(mass_, jacobian_, motion);
  double target = 1.0;
  for (std::size_t i = 0; i < params_.zones.size(); ++i) {
    const SpeedLimitZone& zone = params_.zones[i];
    const Eigen::Vector3d line = zone.centre_m - tool;
    const double distance = line.norm();
    const double gap = distance - zone.radius_m - params_.tool_radius_m;
    if (gap > params_.distance_m) continue;
    const Eigen::Vector3d u = distance > 1e-9 ? Eigen::Vector3d(line / distance) : motion;
    const double planned_normal = planned.dot(u), measured_normal = measured.dot(u);
    if (planned_normal <= 0.0 && measured_normal <= 0.0) continue;  // not closing in
    const double arm_kg = std::max(motion_mass_kg, u.isZero() ? 0.0 : effective_mass_kg(mass_, jacobian_, u));
    if (!std::isfinite(arm_kg) || !(arm_kg > 0.0)) continue;
    const double mu = reduced_mass(arm_kg, zone.human_mass_kg);
    const double v_max = zone.force_limit_N / std::sqrt(mu * zone.stiffness_N_per_m);
    const double v_limit = params_.margin * v_max;
    const double allowed =
        std::sqrt(v_limit * v_limit + 2.0 * params_.deceleration_m_per_s2 * std::max(0.0, gap));
    double zone_target = 1.0;
    if (planned_normal > 0.0) zone_target = std::min(zone_target, allowed / planned_normal);
    if (measured_normal > allowed) zone_target = std::min(zone_target, rate_now * allowed / measured_normal);
    if (s->zone < 0 || zone_target < target) {
      target = std::min(target, zone_target);
      s->zone = static_cast<int>(i);
      s->gap_m = gap;
      s->allowed_m_per_s = allowed;
      s->permissible_m_per_s = v_max;
      s->arm_mass_kg = arm_kg;
      s->planned_normal_m_per_s = planned_normal;
      s->measured_normal_m_per_s = measured_normal;
    }
  }
  return std::clamp(target, kMinRate, 1.0);
}

const SpeedLimitState& SpeedLimiter::update(const ControlOutput& estimates, const Reference& previous,
                                            double period_s) {
  SpeedLimitState& s = state_;
  const double rate_before = s.rate;
  if (!params_.enabled || params_.zones.empty()) {
    s = SpeedLimitState{};
    return s;
  }
  const int last = model_.dof() - 1;
  // Planned at full rate: the previous reference's tool velocity over its rate.
  const Eigen::Vector3d planned_point = model_.tool_pose(previous.q_d_rad).translation();
  model_.point_jacobian(previous.q_d_rad, last, planned_point, &reference_jacobian_);
  const Eigen::Vector3d planned =
      reference_jacobian_ * previous.q_dot_d_rad_per_s / std::max(previous.time_rate, kMinRate);
  // Measured: the tool point's velocity from the estimated joint rates.
  const Eigen::Vector3d tool = estimates.tool_position_m;
  model_.point_jacobian(estimates.q_hat_rad, last, tool, &jacobian_);
  const Eigen::Vector3d measured = jacobian_ * estimates.q_dot_hat_rad_per_s;
  double target = binding_rate(estimates.q_hat_rad, tool, planned, measured, rate_before, &s);
  const std::size_t segment = static_cast<std::size_t>(std::max(previous.segment, 0));
  if (segment < segment_rates_.size() && !previous.finished) target = std::min(target, segment_rates_[segment]);
  const double slew = params_.deceleration_m_per_s2 /
                      std::max(planned.norm(), kSlewSpeedFloor_m_per_s) * period_s;
  s.rate = std::clamp(target, rate_before - slew, rate_before + slew);
  s.rate = std::clamp(s.rate, kMinRate, 1.0);
  s.rate_dot_per_s = (s.rate - rate_before) / period_s;
  return s;
}

}  // namespace seabed
