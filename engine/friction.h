#pragma once
// Drive friction reflected to the joint side: Coulomb
// with a Stribeck breakaway peak, viscous, and a load-dependent part
// proportional to the transmitted elastic torque,
//   tau_f = sign(v) [F_c + (F_s - F_c) exp(-(v / v_s)^2) + mu |tau_el|] + F_v v.
//
// Integrated implicitly, so that sticking is exact and stable at any step: a
// rotor whose free motion over the step friction can absorb comes to rest
// (and stays there while the other torques stay below the breakaway torque).

#include "description/robot_description.h"

namespace seabed {

// The dry (Coulomb + Stribeck + load) friction magnitude at speed |v| [Nm].
double dry_friction_Nm(const FrictionParams& params, double speed_rad_per_s,
                       double tau_el_abs_Nm);

struct FrictionStep {
  double velocity_rad_per_s = 0.0;  // rotor velocity at the end of the step
  double torque_Nm = 0.0;           // mean friction torque over the step (opposes motion)
};

// One step of the rotor velocity under friction. `v_old` is the velocity at the
// start of the step, `v_free` the velocity the other torques alone would give
// at its end; inertia [kg m^2] and dt [s] positive.
FrictionStep step_friction(const FrictionParams& params, double inertia_kgm2, double dt_s,
                           double v_old, double v_free, double tau_el_abs_Nm);

}  // namespace seabed
