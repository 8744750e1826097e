#include "app/scenario_loader.h"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <utility>

#include "app/scenario_reader.h"
#include "app/text_format.h"
#include "control/robot_model.h"
#include "control/trajectory.h"
#include "description/check.h"
#include "description/input_error.h"
#include "description/json_input.h"
#include "description/resources.h"
#include "description/robot_description.h"
#include "description/user_file.h"
#include "engine/mesh_loader.h"
#include "safety/body_regions.h"

namespace seabed {
namespace {

using namespace scenario_reader;  // the checked reading (app/scenario_reader.h)

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

// Lower bounds of lengths, in m: 0.1 mm, far below any obstacle, phantom or
// tolerance of a table-top arm, and far above Bullet's collision margin noise.
constexpr double kMinLength_m = 1e-4;
// A body lighter than 1 g next to links of about 1 kg makes the contact
// problem stiff beyond what the solver converges on at the substep.
constexpr double kMinMass_kg = 1e-3;

// Joint angles in degrees, one per joint, within the joint limits; to radians.
JointVector joint_angles(const Node& node, const RobotDescription& robot) {
  const int dof = robot.dof();
  const std::string expected = "an array of " + std::to_string(dof) +
                               " joint angles in deg (one per joint of " + robot.name + ")";
  node.require(expected);
  if (!node.value().is_array()) node.fail_expected(expected);
  if (static_cast<int>(node.value().size()) != dof)
    node.fail("expected " + std::to_string(dof) + " joint angles in deg (one per joint of " +
              robot.name + "), got " + std::to_string(node.value().size()));
  JointVector q(dof);
  const std::vector<Node> elements = node.elements(expected);
  for (int i = 0; i < dof; ++i) {
    const JointDescription& joint = robot.joints[static_cast<std::size_t>(i)];
    const Range limits = closed(joint.lower_rad / kRadPerDeg, joint.upper_rad / kRadPerDeg,
                                "an angle within the limits of " + joint.name, "deg");
    q(i) = elements[static_cast<std::size_t>(i)].number(limits) * kRadPerDeg;
  }
  return q;
}

struct ShapeKeys {
  ObstacleSpec::Shape shape;
  std::vector<std::string> keys;
};

const std::map<std::string, ShapeKeys>& shapes() {
  static const std::map<std::string, ShapeKeys> table = {
      {"box", {ObstacleSpec::Shape::kBox, {"size_m"}}},
      {"sphere", {ObstacleSpec::Shape::kSphere, {"radius_m"}}},
      {"cylinder", {ObstacleSpec::Shape::kCylinder, {"radius_m", "length_m"}}},
      {"mesh", {ObstacleSpec::Shape::kMesh, {"mesh", "scale"}}}};
  return table;
}

ObstacleSpec obstacle(const Node& node) {
  node.expect_object("an obstacle: an object with name, shape, its dimensions and position_m");
  ObstacleSpec o;
  o.name = node["name"].nonempty_string("a non-empty obstacle name");
  const Node shape_node = node["shape"];
  const std::string shape = shape_node.string_or("box", "box, sphere, cylinder or mesh");
  const auto found = shapes().find(shape);
  if (found == shapes().end()) shape_node.fail_expected("box, sphere, cylinder or mesh");
  o.shape = found->second.shape;
  const std::vector<std::string>& own = found->second.keys;
  for (const char* key : {"size_m", "radius_m", "length_m", "mesh", "scale"}) {
    if (node[key].present() && std::find(own.begin(), own.end(), key) == own.end())
      node[key].fail(std::string("\"") + key + "\" is not a key of a " + shape + " obstacle (a " +
                     shape + " takes " + join(own, ", ") + ")");
  }
  const Range size = at_least(kMinLength_m, 100.0, "a length", "m");
  switch (o.shape) {
    case ObstacleSpec::Shape::kBox:
      o.box_size_m = node["size_m"].vector3(at_least(kMinLength_m, 100.0, "an edge length", "m"));
      break;
    case ObstacleSpec::Shape::kSphere:
      o.radius_m = node["radius_m"].number(at_least(kMinLength_m, 100.0, "a radius", "m"));
      break;
    case ObstacleSpec::Shape::kCylinder:
      o.radius_m = node["radius_m"].number(at_least(kMinLength_m, 100.0, "a radius", "m"));
      o.length_m = node["length_m"].number(size);
      break;
    case ObstacleSpec::Shape::kMesh: {
      const Node mesh = node["mesh"];
      o.mesh_path = resolve_path(
          mesh, mesh.nonempty_string("the path of a mesh file (OBJ, STL, ...)"), "mesh file");
      o.mesh_scale = node["scale"].vector3_or(Eigen::Vector3d::Ones(),
                                              // 1/1000: a metre mesh down to a millimetre one
                                              at_least(1e-3, 1000.0, "a scale factor", ""));
      try {
        load_triangle_mesh(o.mesh_path, o.mesh_scale);
      } catch (const InputError& error) {
        mesh.fail(std::string("cannot use the mesh: ") + error.what());
      }
      break;
    }
  }
  const Eigen::Vector3d position = node["position_m"].vector3_or(
      Eigen::Vector3d::Zero(), closed(-100.0, 100.0, "a coordinate", "m"));
  const Eigen::Vector3d rpy = node["rpy_deg"].vector3_or(Eigen::Vector3d::Zero(),
                                                         closed(-360.0, 360.0, "an angle", "deg")) *
                              kRadPerDeg;
  // URDF convention: roll, pitch, yaw about the fixed x, y, z axes.
  o.pose = Eigen::Isometry3d::Identity();
  o.pose.translation() = position;
  o.pose.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
  o.mass_kg =
      node["mass_kg"].number_or(0.0, zero_or(kMinMass_kg, 1000.0, "a mass (0: fixed in the world)", "kg"));
  const Node material = node["material"];
  material.expect_object(
      "an object with friction, restitution, stiffness_N_per_m, damping_Ns_per_m");
  const ContactMaterial d;
  o.material.friction =
      material["friction"].number_or(d.friction, closed(0.0, 10.0, "a friction coefficient", ""));
  o.material.restitution = material["restitution"].number_or(
      d.restitution, closed(0.0, 1.0, "a restitution coefficient", ""));
  o.material.stiffness_N_per_m = material["stiffness_N_per_m"].number_or(
      // 1 N/m: softer is no contact at all (a 1 kg body sinks 10 m under gravity).
      d.stiffness_N_per_m, zero_or(1.0, 1e9, "a contact stiffness (0: rigid)", "N/m"));
  o.material.damping_Ns_per_m = material["damping_Ns_per_m"].number_or(
      d.damping_Ns_per_m, closed(0.0, 1e7, "a contact damping", "Ns/m"));
  return o;
}

// A phantom, and the obstacle that stands for it in the world.
PhantomSpec phantom(const Node& node, ObstacleSpec* obstacle) {
  node.expect_object(
      "a phantom: an object with name, region, mode, radius_m, position_m, contact_area_cm2");
  PhantomSpec p;
  p.name = node["name"].nonempty_string("a non-empty phantom name");
  const Node region = node["region"];
  const std::string name = region.nonempty_string("a body region of ISO/TS 15066");
  const BodyRegionTable& table = iso_ts_15066();
  const BodyRegion* found = table.find(name);
  if (found == nullptr)
    region.fail("no body region \"" + name + "\" in " + table.file.filename().string() +
                "; regions: " + join(table.names(), ", "));
  p.region = *found;
  const Node mode = node["mode"];
  const std::string m = mode.nonempty_string("\"free\" or \"clamped\"");
  if (m != "free" && m != "clamped") mode.fail_expected("\"free\" or \"clamped\"");
  p.clamped = m == "clamped";
  p.contact_area_cm2 =
      // 0.01 cm^2 (1 mm^2): ISO/TS 15066 pressures are measured over areas of
      // about 1 cm^2; a smaller area makes the pressure a division by nothing.
      node["contact_area_cm2"].number(at_least(0.01, 1e4, "a contact area", "cm^2"));
  p.stiffness_N_per_m = p.region.spring_constant_N_per_m;

  obstacle->name = p.name;
  obstacle->shape = ObstacleSpec::Shape::kSphere;
  obstacle->radius_m = node["radius_m"].number(at_least(kMinLength_m, 1.0, "a radius", "m"));
  obstacle->pose = Eigen::Isometry3d::Identity();
  obstacle->pose.translation() =
      node["position_m"].vector3(closed(-100.0, 100.0, "a coordinate", "m"));
  obstacle->mass_kg = p.clamped ? 0.0 : p.region.effective_mass_kg;
  obstacle->gravity = false;
  obstacle->material.stiffness_N_per_m = p.stiffness_N_per_m;
  obstacle->material.damping_Ns_per_m = node["damping_Ns_per_m"].number_or(
      0.0, closed(0.0, 1e5, "a tissue damping (0: an undamped spring)", "Ns/m"));
  obstacle->material.friction = node["friction"].number_or(
      ContactMaterial{}.friction, closed(0.0, 10.0, "a friction coefficient", ""));
  obstacle->material.restitution = 0.0;
  return p;
}

void read_world(const Node& world, const RobotDescription& robot, Scenario* s) {
  world.expect_object("an object with obstacles, phantoms and events");
  std::set<std::string> robot_bodies = {robot.base.name};
  for (const LinkDescription& link : robot.links) robot_bodies.insert(link.name);
  for (const Node& node : world["obstacles"].elements("an array of obstacles")) {
    ObstacleSpec o = obstacle(node);
    if (robot_bodies.contains(o.name))
      node["name"].fail("\"" + o.name +
                        "\" is a link of the robot; obstacles need names of their own");
    for (const ObstacleSpec& other : s->obstacles)
      if (other.name == o.name)
        node["name"].fail("an obstacle named \"" + o.name + "\" exists already");
    s->obstacles.push_back(std::move(o));
  }
  for (const Node& node : world["phantoms"].elements("an array of phantoms")) {
    ObstacleSpec o;
    PhantomSpec p = phantom(node, &o);
    if (robot_bodies.contains(p.name))
      node["name"].fail("\"" + p.name +
                        "\" is a link of the robot; phantoms need names of their own");
    for (const ObstacleSpec& other : s->obstacles)
      if (other.name == p.name)
        node["name"].fail("an obstacle or phantom named \"" + p.name + "\" exists already");
    s->obstacles.push_back(std::move(o));
    s->phantoms.push_back(std::move(p));
  }
}

// world.events, once the trajectory is known (an event may name a stop point).
void read_events(const Node& world, Scenario* s) {
  std::vector<std::string> dynamic;
  const auto is_phantom = [&](const std::string& name) {
    return std::any_of(s->phantoms.begin(), s->phantoms.end(),
                       [&](const PhantomSpec& p) { return p.name == name; });
  };
  for (const ObstacleSpec& o : s->obstacles)
    if (o.mass_kg > 0.0 && !is_phantom(o.name)) dynamic.push_back(o.name);
  // The stop points, with when each is planned to be reached (no waiting).
  std::vector<std::string> stops;
  std::map<std::string, double> stop_planned_s;
  std::map<std::string, int> waypoint_count;
  double planned_s = 0.0;
  for (const Waypoint& w : s->trajectory.waypoints) {
    planned_s += w.duration_s;
    ++waypoint_count[w.name];
    if (w.stop && !w.name.empty()) {
      stops.push_back(w.name);
      stop_planned_s.emplace(w.name, planned_s);
    }
    planned_s += w.dwell_s;
  }
  std::map<std::string, double> grasped;  // body -> since when (planned)
  double previous_s = 0.0;
  for (const Node& node : world["events"].elements("an array of events")) {
    node.expect_object(
        "an event: {\"time_s\": t or \"at_stop\": stop point, \"grasp\" or \"release\": body}");
    GraspEvent e;
    const bool timed = node["time_s"].present(), bound = node["at_stop"].present();
    if (timed == bound)
      node.fail(timed ? "expected one of time_s or at_stop, got both"
                      : "missing key \"time_s\" (a time in s) or \"at_stop\" (the name of a stop-point waypoint)");
    // When it is planned to fire: its time, or its stop point's planned arrival.
    double when_s = 0.0;
    if (timed) {
      e.time_s = node["time_s"].number(closed(0.0, s->duration_s, "a time within the run", "s"));
      when_s = e.time_s;
    } else {
      const Node at = node["at_stop"];
      e.at_stop = at.nonempty_string("the name of a stop-point waypoint");
      const auto count = waypoint_count.find(e.at_stop);
      if (count == waypoint_count.end())
        at.fail("no waypoint named \"" + e.at_stop + "\" in /trajectory/waypoints; stop points: " +
                list_or_none(stops));
      if (!stop_planned_s.contains(e.at_stop))
        at.fail("waypoint \"" + e.at_stop +
                "\" is not a stop point (\"stop\": true), so it has no gate to open; stop points: " +
                list_or_none(stops));
      if (count->second > 1)
        at.fail(std::to_string(count->second) + " waypoints are named \"" + e.at_stop +
                "\"; a stop point an event waits for needs a name of its own");
      e.time_s = stop_planned_s[e.at_stop];
      when_s = e.time_s;
    }
    const Node when = node[timed ? "time_s" : "at_stop"];
    if (when_s < previous_s)
      when.fail("events must be in the order they fire: expected a time >= " + format_number(previous_s) +
                " s (the event before), got " +
                (timed ? format_number(when_s) + " s"
                       : "stop point \"" + e.at_stop + "\", planned at " + format_number(when_s) + " s"));
    previous_s = when_s;
    const bool grasp = node["grasp"].present();
    if (grasp == node["release"].present())
      node.fail(grasp ? "expected one of grasp or release, got both"
                      : "missing key \"grasp\" or \"release\" (the name of a dynamic obstacle)");
    e.kind = grasp ? GraspEvent::Kind::kGrasp : GraspEvent::Kind::kRelease;
    const Node body = node[grasp ? "grasp" : "release"];
    e.body = body.nonempty_string("the name of a dynamic obstacle");
    const auto it = std::find_if(s->obstacles.begin(), s->obstacles.end(),
                                 [&](const ObstacleSpec& o) { return o.name == e.body; });
    if (it == s->obstacles.end())
      body.fail("no obstacle named \"" + e.body +
                "\"; dynamic obstacles: " + list_or_none(dynamic));
    if (is_phantom(e.body))
      body.fail("\"" + e.body + "\" is a phantom; only a dynamic obstacle can be " +
                (grasp ? "grasped" : "released") + "; dynamic obstacles: " + list_or_none(dynamic));
    if (it->mass_kg <= 0.0)
      body.fail("\"" + e.body +
                "\" is fixed (mass_kg 0); only a dynamic obstacle (mass_kg > 0) can be " +
                (grasp ? "grasped" : "released") + "; dynamic obstacles: " + list_or_none(dynamic));
    if (grasp && grasped.contains(e.body))
      body.fail("\"" + e.body + "\" is grasped already (since " + format_number(grasped[e.body]) +
                " s)");
    if (!grasp && !grasped.contains(e.body))
      body.fail("\"" + e.body + "\" is not grasped at " + format_number(when_s) +
                " s: a release needs an earlier grasp");
    if (grasp)
      grasped[e.body] = when_s;
    else
      grasped.erase(e.body);
    if (timed) e.at_stop.clear();
    s->grasps.push_back(std::move(e));
  }
}

// Every Cartesian waypoint, and the straight line to it, within reach and the
// joint limits: what the session's trajectory will check, here so that
// `validate` finds it too.
void check_reachable(const Context& context, const RobotDescription& robot, const Scenario& s) {
  const RobotModel model(robot);
  try {
    const Trajectory trajectory(s.trajectory, model, robot);
  } catch (const InputError& error) {
    context.fail(error.field().empty() ? "/trajectory" : "/" + error.field(), error.problem());
  }
}

// A zone of the speed limit from a body region: its model and the force that
// binds (the transient force limit, or the transient pressure limit times the
// contact area when that is lower). Clamped: backed, m_H -> infinity.
SpeedLimitZone speed_limit_zone(const std::string& name, const BodyRegion& region, bool clamped,
                                const Eigen::Vector3d& centre_m, double radius_m,
                                double contact_area_cm2) {
  SpeedLimitZone z;
  z.name = name;
  z.region = region.name;
  z.centre_m = centre_m;
  z.radius_m = radius_m;
  z.human_mass_kg = clamped ? std::numeric_limits<double>::infinity() : region.effective_mass_kg;
  z.stiffness_N_per_m = region.spring_constant_N_per_m;
  z.force_limit_N = region.transient_force_N();
  if (contact_area_cm2 > 0.0)
    z.force_limit_N = std::min(z.force_limit_N, region.transient_pressure_N_per_cm2() * contact_area_cm2);
  return z;
}

void read_safety(const Node& node, Scenario* s) {
  node.expect_object("an object with speed_limit");
  const Node limit = node["speed_limit"];
  limit.expect_object(
      "an object with enabled, margin, distance_m, deceleration_m_per_s2, tool_radius_m, phantoms, zones");
  SpeedLimitParams& p = s->speed_limit;
  p.enabled = limit["enabled"].boolean_or(p.enabled);
  p.margin = limit["margin"].number_or(p.margin, 
      // 1 %: a smaller margin stops the arm near any zone (the speed allowed is ~0).
      at_least(0.01, 1.0, "a fraction of the permissible speed", ""));
  p.distance_m = limit["distance_m"].number_or(
      p.distance_m, closed(0.0, 10.0, "the distance within which a zone counts", "m"));
  p.deceleration_m_per_s2 = limit["deceleration_m_per_s2"].number_or(
      // 0.01 m/s^2: the stopping distance v^2 / 2a of 0.25 m/s is 3 m then; below it, a division by nothing.
      p.deceleration_m_per_s2, at_least(0.01, 100.0, "a braking deceleration", "m/s^2"));
  p.tool_radius_m = limit["tool_radius_m"].number_or(
      p.tool_radius_m, closed(0.0, 1.0, "the radius about the tool point that may strike", "m"));
  if (limit["phantoms"].boolean_or(true))
    for (const PhantomSpec& ph : s->phantoms) {
      const auto it = std::find_if(s->obstacles.begin(), s->obstacles.end(),
                                   [&](const ObstacleSpec& o) { return o.name == ph.name; });
      SEABED_CHECK(it != s->obstacles.end());
      p.zones.push_back(speed_limit_zone(ph.name, ph.region, ph.clamped, it->pose.translation(),
                                         it->radius_m, ph.contact_area_cm2));
    }
  for (const Node& zone : limit["zones"].elements("an array of zones")) {
    zone.expect_object("a zone: an object with name, region, mode, position_m, radius_m, contact_area_cm2");
    const std::string name = zone["name"].nonempty_string("a non-empty zone name");
    const Node region = zone["region"];
    const std::string region_name = region.nonempty_string("a body region of ISO/TS 15066");
    const BodyRegionTable& table = iso_ts_15066();
    const BodyRegion* found = table.find(region_name);
    if (found == nullptr)
      region.fail("no body region \"" + region_name + "\" in " + table.file.filename().string() +
                  "; regions: " + join(table.names(), ", "));
    const Node mode = zone["mode"];
    const std::string m = mode.string_or("free", "\"free\" or \"clamped\"");
    if (m != "free" && m != "clamped") mode.fail_expected("\"free\" or \"clamped\"");
    const Eigen::Vector3d centre = zone["position_m"].vector3(closed(-100.0, 100.0, "a coordinate", "m"));
    const double radius = zone["radius_m"].number(closed(0.0, 10.0, "a radius", "m"));
    const double area = zone["contact_area_cm2"].number_or(
        0.0, zero_or(0.01, 1e4, "a contact area (0: the force limit only)", "cm^2"));  // as a phantom's
    p.zones.push_back(speed_limit_zone(name, *found, m == "clamped", centre, radius, area));
  }
  if (p.enabled && p.zones.empty())
    limit["enabled"].fail("the speed limit is on but has no zone: no phantom in world.phantoms "
                          "(or \"phantoms\": false) and no safety.speed_limit.zones");
}

Waypoint waypoint(const Node& node, const RobotDescription& robot) {
  node.expect_object("a waypoint: an object with duration_s and q_deg or position_m + pitch_deg");
  Waypoint w;
  w.name = node["name"].string_or("", "a waypoint name");
  w.duration_s =
      // 1 ms, the default control period: a shorter segment is over before the
      // controller has seen it, and its planned velocity divides by nothing.
      node["duration_s"].number_or(w.duration_s, at_least(1e-3, 3600.0, "a duration", "s"));
  const bool joint = node["q_deg"].present();
  const bool cartesian = node["position_m"].present();
  if (joint && cartesian)
    node.fail(
        "expected one of q_deg (a joint-space waypoint) or position_m (a Cartesian one), got both");
  if (!joint && !cartesian)
    node.fail(
        "missing key \"q_deg\" (joint angles) or \"position_m\" (a tool position, with pitch_deg)");
  if (joint) {
    if (node["pitch_deg"].present())
      node["pitch_deg"].fail(
          "pitch_deg belongs to a Cartesian waypoint (with position_m), not to one with q_deg");
    w.kind = Waypoint::Kind::kJoint;
    w.q_rad = joint_angles(node["q_deg"], robot);
  } else {
    w.kind = Waypoint::Kind::kCartesian;
    w.position_m = node["position_m"].vector3(closed(-10.0, 10.0, "a coordinate", "m"));
    w.pitch_rad =
        node["pitch_deg"].number(closed(-360.0, 360.0, "a tool pitch (q2 + q3 + q4)", "deg")) *
        kRadPerDeg;
  }
  w.stop = node["stop"].boolean_or(w.stop);
  w.tolerance_m =
      // 1 um: below it no gate opens (the encoders resolve about 0.1 mrad, ~50 um at the tool).
      node["tolerance_m"].number_or(w.tolerance_m, at_least(1e-6, 1.0, "a tolerance", "m"));
  w.dwell_s = node["dwell_s"].number_or(w.dwell_s, closed(0.0, 3600.0, "a dwell time", "s"));
  return w;
}

void read_trajectory(const Node& node, const RobotDescription& robot, Scenario* s) {
  node.require("an object with start_q_deg and waypoints");
  node.expect_object("an object with start_q_deg and waypoints");
  s->trajectory.start_q_rad = joint_angles(node["start_q_deg"], robot);
  const Node waypoints = node["waypoints"];
  waypoints.require("an array of at least one waypoint");
  const std::vector<Node> elements = waypoints.elements("an array of at least one waypoint");
  if (elements.empty()) waypoints.fail("expected at least one waypoint, got none");
  for (const Node& w : elements) s->trajectory.waypoints.push_back(waypoint(w, robot));
}

void read_control(const Node& node, int dof, Scenario* s) {
  node.expect_object("an object with controller, contact_mode, the contact_* thresholds and gains");
  ControllerConfig& c = s->controller;
  const Node kind = node["controller"];
  const std::string names = "\"" + std::string(to_string(ControllerKind::kBasic)) + "\" or \"" +
                            to_string(ControllerKind::kExtended) + "\"";
  if (!controller_kind_from_string(kind.string_or(to_string(c.kind), names), &c.kind)) kind.fail_expected(names);
  const Node compensation = node["friction_compensation"];
  if (!friction_compensation_from_string(
          compensation.string_or(to_string(c.friction_compensation), "\"paper\" or \"breakaway\""),
          &c.friction_compensation))
    compensation.fail_expected("\"paper\" or \"breakaway\"");
  c.bumpless_start = node["bumpless_start"].boolean_or(c.bumpless_start);

  SupervisorParams& p = s->supervisor;
  p.enabled = node["contact_mode"].boolean_or(p.enabled);
  p.contact_threshold_N =
      node["contact_threshold_N"].any_number_or(p.contact_threshold_N, "a force in N");
  p.hysteresis_N = node["contact_hysteresis_N"].any_number_or(p.hysteresis_N, "a force in N");
  p.min_dwell_s = node["contact_min_dwell_s"].any_number_or(p.min_dwell_s, "a time in s");
  p.release_distance_m =
      node["contact_release_distance_m"].any_number_or(p.release_distance_m, "a distance in m");
  p.release_blend_s = node["contact_release_blend_s"].any_number_or(p.release_blend_s, "a time in s");
  p.hold_friction = node["contact_hold_friction"].boolean_or(p.hold_friction);
  const Node detector = node["detector"];
  detector.expect_object("an object with the detector's kind and settings");
  {
    const Node k = detector["kind"];
    const std::string kind_name = k.string_or(to_string(p.detector), "a detector kind");
    if (!detector_from_string(kind_name, &p.detector))
      k.fail_expected("\"cartesian\", \"joint\", \"highpass\" or \"adaptive\"");
    const Range torque = closed(0.0, 1000.0, "a torque", "Nm");
    if (p.joint_contact_threshold_Nm.size() != dof)
      p.joint_contact_threshold_Nm = SupervisorParams::default_joint_contact_Nm(dof);
    p.joint_contact_threshold_Nm =
        detector["joint_contact_threshold_Nm"].per_joint(p.joint_contact_threshold_Nm, torque, dof);
    if (p.joint_collision_threshold_Nm.size() != dof || !detector["joint_collision_threshold_Nm"].present())
      p.joint_collision_threshold_Nm = 3.0 * p.joint_contact_threshold_Nm;
    p.joint_collision_threshold_Nm = detector["joint_collision_threshold_Nm"].per_joint(
        p.joint_collision_threshold_Nm, torque, dof);
    p.joint_fallback = detector["joint_fallback"].boolean_or(p.joint_fallback);
    p.highpass_time_constant_s =
        detector["highpass_time_constant_s"].any_number_or(p.highpass_time_constant_s, "a time in s");
    p.adaptive_speed_gain_Ns_per_m = detector["adaptive_speed_gain_Ns_per_m"].any_number_or(
        p.adaptive_speed_gain_Ns_per_m, "a gain in N s/m");
    p.startup_window_s = detector["startup_window_s"].any_number_or(p.startup_window_s, "a time in s");
    p.rearm_timeout_s = detector["rearm_timeout_s"].any_number_or(p.rearm_timeout_s, "a time in s");
    p.tare_settle_s = detector["tare_settle_s"].any_number_or(p.tare_settle_s, "a time in s");
  }
  const Node reaction = node["reaction"];
  reaction.expect_object("an object with the reaction's kind and settings");
  {
    const Node k = reaction["kind"];
    const std::string kind_name = k.string_or(to_string(p.reaction), "a reaction kind");
    if (!reaction_from_string(kind_name, &p.reaction))
      k.fail_expected("\"hold\", \"stop\" or \"retreat\"");
    p.retreat_distance_m =
        reaction["retreat_distance_m"].any_number_or(p.retreat_distance_m, "a distance in m");
    p.retreat_time_s = reaction["retreat_time_s"].any_number_or(p.retreat_time_s, "a time in s");
    p.hold_give_way_m = reaction["hold_give_way_m"].any_number_or(p.hold_give_way_m, "a distance in m");
  }
  // validate() names the scenario key first: "contact_hysteresis_N: expected
  // ...", "detector.tare_settle_s: expected ...".
  const std::string why = p.validate(dof);
  if (!why.empty()) {
    const auto colon = why.find(": ");
    if (colon == std::string::npos) node.fail(why);
    const std::string key = why.substr(0, colon);
    const auto dot = key.find('.');
    if (dot == std::string::npos) node[key].fail(why.substr(colon + 2));
    node[key.substr(0, dot)][key.substr(dot + 1)].fail(why.substr(colon + 2));
  }

  const Node gains = node["gains"];
  gains.expect_object("an object of controller gains");
  ControllerGains& g = c.gains;
  g = ControllerGains::defaults(dof);
  if (c.friction_compensation == FrictionCompensation::kBreakaway)
    g.d_q_Nms_per_rad = ControllerGains::breakaway_d_q(dof);  // its default D_q; a set one wins
  const auto gain = [&](const char* key, JointVector* v, const char* unit) {
    *v = gains[key].per_joint(*v, closed(0.0, 1e6, "a gain", unit), dof);
  };
  gain("k_theta_Nm_per_rad", &g.k_theta_Nm_per_rad, "Nm/rad");
  gain("d_theta_Nms_per_rad", &g.d_theta_Nms_per_rad, "Nms/rad");
  gain("k_q_Nm_per_rad", &g.k_q_Nm_per_rad, "Nm/rad");
  gain("d_q_Nms_per_rad", &g.d_q_Nms_per_rad, "Nms/rad");
  gain("k_i_Nm_per_rad_s", &g.k_i_Nm_per_rad_s, "Nm/(rad s)");
  const auto scalar = [&](const char* key, double* x, const Range& range) {
    *x = gains[key].number_or(*x, range);
  };
  const Range filter = closed(0.0, 10.0, "a filter time constant", "s");
  // 0.01/s: a 100 s time constant, longer than any run; below it the observer is off in all but name.
  const Range rate = at_least(0.01, 1e4, "an observer gain", "1/s");
  scalar("integral_zone_m", &g.integral_zone_m, closed(0.0, 1.0, "a distance", "m"));
  scalar("integral_limit_Nm", &g.integral_limit_Nm, closed(0.0, 1000.0, "a torque", "Nm"));
  scalar("velocity_filter_s", &g.velocity_filter_s, filter);
  scalar("tau_el_filter_s", &g.tau_el_filter_s, filter);
  scalar("equilibrium_filter_s", &g.equilibrium_filter_s, filter);
  scalar("theta_d_dot_filter_s", &g.theta_d_dot_filter_s, filter);
  scalar("friction_observer_L_per_s", &g.friction_observer_L_per_s, rate);
  scalar("momentum_observer_gain_per_s", &g.momentum_observer_gain_per_s, rate);
  scalar("friction_ff_velocity_rad_per_s", &g.friction_ff_velocity_rad_per_s,
         // 1e-4 rad/s: below the velocity the filters resolve; tanh(v / tiny) is a sign flipping at noise.
         at_least(1e-4, 10.0, "a smoothing velocity", "rad/s"));
}

void read_model_errors(const Node& node, int dof, Scenario* s) {
  node.expect_object("an object of model errors");
  ModelErrors& m = s->controller.model_errors;
  m.motor_offset_deg = node["motor_offset_deg"].per_joint(
      m.motor_offset_deg, closed(-180.0, 180.0, "an offset", "deg"), dof, /*keep_single=*/true);
  // [0.1, 10]: a model 10 times off either way is well past the paper's
  // robustness study (0.5 to 2, docs/safety.md) and any identification error;
  // a scale of 1e-300 is no model of this robot (its reduction or stiffness
  // ~0: the first command is infinite).
  const Range scale = at_least(0.1, 10.0, "a scale factor", "");
  m.gravity_scale = node["gravity_scale"].number_or(m.gravity_scale, scale);
  m.stiffness_scale = node["stiffness_scale"].number_or(m.stiffness_scale, scale);
  m.transmission_scale = node["transmission_scale"].number_or(m.transmission_scale, scale);
  m.friction_scale = node["friction_scale"].number_or(m.friction_scale, scale);
}

void read_sensors(const Node& node, const RobotDescription& robot, Scenario* s) {
  node.expect_object("an object with joint_noise_std_rad, motor_offset_rad, quantize, seed");
  SensorConfig& c = s->sensors;
  c.joint_noise_std_rad = node["joint_noise_std_rad"].number_or(
      c.joint_noise_std_rad, closed(0.0, 0.1, "a standard deviation", "rad"));
  // At the motor shaft: half a joint turn is pi n_g n_t there.
  std::vector<Range> offsets;
  for (const DriveDescription& drive : robot.drives) {
    const double limit = std::numbers::pi * drive.reduction();
    offsets.push_back(
        closed(-limit, limit, "a motor shaft offset (half a joint turn: pi n_g n_t)", "rad"));
  }
  const Node offset = node["motor_offset_rad"];
  c.motor_offset_rad = offset.per_joint(JointVector::Zero(robot.dof()), offsets);
  if (!offset.present() && c.motor_offset_rad.isZero(0.0)) c.motor_offset_rad.resize(0);
  c.quantize = node["quantize"].boolean_or(c.quantize);
  c.seed = static_cast<std::uint64_t>(
      node["seed"].integer_or(static_cast<double>(c.seed), 0.0, 9007199254740992.0,
                              "a non-negative integer seed (at most 2^53)"));
}

void read_disturbances(const Node& node, const RobotDescription& robot, Scenario* s) {
  std::vector<std::string> bodies;
  for (const LinkDescription& link : robot.links) bodies.push_back(link.name);
  for (const ObstacleSpec& o : s->obstacles) bodies.push_back(o.name);
  for (const Node& d : node.elements("an array of disturbances")) {
    d.expect_object("a disturbance: an object with body, force_N, point_m, start_s, end_s");
    Disturbance out;
    const Node body = d["body"];
    out.body = body.nonempty_string("the name of a link or an obstacle");
    if (std::find(bodies.begin(), bodies.end(), out.body) == bodies.end())
      body.fail("no link or obstacle named \"" + out.body + "\"; bodies: " + join(bodies, ", "));
    out.force_N = d["force_N"].vector3(closed(-1e4, 1e4, "a force component (world frame)", "N"));
    out.point_m = d["point_m"].vector3_or(
        Eigen::Vector3d::Zero(), closed(-10.0, 10.0, "a coordinate in the body frame", "m"));
    out.start_s = d["start_s"].number_or(
        0.0, {0.0, s->duration_s, false, true, "a start time within the run", "s"});
    const Node end = d["end_s"];
    end.require("the time the force stops, after start_s");
    if (!end.value().is_number()) end.fail_expected("a time in s after start_s");
    out.end_s = end.value().get<double>();
    if (!(out.end_s > out.start_s))
      end.fail("expected an end after start_s = " + format_number(out.start_s) + " s, got " +
               describe_json(end.value()));
    s->disturbances.push_back(std::move(out));
  }
}

bool is_metric_path(const std::string& metric) {
  for (const std::string& segment : split(metric, '.')) {
    if (segment.empty()) return false;
    for (const char c : segment)
      if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'))
        return false;
  }
  return true;
}

void read_expectations(const Node& node, Scenario* s) {
  const std::string expected =
      "an object of metric paths, each {\"lt\"|\"le\"|\"gt\"|\"ge\": number}";
  node.expect_object(expected);
  if (!node.present()) return;
  for (auto it = node.value().begin(); it != node.value().end(); ++it) {
    const Node entry = node[it.key()];
    if (!is_metric_path(it.key()))
      entry.fail(
          "expected a metric path such as contact.max_true_force_N (dot-separated names of "
          "letters, digits and _), got \"" +
          it.key() + "\"");
    const std::string comparisons =
        "an object of comparisons such as {\"lt\": 40} (lt, le, gt, ge)";
    if (!it.value().is_object() || it.value().empty()) entry.fail_expected(comparisons);
    for (auto op = it.value().begin(); op != it.value().end(); ++op) {
      const Node bound = entry[op.key()];
      if (!op.value().is_number()) bound.fail_expected("a number to compare " + it.key() + " with");
      Expectation e;
      e.metric = it.key();
      e.op = op.key();
      e.value = op.value().get<double>();
      e.text = e.metric + " " + comparison_symbols().at(e.op) + " " + op.value().dump();
      s->expect.push_back(std::move(e));
    }
  }
}

Scenario convert(const Context& context, const Json& document) {
  const Node root(context, &document, "", "");
  check_keys(context, document, format(), "");
  Scenario s;
  s.file = context.file();
  s.name = root["name"].nonempty_string("a non-empty scenario name");
  s.description = root["description"].string_or("", "a description");
  const Node robot_node = root["robot"];
  s.robot = resolve_path(robot_node, robot_node.string_or(kDefaultRobotPath, "the path of a URDF"),
                         "robot description");
  RobotDescription robot;
  try {
    robot = load_robot_description(s.robot);
  } catch (const InputError& error) {
    robot_node.fail(std::string("cannot load the robot description: ") + error.what());
  }
  const int dof = robot.dof();
  // The lower bound is one control period, checked below once the period is known.
  s.duration_s = root["duration_s"].number(at_least(1e-4, 3600.0, "a duration", "s"));

  const Node physics = root["physics"];
  physics.expect_object("an object with control_period_s, substeps, gravity_m_per_s2");
  s.control_period_s = physics["control_period_s"].number_or(s.control_period_s,
                                                             closed(1e-4, 0.01, "a period", "s"));
  s.substeps =
      static_cast<int>(physics["substeps"].integer_or(s.substeps, 1, 64, "an integer in [1, 64]"));
  s.gravity_m_per_s2 = physics["gravity_m_per_s2"].vector3_or(
      s.gravity_m_per_s2, closed(-100.0, 100.0, "an acceleration", "m/s^2"));
  s.spring_stiffness_scale = physics["spring_stiffness_scale"].number_or(
      s.spring_stiffness_scale, closed(0.01, 1000.0, "a scale factor of the pulley springs", ""));
  s.solver_iterations = static_cast<int>(
      physics["solver_iterations"].integer_or(s.solver_iterations, 1, 1000, "an integer in [1, 1000]"));
  // 0: no early exit; else a stated floor far above rounding of the impulses.
  s.solver_residual_threshold_N2s2 = physics["solver_residual_threshold_N2s2"].number_or(
      s.solver_residual_threshold_N2s2, zero_or(1e-20, 1.0, "a squared impulse", "(N s)^2"));
  s.adaptive_substeps = physics["adaptive_substeps"].boolean_or(s.adaptive_substeps);
  s.free_substeps =
      static_cast<int>(physics["free_substeps"].integer_or(s.free_substeps, 1, 64, "an integer in [1, 64]"));
  s.adaptive_margin_m =
      physics["adaptive_margin_m"].number_or(s.adaptive_margin_m, closed(1e-4, 1.0, "a distance", "m"));
  // A run shorter than one period runs none and would report on nothing.
  if (s.duration_s < s.control_period_s)
    root["duration_s"].fail("expected a run of at least one control period (" + format_number(s.control_period_s) +
                            " s, physics.control_period_s), got " + format_number(s.duration_s) + " s");

  read_world(root["world"], robot, &s);
  read_trajectory(root["trajectory"], robot, &s);
  read_events(root["world"], &s);
  check_reachable(context, robot, s);
  read_control(root["control"], dof, &s);
  s.controller.period_s = s.control_period_s;
  read_model_errors(root["model_errors"], dof, &s);
  read_sensors(root["sensors"], robot, &s);
  read_disturbances(root["disturbances"], robot, &s);
  read_expectations(root["expect"], &s);
  read_safety(root["safety"], &s);
  return s;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const fs::path& file,
                        const std::vector<std::string>& overrides) {
  Context context(file);
  Json document = parse_document(context, text);
  if (!document.is_object())
    context.fail("", "expected a JSON object at the top level, got " + describe_json(document));
  for (const std::string& text_of_override : overrides)
    apply_override(&context, &document, text_of_override);
  return convert(context, document);
}

Scenario load_scenario(const fs::path& file, const std::vector<std::string>& overrides) {
  return parse_scenario(read_user_text_file(file), file, overrides);
}

}  // namespace seabed
