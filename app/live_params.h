#pragma once
// The scenario keys that `seabed serve` changes at the next control period,
// with no restart (docs/protocol.md, "Parameters"). One list for both ends:
// web/params.cc calls these keys live (param_kind) and writes their values
// (params_document); Session::apply_live_params copies the gains of
// kLiveGains into the running controller, and hands the supervisor its whole
// SupervisorParams, which holds the keys of kLiveSupervisorPaths.

#include "control/controller.h"

namespace seabed {

// Keys of SupervisorParams (safety/contact_supervisor.h).
inline constexpr const char* kLiveSupervisorPaths[] = {
    "control.contact_threshold_N",        "control.contact_hysteresis_N",
    "control.contact_min_dwell_s",        "control.contact_release_distance_m",
    "control.contact_release_blend_s",    "control.contact_mode",
    "control.contact_hold_friction",
    "control.detector.kind",              "control.detector.joint_contact_threshold_Nm",
    "control.detector.joint_collision_threshold_Nm", "control.detector.joint_fallback",
    "control.detector.highpass_time_constant_s", "control.detector.adaptive_speed_gain_Ns_per_m",
    "control.reaction.kind",              "control.reaction.retreat_distance_m",
    "control.reaction.retreat_time_s",    "control.reaction.hold_give_way_m",
};

// A gain of ControllerGains: its key and its field, per joint or one value
// (exactly one of the two is set).
struct LiveGain {
  const char* path;
  JointVector ControllerGains::*per_joint = nullptr;
  double ControllerGains::*scalar = nullptr;
};

inline constexpr LiveGain kLiveGains[] = {
    {"control.gains.k_theta_Nm_per_rad", &ControllerGains::k_theta_Nm_per_rad},
    {"control.gains.d_theta_Nms_per_rad", &ControllerGains::d_theta_Nms_per_rad},
    {"control.gains.k_q_Nm_per_rad", &ControllerGains::k_q_Nm_per_rad},
    {"control.gains.d_q_Nms_per_rad", &ControllerGains::d_q_Nms_per_rad},
    {"control.gains.k_i_Nm_per_rad_s", &ControllerGains::k_i_Nm_per_rad_s},
    {"control.gains.integral_zone_m", nullptr, &ControllerGains::integral_zone_m},
};

}  // namespace seabed
