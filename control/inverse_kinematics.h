#pragma once
// Closed-form inverse kinematics of the BioRob-type arm for Cartesian targets:
// the tool point plus the tool pitch for this 4-DoF arm (base yaw about z,
// then three pitch joints about y, links along z). The pitch is the angle of
// the tool axis from the vertical, pitch = q2 + q3 + q4 (pi: pointing down).

#include <Eigen/Core>

#include "control/robot_model.h"
#include "description/joint_vector.h"

namespace seabed {

class ArmInverseKinematics {
 public:
  // Reads the link lengths off the model at q = 0. Throws InputError when the
  // arm is not of this kind (joint offsets off the link axes, other axes).
  explicit ArmInverseKinematics(const RobotModel& model, const RobotDescription& description);

  // The solution nearest to `hint` (elbow up or down); false when the target
  // is out of reach. No allocation.
  bool solve(const Eigen::Vector3d& tool_position_m, double pitch_rad, const JointVector& hint,
             JointVector* q) const;

 private:
  double shoulder_height_m_ = 0.0;  // shoulder axis above the base frame
  double upper_m_ = 0.0, fore_m_ = 0.0, hand_m_ = 0.0;
};

}  // namespace seabed
