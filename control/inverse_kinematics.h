#pragma once
// Closed-form inverse kinematics of the BioRob-type arm for Cartesian targets:
// the tool point plus the tool pitch for this 4-DoF arm (base yaw about z,
// then three pitch joints about y, links along z). The pitch is the angle of
// the tool axis from the vertical, pitch = q2 + q3 + q4 (pi: pointing down).
// Solutions respect the URDF's joint limits: a joint angle outside them is
// tried 2 pi further either way, and a branch still outside is not a solution.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "control/robot_model.h"
#include "description/joint_vector.h"

namespace seabed {

class ArmInverseKinematics {
 public:
  // Reads the link lengths off the model at q = 0. Throws InputError when the
  // arm is not of this kind (joint offsets off the link axes, other axes).
  explicit ArmInverseKinematics(const RobotModel& model, const RobotDescription& description);

  // The solution within the joint limits nearest to `hint` (elbow up or down);
  // false when the target is out of reach or every solution needs a joint
  // beyond its limit. No allocation.
  bool solve(const Eigen::Vector3d& tool_position_m, double pitch_rad, const JointVector& hint,
             JointVector* q) const;

  // Why solve() refuses a target, for messages: "out of the arm's reach at
  // that pitch", or the joint and limit the nearest solution needs beyond
  // ("needs joint 4 (wrist) at 131.2 deg, beyond its upper limit 114.6 deg (URDF)");
  // "" when solve() succeeds. Allocates; not for the control-rate path.
  std::string why_unreachable(const Eigen::Vector3d& tool_position_m, double pitch_rad,
                              const JointVector& hint) const;

 private:
  // Joint i's angle moved into its limits by a turn either way if that
  // brings it there; else as it was.
  double into_limits(int i, double q_rad) const;
  bool within_limits(int i, double q_rad) const {
    return q_rad >= lower_rad_[i] && q_rad <= upper_rad_[i];
  }

  double shoulder_height_m_ = 0.0;  // shoulder axis above the base frame
  double upper_m_ = 0.0, fore_m_ = 0.0, hand_m_ = 0.0;
  double lower_rad_[4] = {}, upper_rad_[4] = {};  // the URDF's joint limits
  std::vector<std::string> joint_names_;
};

}  // namespace seabed
