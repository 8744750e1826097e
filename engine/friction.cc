#include "engine/friction.h"

#include <cmath>

#include "description/check.h"

namespace seabed {

double dry_friction_Nm(const FrictionParams& params, double speed_rad_per_s,
                       double tau_el_abs_Nm) {
  const double x = speed_rad_per_s / params.stribeck_velocity_rad_per_s;
  return params.coulomb_Nm + (params.static_Nm - params.coulomb_Nm) * std::exp(-x * x) +
         params.load_coefficient * tau_el_abs_Nm;
}

FrictionStep step_friction(const FrictionParams& params, double inertia_kgm2, double dt_s,
                           double v_old, double v_free, double tau_el_abs_Nm) {
  SEABED_CHECK(inertia_kgm2 > 0.0 && dt_s > 0.0);
  const double gain = dt_s / inertia_kgm2;  // velocity change per Nm over the step
  // The breakaway torque applies while the rotor starts from rest or reverses.
  const bool from_rest = v_old == 0.0 || (v_old > 0.0) != (v_free > 0.0);
  const double dry = dry_friction_Nm(params, from_rest ? 0.0 : std::abs(v_old), tau_el_abs_Nm);
  FrictionStep out;
  if (std::abs(v_free) <= gain * dry) {
    out.velocity_rad_per_s = 0.0;  // friction absorbs the whole motion: stick
  } else {
    const double v_slip = v_free - std::copysign(gain * dry, v_free);
    out.velocity_rad_per_s = v_slip / (1.0 + gain * params.viscous_Nms_per_rad);
  }
  out.torque_Nm = (v_free - out.velocity_rad_per_s) / gain;
  return out;
}

}  // namespace seabed
