// The control worker: sets and commands in arrival order, validated with the
// scenario loader, built into SimCommands for the simulation thread.

#include <cmath>
#include <cstdio>
#include <sstream>

#include "app/scenario_loader.h"
#include "description/input_error.h"

// Last (it brings httplib).
#include "web/server_impl.h"

namespace seabed::web {

namespace {

bool finite_vector3(const Json& v, Eigen::Vector3d* out) {
  if (!v.is_array() || v.size() != 3) return false;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!v[i].is_number()) return false;
    const double x = v[i].get<double>();
    if (!std::isfinite(x)) return false;
    (*out)(static_cast<int>(i)) = x;
  }
  return true;
}

}  // namespace

void Server::Impl::run_on_worker(std::function<void()> job) {
  {
    std::lock_guard lock(worker_mutex);
    worker_queue.push_back(std::move(job));
  }
  worker_cv.notify_all();
}

void Server::Impl::worker_loop() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock lock(worker_mutex);
      worker_cv.wait(lock, [this] { return stopping || !worker_queue.empty(); });
      if (stopping) return;
      job = std::move(worker_queue.front());
      worker_queue.pop_front();
    }
    try {
      job();
    } catch (const std::exception& e) {
      // A bug of ours, not bad input (that is answered inside the job):
      // keep serving, say what happened.
      std::fprintf(stderr, "seabed serve: internal error in the control worker: %s\n", bound_echoes(e.what()).c_str());
    }
  }
}

LiveWorlds Server::Impl::build_worlds(const Scenario& s, const fs::path& f, const std::vector<std::string>& o,
                                      bool with_compare) {
  LiveWorlds w;
  w.main = make_live_session(s);
  if (with_compare) {
    std::vector<std::string> other = o;
    other.push_back(std::string("control.controller=") +
                    (s.controller.kind == ControllerKind::kBasic ? "extended" : "basic"));
    w.compare = make_live_session(load_scenario(f, other));
  }
  w.scene = describe_scene(*w.main, o, ++generation);
  return w;
}

void Server::Impl::set_params(const Json& changes, Reply reply) {
  if (replay) return reply(refused(replay_refusal()));
  if (!changes.is_object() || changes.empty())
    return reply(refused("expected {\"path\": P, \"value\": V} or {P1: V1, ...}"));
  std::vector<std::string> scenario_paths;
  bool reset = false;
  double new_scale = -1.0, new_hz = -1.0;
  for (const auto& [path, value] : changes.items()) {
    if (path.empty() || path.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.") !=
                            std::string::npos)
      return reply(refused("\"" + clip_echo(path) + "\": expected a dotted parameter path, e.g. control.contact_threshold_N"));
    const ParamKind kind = param_kind(path);
    if (kind == ParamKind::kServer) {
      const bool scale = path == "server.time_scale";
      if (!scale && path != "server.stream_hz")
        return reply(refused(clip_echo(path) + ": unknown server parameter: expected server.time_scale or server.stream_hz"));
      const double lo = scale ? kMinTimeScale : kMinStreamHz, hi = scale ? kMaxTimeScale : kMaxStreamHz;
      if (!value.is_number() || !(value.get<double>() >= lo && value.get<double>() <= hi)) {
        std::ostringstream why;
        why << path << ": expected a number from " << lo << " to " << hi << ", got " << describe(value);
        return reply(refused(why.str()));
      }
      (scale ? new_scale : new_hz) = value.get<double>();
      continue;
    }
    scenario_paths.push_back(path);
    if (kind == ParamKind::kReset) reset = true;
  }
  std::unique_lock lock(config_mutex);
  std::vector<std::string> next = overrides;
  for (const std::string& path : scenario_paths) set_override(&next, path, changes[path]);
  Scenario validated = scenario;
  if (!scenario_paths.empty()) {
    try {
      validated = load_scenario(file, next);
    } catch (const InputError& e) {
      return reply(refused(e.what()));
    }
  }
  LiveWorlds worlds;
  if (reset) {
    try {
      worlds = build_worlds(validated, file, next, compare);
    } catch (const InputError& e) {
      return reply(refused(e.what()));
    }
  }
  scenario = validated;
  overrides = next;
  if (new_scale > 0) server_params.time_scale = new_scale;
  if (new_hz > 0) server_params.stream_hz = new_hz;
  const Json document = params_document(scenario, server_params);
  Json applied = Json::object();
  for (const auto& [path, value] : changes.items()) {
    const Json as_applied = lookup_param(document, path);
    applied[path] = as_applied.is_null() ? value : as_applied;
  }
  lock.unlock();

  if (new_hz > 0) stream_hz = new_hz;
  const Json done_message = {{"ok", true}, {"applied", applied}, {"reset", reset}};
  auto finish = [this, reply, done_message, applied, document](const Json& result) {
    if (!result.value("ok", false)) return reply(result);
    broadcast({{"type", "params"}, {"params", document}, {"changed", applied}});
    reply(done_message);
  };
  if (new_scale > 0) {
    SimCommand c;
    c.kind = SimCommand::Kind::kTimeScale;
    c.time_scale = new_scale;
    if (scenario_paths.empty()) c.done = finish;
    runner->submit(std::move(c));
  }
  if (reset) {
    SimCommand c;
    c.kind = SimCommand::Kind::kReplace;
    c.worlds = std::move(worlds);
    c.event = "reset";
    c.done = finish;
    runner->submit(std::move(c));
  } else if (!scenario_paths.empty()) {
    SimCommand c;
    c.kind = SimCommand::Kind::kLiveParams;
    c.supervision = validated.supervisor;
    c.gains = validated.controller.gains;
    c.done = finish;
    runner->submit(std::move(c));
  } else if (new_scale <= 0) {
    finish({{"ok", true}});  // only the stream rate, which is the server's own
  }
}

void Server::Impl::command(const std::string& name, const Json& args, Reply reply) {
  if (replay) return reply(refused(replay_refusal()));
  if (!args.is_object()) return reply(refused(name + ": expected an object of arguments"));
  using K = SimCommand::Kind;
  SimCommand c;
  c.done = reply;
  if (name == "pause") {
    c.kind = K::kPause;
  } else if (name == "resume") {
    c.kind = K::kResume;
  } else if (name == "step") {
    c.kind = K::kStep;
    if (args.contains("periods")) {
      const Json& p = args["periods"];
      if (!p.is_number_integer() || p.get<long long>() < 1 || p.get<long long>() > 10000)
        return reply(refused("step: \"periods\": expected an integer from 1 to 10000, got " + describe(p)));
      c.periods = static_cast<int>(p.get<long long>());
    }
  } else if (name == "reset" || name == "load_scenario" || name == "compare") {
    std::lock_guard lock(config_mutex);
    Scenario s = scenario;
    fs::path f = file;
    std::vector<std::string> o = overrides;
    bool compare_next = compare;
    c.event = "reset";
    if (name == "load_scenario") {
      if (!args.contains("file") || !args["file"].is_string())
        return reply(refused("load_scenario: \"file\": expected one of /api/scenarios' files, e.g. "
                             "\"assets/scenarios/pick.json\""));
      const std::string wanted = args["file"].get<std::string>();
      if (!scenario_files.contains(wanted))
        return reply(refused("load_scenario: \"file\": " + describe(args["file"]) +
                             " is not one of /api/scenarios' files"));
      f = root / wanted;
      o.clear();
      try {
        s = load_scenario(f, o);
      } catch (const InputError& e) {
        return reply(refused(e.what()));
      }
      c.event = "scenario_loaded";
    }
    if (name == "compare") {
      if (!args.contains("on") || !args["on"].is_boolean())
        return reply(refused("compare: \"on\": expected true or false, got " +
                             (args.contains("on") ? describe(args["on"]) : std::string("nothing"))));
      compare_next = args["on"].get<bool>();
    }
    try {
      c.worlds = build_worlds(s, f, o, compare_next);
    } catch (const InputError& e) {
      return reply(refused(e.what()));
    }
    scenario = s;
    file = f;
    overrides = o;
    compare = compare_next;
    c.kind = K::kReplace;
    if (name == "compare") {
      const Json other = compare_next ? Json(s.controller.kind == ControllerKind::kBasic ? "extended" : "basic")
                                 : Json(nullptr);
      c.done = [reply, other](const Json& result) {
        Json r = result;
        r["compare"] = other;
        r["reset"] = true;
        reply(r);
      };
    }
  } else if (name == "push") {
    c.kind = K::kPush;
    const std::shared_ptr<const SceneInfo> scene = runner->scene();
    if (!args.contains("body") || !args["body"].is_string())
      return reply(refused("push: \"body\": expected the name of a link or a dynamic obstacle"));
    const std::string body = args["body"].get<std::string>();
    int id = -1;
    for (std::size_t b = 0; b < scene->body_names.size(); ++b)
      if (scene->body_names[b] == body) id = static_cast<int>(b);
    bool pushable = id >= 0 && scene->body_is_link[id];
    for (std::size_t k = 0; k < scene->obstacle_ids.size(); ++k)
      if (scene->obstacle_ids[k] == id && scene->scenario.obstacles[k].mass_kg > 0.0) pushable = true;
    if (!pushable) {
      std::string names;
      for (const std::string& l : scene->links) names += (names.empty() ? "" : ", ") + l;
      for (std::size_t k = 0; k < scene->obstacle_ids.size(); ++k)
        if (scene->scenario.obstacles[k].mass_kg > 0.0) names += ", " + scene->scenario.obstacles[k].name;
      return reply(refused("push: \"body\": " + describe(args["body"]) +
                           " is not a link or a dynamic obstacle: expected one of " + names));
    }
    c.body = id;
    if (!args.contains("force") || !finite_vector3(args["force"], &c.force_N))
      return reply(refused("push: \"force\": expected [x, y, z] in N (world frame), got " +
                           (args.contains("force") ? describe(args["force"]) : std::string("nothing"))));
    if (c.force_N.norm() > 50.0 * (1.0 + 1e-9))  // 50 N itself, as [30, 40, 0] gives it, is allowed
      return reply(refused("push: \"force\": at most 50 N, got " + std::to_string(c.force_N.norm()) + " N"));
    if (args.contains("point")) {
      if (!finite_vector3(args["point"], &c.point_m) || c.point_m.norm() > 2.0)
        return reply(refused("push: \"point\": expected [x, y, z] in m in the body frame, within 2 m "
                             "of its origin, got " + describe(args["point"])));
    }
  } else if (name == "push_end") {
    c.kind = K::kPushEnd;
  } else if (name == "record_start") {
    c.kind = K::kRecordStart;
  } else if (name == "record_stop") {
    c.kind = K::kRecordStop;
  } else {
    return reply(refused("unknown command \"" + clip_echo(name) + "\": expected one of " + kCommandNames));
  }
  runner->submit(std::move(c));
}

}  // namespace seabed::web
