#include "control/inverse_kinematics.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "description/input_error.h"

namespace seabed {

ArmInverseKinematics::ArmInverseKinematics(const RobotModel& model,
                                           const RobotDescription& description) {
  const auto bad = [&](const std::string& why) {
    throw InputError(description.urdf_path.string(), "inverse kinematics", why);
  };
  if (description.dof() != 4) bad("needs a 4-joint arm");
  if (!description.joints[0].axis.isApprox(Eigen::Vector3d::UnitZ()))
    bad("joint 1 must turn about z");
  for (int i = 1; i < 4; ++i)
    if (!description.joints[i].axis.isApprox(Eigen::Vector3d::UnitY()))
      bad("joints 2 to 4 must turn about y");
  const JointVector zero = JointVector::Zero(4);
  const Eigen::Vector3d shoulder = model.link_pose(zero, 1).translation();
  const Eigen::Vector3d elbow = model.link_pose(zero, 2).translation();
  const Eigen::Vector3d wrist = model.link_pose(zero, 3).translation();
  const Eigen::Vector3d tool = model.tool_pose(zero).translation();
  for (const Eigen::Vector3d& p : {shoulder, elbow, wrist, tool})
    if (std::hypot(p.x(), p.y()) > 1e-9) bad("joints and tool must lie on the z axis at q = 0");
  shoulder_height_m_ = shoulder.z();
  upper_m_ = elbow.z() - shoulder.z();
  fore_m_ = wrist.z() - elbow.z();
  hand_m_ = tool.z() - wrist.z();
  for (int i = 0; i < 4; ++i) {
    const JointDescription& joint = description.joints[static_cast<std::size_t>(i)];
    if (!(joint.lower_rad <= joint.upper_rad)) bad("joint " + joint.name + " has its lower limit above its upper");
    lower_rad_[i] = joint.lower_rad;
    upper_rad_[i] = joint.upper_rad;
    joint_names_.push_back(joint.name);
  }
}

double ArmInverseKinematics::into_limits(int i, double q_rad) const {
  constexpr double kTurn = 2.0 * std::numbers::pi;
  if (within_limits(i, q_rad)) return q_rad;
  if (within_limits(i, q_rad - kTurn)) return q_rad - kTurn;
  if (within_limits(i, q_rad + kTurn)) return q_rad + kTurn;
  return q_rad;
}

bool ArmInverseKinematics::solve(const Eigen::Vector3d& tool_position_m, double pitch_rad,
                                 const JointVector& hint, JointVector* q) const {
  q->resize(4);
  const double yaw = std::atan2(tool_position_m.y(), tool_position_m.x());
  const double radius = std::hypot(tool_position_m.x(), tool_position_m.y());
  // The hand's reach out and up; each transcendental once (it runs three
  // times per control period in a Cartesian segment).
  const double hand_out_m = hand_m_ * std::sin(pitch_rad);
  const double hand_up_m = hand_m_ * std::cos(pitch_rad);
  double best = std::numeric_limits<double>::infinity();
  // With a hint, a branch is given up as soon as the squared distance over the
  // joints known so far is no smaller than the best: its full distance, a sum
  // of more non-negative terms, cannot be smaller either (rounding is
  // monotone), so the result is exactly that of trying all four branches,
  // without the atan2 and sincos of the far ones.
  const bool has_hint = hint.size() == 4;
  const auto square = [](double v) { return v * v; };
  // Facing the target, or turned away from it with the arm leaning back over
  // the base; each with the elbow either way.
  for (const double facing : {1.0, -1.0}) {
    const double q1 =
        into_limits(0, facing > 0.0 ? yaw : (yaw > 0.0 ? yaw - std::numbers::pi : yaw + std::numbers::pi));
    if (!within_limits(0, q1)) continue;
    const double d1 = has_hint ? square(q1 - hint(0)) : 0.0;
    if (has_hint && d1 >= best) continue;
    const double r = facing * radius;
    // In the arm's plane: r out, h up from the shoulder; the wrist sits a hand
    // length back along the tool axis.
    const double wr = r - hand_out_m;
    const double wh = tool_position_m.z() - shoulder_height_m_ - hand_up_m;
    const double cos_elbow =
        (wr * wr + wh * wh - upper_m_ * upper_m_ - fore_m_ * fore_m_) / (2.0 * upper_m_ * fore_m_);
    if (!(std::abs(cos_elbow) <= 1.0)) continue;
    const double alpha = std::atan2(wr, wh);  // angle of the wrist from the vertical
    const double elbow_rad = std::acos(cos_elbow);
    for (const double elbow : {1.0, -1.0}) {
      const double q3 = into_limits(2, elbow * elbow_rad);
      if (!within_limits(2, q3)) continue;
      if (has_hint && d1 + square(q3 - hint(2)) >= best) continue;
      const double q2 =
          into_limits(1, alpha - std::atan2(fore_m_ * std::sin(q3), upper_m_ + fore_m_ * std::cos(q3)));
      const double q4 = into_limits(3, pitch_rad - q2 - q3);
      if (!within_limits(1, q2) || !within_limits(3, q4)) continue;
      JointVector candidate(4);
      candidate << q1, q2, q3, q4;
      // Without a hint: facing the target, elbow bent forward.
      const double distance = has_hint ? (candidate - hint).squaredNorm()
                                       : (facing > 0.0 ? 0.0 : 2.0) + (elbow > 0.0 ? 0.0 : 1.0);
      if (distance < best) {
        best = distance;
        *q = candidate;
      }
    }
  }
  if (!std::isfinite(best)) return false;
  return true;
}

std::string ArmInverseKinematics::why_unreachable(const Eigen::Vector3d& tool_position_m, double pitch_rad,
                                                  const JointVector& hint) const {
  JointVector q;
  if (solve(tool_position_m, pitch_rad, hint, &q)) return "";
  // The same branches without the limits; the one nearest to them (least
  // total excess) names its worst joint.
  const double yaw = std::atan2(tool_position_m.y(), tool_position_m.x());
  const double radius = std::hypot(tool_position_m.x(), tool_position_m.y());
  double least_excess = std::numeric_limits<double>::infinity();
  int worst_joint = -1;
  double worst_angle = 0.0;
  for (const double facing : {1.0, -1.0}) {
    const double q1 = facing > 0.0 ? yaw : (yaw > 0.0 ? yaw - std::numbers::pi : yaw + std::numbers::pi);
    const double wr = facing * radius - hand_m_ * std::sin(pitch_rad);
    const double wh = tool_position_m.z() - shoulder_height_m_ - hand_m_ * std::cos(pitch_rad);
    const double cos_elbow =
        (wr * wr + wh * wh - upper_m_ * upper_m_ - fore_m_ * fore_m_) / (2.0 * upper_m_ * fore_m_);
    if (!(std::abs(cos_elbow) <= 1.0)) continue;
    for (const double elbow : {1.0, -1.0}) {
      const double q3 = elbow * std::acos(cos_elbow);
      const double q2 = std::atan2(wr, wh) - std::atan2(fore_m_ * std::sin(q3), upper_m_ + fore_m_ * std::cos(q3));
      const double angles[4] = {into_limits(0, q1), into_limits(1, q2), into_limits(2, q3),
                                into_limits(3, pitch_rad - q2 - q3)};
      double excess = 0.0, worst = 0.0;
      int joint = -1;
      for (int i = 0; i < 4; ++i) {
        const double beyond = std::max(angles[i] - upper_rad_[i], lower_rad_[i] - angles[i]);
        if (beyond <= 0.0) continue;
        excess += beyond;
        if (beyond > worst) {
          worst = beyond;
          joint = i;
        }
      }
      if (joint >= 0 && excess < least_excess) {
        least_excess = excess;
        worst_joint = joint;
        worst_angle = angles[joint];
      }
    }
  }
  if (worst_joint < 0) return "out of the arm's reach at that pitch";
  constexpr double kDegPerRad = 180.0 / std::numbers::pi;
  const bool above = worst_angle > upper_rad_[worst_joint];
  char text[200];
  std::snprintf(text, sizeof text, "needs joint %d (%s) at %.1f deg, beyond its %s limit %.1f deg (URDF)",
                worst_joint + 1, joint_names_[static_cast<std::size_t>(worst_joint)].c_str(),
                worst_angle * kDegPerRad, above ? "upper" : "lower",
                (above ? upper_rad_[worst_joint] : lower_rad_[worst_joint]) * kDegPerRad);
  return text;
}

}  // namespace seabed
