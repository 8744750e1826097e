// The live session of `seabed serve` and the description of its scene
// (web/sim_runner.h make_live_session, describe_scene), built off the
// simulation thread by the control worker.

#include <cmath>

#include "app/safety_recorder.h"
#include "web/sim_runner.h"

namespace seabed::web {
namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

std::unique_ptr<Session> make_live_session(const Scenario& scenario) {
  auto session = std::make_unique<Session>(scenario);
  session->set_open_ended(true);
  return session;
}

std::shared_ptr<SceneInfo> describe_scene(Session& session, std::vector<std::string> overrides,
                                          long generation) {
  auto scene = std::make_shared<SceneInfo>();
  scene->scenario = session.scenario();
  scene->overrides = std::move(overrides);
  scene->generation = generation;
  const RobotDescription robot = load_robot_description(scene->scenario.robot);
  scene->dof = robot.dof();
  for (const JointDescription& j : robot.joints) scene->joints.push_back(j.name);
  for (const LinkDescription& l : robot.links) scene->links.push_back(l.name);
  const World& world = session.plant().world();
  for (const PhantomSpec& ph : scene->scenario.phantoms) {
    PhantomInfo info;
    info.name = ph.name;
    info.region = ph.region.name;
    info.kind = ph.clamped ? "quasi_static" : "transient";
    info.body = world.find_body(ph.name);
    info.limit_N = ph.clamped ? ph.region.quasi_static_force_N : ph.region.transient_force_N();
    info.quasi_static_limit_N = ph.region.quasi_static_force_N;
    info.transient_limit_N = ph.region.transient_force_N();
    scene->phantoms.push_back(info);
  }
  for (const BodyInfo& b : world.bodies()) {
    scene->body_names.push_back(b.name);
    scene->body_is_link.push_back(b.kind == BodyInfo::Kind::kLink);
  }
  scene->objects = nlohmann::json::array();
  const std::vector<Eigen::Isometry3d>& poses = session.plant().truth().body_poses;
  for (const ObstacleSpec& o : scene->scenario.obstacles) {
    const BodyId id = world.find_body(o.name);
    scene->obstacle_ids.push_back(id);
    nlohmann::json j;
    j["name"] = o.name;
    switch (o.shape) {
      case ObstacleSpec::Shape::kBox:
        j["shape"] = "box";
        j["size"] = vec(o.box_size_m);
        break;
      case ObstacleSpec::Shape::kSphere:
        j["shape"] = "sphere";
        j["radius"] = o.radius_m;
        break;
      case ObstacleSpec::Shape::kCylinder:
        j["shape"] = "cylinder";
        j["radius"] = o.radius_m;
        j["length"] = o.length_m;
        break;
      case ObstacleSpec::Shape::kMesh:
        j["shape"] = "mesh";
        j["mesh_file"] = o.mesh_path.string();
        j["mesh_scale"] = vec(o.mesh_scale);
        break;
    }
    j["dynamic"] = o.mass_kg > 0.0;
    const Eigen::Isometry3d pose = id >= 0 && id < static_cast<int>(poses.size()) ? poses[id] : o.pose;
    const Eigen::Quaterniond q(pose.rotation());
    j["p"] = vec(pose.translation());
    j["q"] = {q.x(), q.y(), q.z(), q.w()};
    scene->objects.push_back(j);
  }
  // The planned tool path: the trajectory played in the controller's model,
  // every stop gate opened at once (the tool is taken to be on the reference).
  Trajectory planned(scene->scenario.trajectory, session.controller().model(), robot);
  nlohmann::json points = nlohmann::json::array();
  Eigen::Vector3d tool = session.controller().model().tool_pose(scene->scenario.trajectory.start_q_rad).translation();
  const double end_s = planned.planned_duration_s();
  for (double t = 0.0; t <= end_s + 1e-9; t += 0.02) {
    const Reference& r = planned.update(t, tool);
    tool = session.controller().model().tool_pose(r.q_d_rad).translation();
    points.push_back(vec(tool));
  }
  nlohmann::json stops = nlohmann::json::array();
  for (const Waypoint& w : scene->scenario.trajectory.waypoints) {
    if (!w.stop) continue;
    const Eigen::Vector3d p = w.kind == Waypoint::Kind::kCartesian
                                  ? w.position_m
                                  : Eigen::Vector3d(session.controller().model().tool_pose(w.q_rad).translation());
    stops.push_back({{"name", w.name}, {"position", vec(p)}, {"tolerance_m", w.tolerance_m}});
  }
  scene->path = {{"points", points}, {"stop_points", stops}};
  return scene;
}

}  // namespace seabed::web
