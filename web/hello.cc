// What a client is told about the run: the hello message and /api/info.

#include <system_error>

#include "description/resources.h"
#include "web/controller_name.h"

// Last (it brings httplib).
#include "web/server_impl.h"

namespace seabed::web {

std::string Server::Impl::robot_url(const fs::path& robot) const {
  std::error_code ec;
  const fs::path robots = fs::weakly_canonical(root / "assets" / "robots", ec);
  const fs::path r = fs::weakly_canonical(robot, ec);
  const fs::path rel = r.lexically_relative(robots);
  if (rel.empty() || *rel.begin() == "..") return "";
  return "/robots/" + rel.generic_string();
}

std::string Server::Impl::display_file(const fs::path& f) const {
  std::error_code ec;
  const fs::path rel = fs::weakly_canonical(f, ec).lexically_relative(fs::weakly_canonical(root, ec));
  if (!rel.empty() && *rel.begin() != "..") return rel.generic_string();
  return f.filename().string();  // outside the project: no folders to a client
}

Json Server::Impl::scenario_summary(const Scenario& s, const fs::path& f) const {
  return {{"name", s.name},
          {"file", display_file(f)},
          {"duration_s", s.duration_s},
          {"controller", seabed::to_string(s.controller.kind)}};
}

Json Server::Impl::params_now() const {
  std::lock_guard lock(config_mutex);
  if (replay) return Json::object();
  return params_document(scenario, server_params);
}

Json Server::Impl::hello(ClientId client) const {
  Json h = {{"type", "hello"}, {"protocol", 1}, {"client_id", client}, {"mode", replay ? "replay" : "live"}};
  if (replay) return replay_hello(std::move(h));
  const std::shared_ptr<const SceneInfo> scene = runner->scene();
  h["robot_url"] = robot_url(scene->scenario.robot);
  h["joints"] = scene->joints;
  h["links"] = scene->links;
  {
    std::lock_guard lock(config_mutex);
    h["scenario"] = scenario_summary(scene->scenario, file);
  }
  h["objects"] = objects_for_clients(*scene);
  h["path"] = scene->path;
  h["params"] = params_now();
  h["paused"] = runner->paused();
  h["time_scale"] = runner->time_scale();
  h["stream_hz"] = stream_hz.load();
  if (runner->compare_on())
    h["compare"] = seabed::to_string(other_controller(scene->scenario.controller.kind));
  else
    h["compare"] = nullptr;
  return h;
}

Json Server::Impl::objects_for_clients(const SceneInfo& scene) const {
  Json objects = scene.objects;
  for (Json& o : objects) {
    if (!o.contains("mesh_file")) continue;
    // Only meshes under assets/robots can be fetched (/robots/...).
    const std::string url = robot_url(o["mesh_file"].get<std::string>());
    o["mesh_url"] = url.empty() ? Json(nullptr) : Json(url);
    o.erase("mesh_file");
  }
  return objects;
}

Json Server::Impl::info(const std::string& host) const {
  Json i = {{"name", "seabed"},
            {"version", seabed_version()},
            {"mode", replay ? "replay" : "live"},
            {"websocket_url", "ws://" + host + ":" + std::to_string(ws_port) + "/"},
            {"websocket_port", ws_port},
            {"stream_hz", stream_hz.load()}};
  const Json h = hello(0);
  for (const char* key : {"robot_url", "joints", "links", "scenario"}) i[key] = h[key];
  i["control_period_s"] = replay ? 0.0 : runner->scene()->scenario.control_period_s;
  return i;
}

}  // namespace seabed::web
