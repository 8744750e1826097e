#pragma once
// A scenario: everything one run needs, as loaded from a scenario file
// (JSON with comments; format in docs/scenarios.md, schema in
// assets/scenarios/scenario.schema.json). Field names are the scenario keys.

#include <filesystem>
#include <string>
#include <vector>

#include "control/controller.h"
#include "control/speed_limit.h"
#include "control/trajectory.h"
#include "engine/plant.h"
#include "safety/body_regions.h"
#include "safety/contact_supervisor.h"

namespace seabed {

// The names of ControllerKind in scenarios (control.controller), in the
// --controller options and in metrics.json, in the enum's order.
inline constexpr const char* kControllerKindNames[] = {"basic", "extended"};
inline const char* to_string(ControllerKind kind) {
  return kControllerKindNames[kind == ControllerKind::kBasic ? 0 : 1];
}
inline bool controller_kind_from_string(const std::string& name, ControllerKind* kind) {
  for (const ControllerKind k : {ControllerKind::kBasic, ControllerKind::kExtended}) {
    if (name == to_string(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

// A world event: grasp or release a (dynamic) body by name, either at a time
// (timed) or when the gate of a stop point opens (bound: `at_stop` names the
// stop-point waypoint). Events fire in the order listed; one waits for those
// before it.
struct GraspEvent {
  enum class Kind { kGrasp, kRelease };
  Kind kind = Kind::kGrasp;
  // Timed: when it fires [s]. Bound: its stop point's planned arrival (no
  // waiting), which orders it among the events; it fires when the gate opens.
  double time_s = 0.0;
  std::string at_stop;                // bound: the stop point's waypoint name; timed: empty
  std::string body;
  bool bound() const { return !at_stop.empty(); }
};

// A force on a body (link name or obstacle name) over a time window: the scripted push.
struct Disturbance {
  std::string body;
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();       // world frame
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();       // in the body's frame
  double start_s = 0.0;
  double end_s = 0.0;
};

// A body-region phantom (ISO/TS 15066 Annex A): a sphere whose contact spring
// is the region's spring constant. Free: a body of the region's effective mass
// without gravity (transient contact). Clamped: fixed in the world, backed by
// the surface it sits on (quasi-static clamping; the effective mass plays no
// part). Each phantom is also an obstacle of the same name in `obstacles`.
struct PhantomSpec {
  std::string name;
  BodyRegion region;                   // from the body-region table
  bool clamped = false;
  double contact_area_cm2 = 1.0;       // for the pressure
  double stiffness_N_per_m = 0.0;      // the region's spring constant
};

// An expectation on a metric: `metric` is a dotted path into metrics.json
// (e.g. "contact.max_true_force_N", "joint_error_rms_rad.1"), compared with
// one of lt, le, gt, ge against `value`.
struct Expectation {
  std::string metric;
  std::string op;       // "lt", "le", "gt", "ge"
  double value = 0.0;
  std::string text;     // as written, for reports: "contact.max_true_force_N < 40"
};

struct Scenario {
  std::string name;
  std::string description;
  std::filesystem::path file;          // where it was loaded from (empty if built in code)
  std::filesystem::path robot;         // URDF, resolved
  double duration_s = 5.0;
  double control_period_s = 1.0e-3;
  int substeps = PlantConfig{}.substeps;
  Eigen::Vector3d gravity_m_per_s2 = Eigen::Vector3d(0.0, 0.0, -9.81);
  // Bullet's constraint solver: iterations per physics step, and the residual
  // below which it stops early (WorldConfig; 0: never early).
  int solver_iterations = WorldConfig{}.solver_iterations;
  double solver_residual_threshold_N2s2 = WorldConfig{}.solver_residual_threshold_N2s2;
  // Adaptive substeps (PlantConfig): free_substeps in control periods that
  // start with no contact within adaptive_margin_m.
  bool adaptive_substeps = PlantConfig{}.adaptive_substeps;
  int free_substeps = PlantConfig{}.free_substeps;
  double adaptive_margin_m = PlantConfig{}.adaptive_margin_m;
  // Scales the robot's pulley springs (k1, k2, so k_e) in the plant and in the
  // controller's model alike: another robot, not a model error.
  double spring_stiffness_scale = 1.0;
  std::vector<ObstacleSpec> obstacles; // world.obstacles (tables, payloads, phantoms later)
  std::vector<PhantomSpec> phantoms;   // world.phantoms
  std::vector<GraspEvent> grasps;      // world.events
  TrajectorySpec trajectory;
  ControllerConfig controller;         // control.controller, control.gains, model_errors
  SupervisorParams supervisor;         // control.contact_threshold_N, ...
  SensorConfig sensors;                // sensors.joint_noise_std_rad, sensors.seed, ...
  std::vector<Disturbance> disturbances;
  std::vector<Expectation> expect;
  // safety.speed_limit: the zones (the phantoms' and the declared ones) in the
  // world frame, with their regions' body models; the session moves them into
  // the controller's base frame.
  SpeedLimitParams speed_limit;
};

}  // namespace seabed
