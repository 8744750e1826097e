// The default gains of both controllers, tuned on the plant in the paper's
// order: motor side first, then joint side (see docs/controllers.md).

#include "control/controller.h"

namespace seabed {
namespace {

// Joints 1-4; a longer arm repeats joint 4's value.
JointVector per_joint(int dof, double j1, double j2, double j3, double j4) {
  JointVector v(dof);
  const double values[] = {j1, j2, j3, j4};
  for (int i = 0; i < dof; ++i) v(i) = values[i < 4 ? i : 3];
  return v;
}

}  // namespace

ControllerGains ControllerGains::defaults(int dof) {
  ControllerGains g;
  g.k_theta_Nm_per_rad = per_joint(dof, 100.0, 100.0, 40.0, 20.0);
  g.d_theta_Nms_per_rad = per_joint(dof, 3.0, 3.0, 1.2, 0.6);
  g.k_q_Nm_per_rad = per_joint(dof, 60.0, 60.0, 24.0, 12.0);
  g.d_q_Nms_per_rad = per_joint(dof, 3.0, 3.0, 1.2, 0.6);
  g.k_i_Nm_per_rad_s = per_joint(dof, 30.0, 30.0, 12.0, 6.0);
  return g;
}

// With the breakaway compensation the rotor follows small commands, and the
// joint-side D reaches the link: 2.5x the default D_q raises the link mode's
// damping ratio from 0.12 to about 0.3 on the one-joint linearisation of
// joint 2 (link 0.3 kg m^2 on its 40 Nm/rad spring, the 3 ms velocity
// filter); joint 4 only 2x: its light link rings on at 2.5x when n_t is 20 %
// low (the gains reach the plant 1.56x larger). docs/controllers.md, Settling.
JointVector ControllerGains::breakaway_d_q(int dof) { return per_joint(dof, 7.5, 7.5, 3.0, 1.2); }

}  // namespace seabed
