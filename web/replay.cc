// Replay mode (--replay DIR): the recorded run's robot (metrics.json's
// "robot"; the default robot for a metrics.json written before it was
// recorded) and scene (the server's scenario of the name metrics.json
// records), and the hello that describes them.

#include <cstdio>

#include "app/scenario_loader.h"
#include "description/input_error.h"
#include "description/resources.h"

// Last (it brings httplib).
#include "web/server_impl.h"

namespace seabed::web {

void Server::Impl::load_replay_robot() {
  const fs::path metrics_file = options.replay_dir / "metrics.json";
  if (replay_metrics.contains("robot")) {
    const Json& recorded = replay_metrics["robot"];
    if (!recorded.is_string() || recorded.get<std::string>().empty())
      throw InputError(metrics_file.string(), "/robot", "expected the path of the run's URDF, got " + echo_value(recorded));
    const fs::path urdf = recorded.get<std::string>();
    replay_robot_file = urdf.is_absolute() ? urdf : root / urdf;
  } else {
    replay_robot_file = root / kDefaultRobotPath;
    replay_robot_missing = std::string("metrics.json records no robot (written by a seabed before it did): showing the "
                                       "default robot, ") + kDefaultRobotPath;
    std::fprintf(stderr, "seabed serve: %s: %s\n", metrics_file.string().c_str(), replay_robot_missing.c_str());
  }
  try {
    replay_robot = load_robot_description(replay_robot_file);
  } catch (const InputError& e) {
    throw InputError(metrics_file.string(), "/robot", std::string("cannot draw the recorded robot: ") + e.what());
  }
}

void Server::Impl::load_replay_scene() {
  const std::string name = replay_metrics.value("scenario", "");
  std::string found;
  for (const Json& s : scenarios) {
    if (s["name"] != name) continue;
    if (!found.empty()) return;  // ambiguous: draw no scene rather than a wrong one
    found = s["file"].get<std::string>();
  }
  if (found.empty()) return;
  const Scenario s = load_scenario(root / found);
  const std::unique_ptr<Session> session = make_live_session(s);
  replay_scene = describe_scene(*session, {}, 0);
  replay_scene_file = fs::path(found).filename().string();
}

Json Server::Impl::replay_hello(Json h) const {
  h["robot_url"] = robot_url(replay_robot_file);
  Json joints = Json::array(), links = Json::array();
  for (const auto& j : replay_robot.joints) joints.push_back(j.name);
  for (const auto& l : replay_robot.links) links.push_back(l.name);
  h["joints"] = joints;
  h["links"] = links;
  h["scenario"] = {{"name", replay_metrics.value("scenario", "")},
                   {"file", fs::path(options.replay_dir).lexically_normal().filename().string()},
                   {"duration_s", replay_metrics.value("sim_time_s", 0.0)},
                   {"controller", replay_metrics.value("controller", "")}};
  h["objects"] = replay_scene ? objects_for_clients(*replay_scene) : Json::array();
  h["path"] = replay_scene ? replay_scene->path : Json{{"points", Json::array()}, {"stop_points", Json::array()}};
  h["params"] = Json::object();
  h["paused"] = true;
  h["time_scale"] = 1.0;
  h["stream_hz"] = stream_hz.load();
  h["compare"] = nullptr;
  h["replay"] = {{"timeseries_url", "/api/replay/timeseries.csv"},
                 {"metrics_url", "/api/replay/metrics.json"},
                 {"scene_file", replay_scene ? Json(replay_scene_file) : Json(nullptr)}};
  if (replay_scene) {
    const SupervisorParams& c = replay_scene->scenario.supervisor;
    h["replay"]["threshold_N"] = c.contact_threshold_N;
    h["replay"]["release_N"] = c.contact_threshold_N - c.hysteresis_N;
  } else {
    h["replay"]["scene_missing"] = "metrics.json names the scenario \"" + replay_metrics.value("scenario", "") +
                                   "\", which is not among the server's scenarios: no objects, path or contact levels";
  }
  if (!replay_robot_missing.empty()) h["replay"]["robot_missing"] = replay_robot_missing;
  return h;
}

std::string Server::Impl::replay_refusal() const {
  return "the server is replaying the recorded run " + fs::path(options.replay_dir).lexically_normal().filename().string() +
         ": sets and commands are refused (start seabed serve without --replay for a live run)";
}

}  // namespace seabed::web
