#include "web/server.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <future>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <sys/resource.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "app/scenario_loader.h"
#include "description/input_error.h"
#include "description/resources.h"
#include "description/json_input.h"
#include "web/browser_text.h"
#include "web/messages.h"
#include "web/origin_policy.h"
#include "web/params.h"
#include "web/sim_runner.h"
#include "web/static_files.h"
#include "web/ws_endpoint.h"

// Last: <resolv.h>, which httplib brings, defines a macro _res that breaks Eigen.
#include "web/http_guard.h"


namespace seabed::web {
namespace fs = std::filesystem;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::size_t kMaxBodyBytes = 64 * 1024;
constexpr const char* kCommandNames =
    "pause, resume, step, reset, load_scenario, push, push_end, record_start, record_stop, compare";

// The result of a set or command once applied: {"ok": true, ...} or
// {"ok": false, "message": why}.
using Reply = std::function<void(const Json&)>;

Json refused(const std::string& message) { return {{"ok", false}, {"message", message}}; }

// A client's value as an error text repeats it: at most 80 bytes (cut
// between UTF-8 characters) and "...".
std::string describe(const Json& value) { return clip_echo(value.dump(-1, ' ', false, Json::error_handler_t::replace)); }

// Every text a client gets: invalid UTF-8 (a URL's %FF, decoded) becomes
// U+FFFD instead of an exception.
std::string to_text(const Json& message) { return message.dump(-1, ' ', false, Json::error_handler_t::replace); }

HttpGuardConfig guard_config(const ServeOptions& o) {
  HttpGuardConfig c;
  c.header_timeout = std::chrono::milliseconds(o.http_header_timeout_ms);
  c.body_timeout = std::chrono::milliseconds(2 * o.http_header_timeout_ms);
  c.max_body_bytes = kMaxBodyBytes;
  return c;
}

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

// Size of the per-address HTTP rate table from which idle entries are dropped.
constexpr std::size_t kRateTablePruneAt = 256;

// A token bucket: `rate` messages per second, bursts up to `rate`. The
// times come from ServeOptions::rate_clock.
struct RateBucket {
  double tokens = 0.0;
  Clock::time_point last{};
  // A fresh bucket is full.
  void fill(double rate, Clock::time_point now) {
    tokens = rate;
    last = now;
  }
  bool take(double rate, Clock::time_point now) {
    const double elapsed_s = std::max(0.0, std::chrono::duration<double>(now - last).count());
    tokens = std::min(rate, tokens + rate * elapsed_s);
    last = now;
    if (tokens < 1.0) return false;
    tokens -= 1.0;
    return true;
  }
};

std::string cookie_token(const std::string& header) {
  const std::string key = "seabed_token=";
  std::size_t at = 0;
  while ((at = header.find(key, at)) != std::string::npos) {
    if (at == 0 || header[at - 1] == ' ' || header[at - 1] == ';') {
      const std::size_t start = at + key.size();
      const std::size_t end = header.find(';', start);
      return header.substr(start, end == std::string::npos ? std::string::npos : end - start);
    }
    at += key.size();
  }
  return "";
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

bool is_loopback_address(const std::string& address) {
  return address == "localhost" || address == "::1" || address.rfind("127.", 0) == 0;
}

void check_serve_options(const ServeOptions& o) {
  if (o.port < 0 || o.port > 65535) throw InputError("", "--port", "expected a port from 0 to 65535");
  if (o.ws_port < -1 || o.ws_port > 65535)
    throw InputError("", "--ws-port", "expected a port from 0 to 65535");
  if (o.ws_port == -1 && o.port == 65535)
    throw InputError("", "--ws-port", "--port 65535 leaves no next port for the WebSocket: give --ws-port");
  if (o.ws_port > 0 && o.ws_port == o.port)
    throw InputError("", "--ws-port", "the WebSocket needs a port of its own, not --port's");
  if (!is_loopback_address(o.bind_address) && o.token.empty())
    throw InputError("", "--bind",
                     o.bind_address + " is not a loopback address: serving on it needs --token T "
                                      "(every request must then carry the token)");
  if (!(o.stream_hz >= kMinStreamHz && o.stream_hz <= kMaxStreamHz))
    throw InputError("", "--stream-hz", "expected a rate from 1 to 240 Hz");
  if (!(o.time_scale >= kMinTimeScale && o.time_scale <= kMaxTimeScale))
    throw InputError("", "--time-scale", "expected a factor from 0.1 to 10");
  if (o.max_clients < 1 || o.max_clients > 10000)
    throw InputError("", "--max-clients", "expected a number from 1 to 10000");
  if (!o.controller.empty() && o.controller != "basic" && o.controller != "extended")
    throw InputError("", "--controller", "expected basic or extended");
  for (const std::string& origin : o.allowed_origins)
    if (OriginPolicy::normalise_origin(origin).empty())
      throw InputError("", "--allow-origin",
                       "expected an origin scheme://host[:port] (http or https, no path), e.g. "
                       "http://lab.example:8080, got \"" + origin.substr(0, 100) + "\"");
  if (!o.replay_dir.empty()) {
    for (const char* name : {"timeseries.csv", "metrics.json"})
      if (!fs::is_regular_file(o.replay_dir / name))
        throw InputError(o.replay_dir.string(), "--replay",
                         std::string("expected a folder written by seabed run --out, with ") + name);
  }
}

struct Server::Impl {
  ServeOptions options;
  OriginPolicy origin_policy{options.bind_address, options.allowed_origins};
  fs::path root;
  StaticFiles files;
  bool replay = false;
  Json replay_metrics;
  // Replay: the scene of the scenario metrics.json names, when it is one of
  // the server's scenarios (its file as it is now; the run's --set overrides
  // are not recorded), for the objects, the path and the contact levels.
  std::shared_ptr<const SceneInfo> replay_scene;
  std::string replay_scene_file;
  Json scenarios = Json::array();
  std::set<std::string> scenario_files;

  // The current scenario (validated), what it was loaded from, and the
  // server's own parameters; the control worker writes them.
  mutable std::mutex config_mutex;
  fs::path file;
  std::vector<std::string> overrides;
  Scenario scenario;
  ServerParams server_params;
  bool compare = false;                  // the compare world is on (or will be, once applied)
  std::atomic<double> stream_hz{60.0};
  long generation = 0;

  std::unique_ptr<SimRunner> runner;
  std::unique_ptr<WsEndpoint> ws;
  GuardedHttpServer http{guard_config(options)};
  std::thread http_thread, stream_thread, worker_thread;
  int http_port = 0, ws_port = 0;
  bool started = false;

  // Control worker: validates and queues, in arrival order.
  std::mutex worker_mutex;
  std::condition_variable worker_cv;
  std::deque<std::function<void()>> worker_queue;
  bool stopping = false;

  // Messages for the stream thread to send.
  struct Outgoing {
    ClientId to = 0;   // 0: every greeted client
    std::string text;  // empty with hello: build the hello for `to` (or everyone)
    bool hello = false;
  };
  std::mutex outbox_mutex;
  std::condition_variable outbox_cv;
  std::deque<Outgoing> outbox;

  struct ClientState {
    RateBucket bucket;
    bool greeted = false;
  };
  std::mutex clients_mutex;
  std::map<ClientId, ClientState> clients;

  std::mutex http_rate_mutex;
  std::map<std::string, RateBucket> http_rate;

  std::mutex state_mutex;
  std::string latest_state;

  std::atomic<std::uint64_t> frames_serialised{0}, bytes_serialised{0}, sends{0}, drops{0};

  explicit Impl(ServeOptions o)
      : options(std::move(o)),
        root(options.root.empty() ? resource_root() : options.root),
        files(root) {}

  Clock::time_point rate_now() const { return options.rate_clock ? options.rate_clock() : Clock::now(); }

  // ---- helpers on the current configuration ----

  std::string robot_url(const fs::path& robot) const {
    std::error_code ec;
    const fs::path robots = fs::weakly_canonical(root / "assets" / "robots", ec);
    const fs::path r = fs::weakly_canonical(robot, ec);
    const fs::path rel = r.lexically_relative(robots);
    if (rel.empty() || *rel.begin() == "..") return "";
    return "/robots/" + rel.generic_string();
  }

  std::string display_file(const fs::path& f) const {
    std::error_code ec;
    const fs::path rel = fs::weakly_canonical(f, ec).lexically_relative(fs::weakly_canonical(root, ec));
    if (!rel.empty() && *rel.begin() != "..") return rel.generic_string();
    return f.filename().string();  // outside the project: no folders to a client
  }

  Json scenario_summary(const Scenario& s, const fs::path& f) const {
    return {{"name", s.name},
            {"file", display_file(f)},
            {"duration_s", s.duration_s},
            {"controller", s.controller.kind == ControllerKind::kBasic ? "basic" : "extended"}};
  }

  Json params_now() const {
    std::lock_guard lock(config_mutex);
    if (replay) return Json::object();
    return params_document(scenario, server_params);
  }

  Json hello(ClientId client) const {
    Json h = {{"type", "hello"}, {"protocol", 1}, {"client_id", client}, {"mode", replay ? "replay" : "live"}};
    if (replay) {
      h["robot_url"] = "/robots/biorob_x5/biorob_x5.urdf";
      const RobotDescription robot = load_robot_description(root / "assets/robots/biorob_x5/biorob_x5.urdf");
      Json joints = Json::array(), links = Json::array();
      for (const auto& j : robot.joints) joints.push_back(j.name);
      for (const auto& l : robot.links) links.push_back(l.name);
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
      return h;
    }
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
      h["compare"] = scene->scenario.controller.kind == ControllerKind::kBasic ? "extended" : "basic";
    else
      h["compare"] = nullptr;
    return h;
  }

  Json objects_for_clients(const SceneInfo& scene) const {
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

  // The replay's scene: the one scenario of the server's list with the name
  // metrics.json records (none when no file or several files have it).
  void load_replay_scene() {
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

  Json info(const std::string& host) const {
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

  void post(Outgoing message) {
    {
      std::lock_guard lock(outbox_mutex);
      outbox.push_back(std::move(message));
    }
    outbox_cv.notify_all();
  }
  void broadcast(const Json& message) { post({0, to_text(message), false}); }

  // ---- the control worker ----

  void run_on_worker(std::function<void()> job) {
    {
      std::lock_guard lock(worker_mutex);
      worker_queue.push_back(std::move(job));
    }
    worker_cv.notify_all();
  }

  void worker_loop() {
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

  // New worlds for `s` (and the compare world with the other controller).
  LiveWorlds build_worlds(const Scenario& s, const fs::path& f, const std::vector<std::string>& o,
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

  // Sets (one or more paths) as one change: validated together, applied together.
  void set_params(const Json& changes, Reply reply) {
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

  std::string replay_refusal() const {
    return "the server is replaying the recorded run " + fs::path(options.replay_dir).lexically_normal().filename().string() +
           ": sets and commands are refused (start seabed serve without --replay for a live run)";
  }

  void command(const std::string& name, const Json& args, Reply reply) {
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

  // ---- WebSocket ----

  void on_open(ClientId id) {
    bool first = false;
    {
      std::lock_guard lock(clients_mutex);
      clients[id].bucket.fill(options.rate_limit_per_s, rate_now());
      first = clients.size() == 1;
    }
    post({id, "", true});
    // The first browser sees the run from its start (--no-restart-on-connect
    // keeps it going): a reset, as the command, off the simulation thread.
    if (first && options.restart_on_connect && !replay && runner->time_s() > 0.0)
      run_on_worker([this] { command("reset", Json::object(), [](const Json&) {}); });
  }

  void on_close(ClientId id) {
    std::lock_guard lock(clients_mutex);
    clients.erase(id);
  }

  void send_to(ClientId id, const Json& message) { post({id, to_text(message), false}); }

  void on_message(ClientId client, const std::string& text) {
    {
      std::lock_guard lock(clients_mutex);
      const auto it = clients.find(client);
      if (it == clients.end()) return;
      if (!it->second.bucket.take(options.rate_limit_per_s, rate_now())) {
        Json id = nullptr;
        try {
          const Json m = parse_json_input<Json>(text, /*comments=*/false);
          if (m.is_object() && m.contains("id")) id = m["id"];
        } catch (const JsonInputError&) {
        }
        send_to(client, error_message(id, "rate limit: at most " + std::to_string(options.rate_limit_per_s) +
                                              " messages per second per client; this one was not applied"));
        return;
      }
    }
    Json m;
    try {
      m = parse_json_input<Json>(text, /*comments=*/false);
    } catch (const JsonInputError& e) {
      send_to(client, error_message(nullptr, "malformed JSON (" + e.message() +
                                                 "): expected one JSON object with a \"type\""));
      return;
    }
    if (!m.is_object()) {
      send_to(client, error_message(nullptr, "expected a JSON object with a \"type\", got " + describe(m)));
      return;
    }
    const Json id = m.contains("id") ? m["id"] : Json(nullptr);
    if (!m.contains("type") || !m["type"].is_string()) {
      send_to(client, error_message(id, "\"type\": expected \"set\" or \"command\""));
      return;
    }
    const std::string type = m["type"].get<std::string>();
    if (type == "set") {
      if (!m.contains("path") || !m["path"].is_string()) {
        send_to(client, error_message(id, "set: \"path\": expected a parameter path, e.g. control.contact_threshold_N"));
        return;
      }
      if (!m.contains("value")) {
        send_to(client, error_message(id, "set: \"value\": missing"));
        return;
      }
      const std::string path = m["path"].get<std::string>();
      Json changes = {{path, m["value"]}};
      run_on_worker([this, client, id, path, changes] {
        set_params(changes, [this, client, id, path](const Json& r) {
          if (!r.value("ok", false)) return send_to(client, error_message(id, r.value("message", "")));
          send_to(client, {{"type", "ack"}, {"id", id}, {"path", path}, {"value", r["applied"][path]},
                           {"reset", r["reset"]}});
        });
      });
      return;
    }
    if (type == "command") {
      if (!m.contains("name") || !m["name"].is_string()) {
        send_to(client, error_message(id, std::string("command: \"name\": expected one of ") + kCommandNames));
        return;
      }
      const std::string name = m["name"].get<std::string>();
      Json args = m;
      for (const char* key : {"type", "id", "name"}) args.erase(key);
      run_on_worker([this, client, id, name, args] {
        command(name, args, [this, client, id, name](const Json& r) {
          if (!r.value("ok", false)) return send_to(client, error_message(id, r.value("message", "")));
          Json ack = r;
          ack.erase("ok");
          ack["type"] = "ack";
          ack["id"] = id;
          ack["name"] = name;
          send_to(client, ack);
        });
      });
      return;
    }
    send_to(client, error_message(id, "\"type\": unknown message type \"" + clip_echo(type) +
                                          "\": expected \"set\" or \"command\""));
  }

  // ---- stream thread ----

  void send_counted(ClientId id, const std::string& text) {
    switch (ws->send(id, text)) {
      case WsEndpoint::SendResult::kSent:
        ++sends;
        break;
      case WsEndpoint::SendResult::kDropped:
        ++drops;
        break;
      case WsEndpoint::SendResult::kGone:
        break;
    }
  }

  std::vector<ClientId> greeted_clients() {
    std::vector<ClientId> ids;
    std::lock_guard lock(clients_mutex);
    for (const auto& [id, state] : clients)
      if (state.greeted) ids.push_back(id);
    return ids;
  }

  void deliver(const Outgoing& m) {
    if (m.hello) {
      std::vector<ClientId> targets;
      if (m.to != 0) {
        targets.push_back(m.to);
      } else {
        targets = greeted_clients();
      }
      for (ClientId id : targets) {
        // A hello is refused like any frame when the client's buffer is full
        // (the bound holds for everything); that client then has stale scene data.
        if (ws->send(id, to_text(hello(id))) == WsEndpoint::SendResult::kDropped) ++drops;
        std::lock_guard lock(clients_mutex);
        const auto it = clients.find(id);
        if (it != clients.end()) it->second.greeted = true;
      }
      // A client that joins while paused gets no new frame: the newest one now.
      if (m.to != 0) {
        std::string latest;
        {
          std::lock_guard lock(state_mutex);
          latest = latest_state;
        }
        if (!latest.empty()) send_counted(m.to, latest);
      }
      return;
    }
    if (m.to != 0) {
      send_counted(m.to, m.text);
      return;
    }
    for (ClientId id : greeted_clients()) send_counted(id, m.text);
  }

  void serialise_frame() {
    const Frame* frame = runner->take_frame();
    if (!frame) return;
    const std::shared_ptr<const SceneInfo> scene = runner->scene();
    std::string text = state_message(*frame, *scene).dump();
    ++frames_serialised;
    bytes_serialised += text.size();
    for (ClientId id : greeted_clients()) send_counted(id, text);
    std::lock_guard lock(state_mutex);
    latest_state = std::move(text);
  }

  void stream_loop() {
    Clock::time_point next_tick = Clock::now();
    for (;;) {
      std::deque<Outgoing> pending;
      {
        std::unique_lock lock(outbox_mutex);
        outbox_cv.wait_until(lock, next_tick, [this] { return stopping || !outbox.empty(); });
        if (stopping) return;
        pending.swap(outbox);
      }
      for (const Outgoing& m : pending) deliver(m);
      const Clock::time_point now = Clock::now();
      if (now >= next_tick) {
        if (runner) serialise_frame();
        const auto period = std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(1.0 / stream_hz.load()));
        next_tick += period;
        if (next_tick < now) next_tick = now + period;  // fell behind: no burst
      }
    }
  }

  // Figures for monitoring and the load bench (docs/serve.md). The pacing
  // errors are those since the previous call.
  Json stats() {
    Json st = {{"clients", ws ? ws->client_count() : 0},
               {"frames_serialised", frames_serialised.load()},
               {"bytes_serialised", bytes_serialised.load()},
               {"sends", sends.load()},
               {"drops", drops.load()}};
    const std::uint64_t frames = frames_serialised.load();
    st["bytes_per_frame"] = frames > 0 ? static_cast<double>(bytes_serialised.load()) / static_cast<double>(frames) : 0.0;
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
    st["cpu_user_s"] = seconds(usage.ru_utime);
    st["cpu_system_s"] = seconds(usage.ru_stime);
    long pages = 0, resident = 0;
    std::ifstream statm("/proc/self/statm");
    statm >> pages >> resident;
    st["rss_bytes"] = resident * sysconf(_SC_PAGESIZE);
    if (runner) {
      std::vector<double> e = runner->take_pacing_errors();
      st["sim_time_s"] = runner->time_s();
      st["periods_total"] = runner->periods_total();
      Json pacing = {{"periods", e.size()}};
      if (!e.empty()) {
        std::sort(e.begin(), e.end());
        const auto at = [&](double q) { return e[std::min(e.size() - 1, static_cast<std::size_t>(q * static_cast<double>(e.size())))]; };
        pacing["p50_s"] = at(0.5);
        pacing["p99_s"] = at(0.99);
        pacing["max_s"] = e.back();
      }
      st["pacing_error"] = pacing;
    }
    return st;
  }

  // ---- HTTP ----

  static void json_response(httplib::Response& res, int status, const Json& body) {
    res.status = status;
    res.set_content(to_text(body), "application/json");
  }
  static void error_response(httplib::Response& res, int status, const std::string& message) {
    json_response(res, status, {{"error", for_clients(message)}});
  }

  // Waits for the worker and the simulation to answer.
  Json call(std::function<void(Reply)> job) {
    auto promise = std::make_shared<std::promise<Json>>();
    std::future<Json> answer = promise->get_future();
    auto once = std::make_shared<std::once_flag>();
    run_on_worker([job, promise, once] {
      job([promise, once](const Json& r) { std::call_once(*once, [&] { promise->set_value(r); }); });
    });
    if (answer.wait_for(std::chrono::seconds(10)) != std::future_status::ready)
      return refused("the simulation did not apply the request within 10 s");
    return answer.get();
  }

  static bool changes_state(const std::string& method) {
    return method != "GET" && method != "HEAD" && method != "OPTIONS";
  }
  // "application/json" of "Application/JSON; charset=utf-8".
  static std::string media_type(const std::string& header) {
    std::string type = header.substr(0, header.find(';'));
    while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.pop_back();
    const auto start = type.find_first_not_of(" \t");
    type = start == std::string::npos ? "" : type.substr(start);
    std::transform(type.begin(), type.end(), type.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return type;
  }

  bool parse_body(const httplib::Request& req, httplib::Response& res, Json* body) {
    if (req.body.empty()) {
      *body = Json::object();
      return true;
    }
    try {
      *body = parse_json_input<Json>(req.body, /*comments=*/false);
    } catch (const JsonInputError& e) {
      error_response(res, 400, "malformed JSON body (" + e.message() + "): expected a JSON object");
      return false;
    }
    if (!body->is_object()) {
      error_response(res, 400, "expected a JSON object as the body, got " + describe(*body));
      return false;
    }
    return true;
  }

  // Through a provider of known length: httplib compresses only plain bodies,
  // and its on-the-fly brotli took 2.5-3.5 s for three.js (a 9.5 s page load,
  // against 2 s uncompressed on loopback).
  void serve_file(const fs::path& f, httplib::Response& res) {
    auto content = std::make_shared<std::string>(read_text(f));
    res.status = 200;
    res.set_header("Cache-Control", "no-cache");
    res.set_content_provider(content->size(), mime_type(f),
                             [content](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                               sink.write(content->data() + offset, length);
                               return true;
                             });
  }

  void setup_http() {
    http.set_payload_max_length(kMaxBodyBytes);
    http.set_keep_alive_max_count(100);
    http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      {
        std::lock_guard lock(http_rate_mutex);
        // A bucket idle for a second is full again: the same as a fresh one.
        // Drop those once the table grows, so that many addresses over a long
        // run (with --bind) do not pile up.
        const Clock::time_point now = rate_now();
        if (http_rate.size() >= kRateTablePruneAt) {
          std::erase_if(http_rate, [now](const auto& item) {
            return now - item.second.last > std::chrono::seconds(1);
          });
        }
        const auto [entry, fresh] = http_rate.try_emplace(req.remote_addr);
        RateBucket& bucket = entry->second;
        if (fresh) bucket.fill(options.rate_limit_per_s, now);
        if (!bucket.take(options.rate_limit_per_s, now)) {
          error_response(res, 429, "rate limit: at most " + std::to_string(options.rate_limit_per_s) +
                                       " requests per second per address");
          return httplib::Server::HandlerResponse::Handled;
        }
      }
      // Same origin (web/origin_policy.h), before the token: a foreign page
      // is told it is foreign, whatever it guessed.
      const std::string host = req.get_header_value("Host");
      if (const std::string why = origin_policy.check_host(host, false); !why.empty()) {
        error_response(res, 403, "refused: " + why);
        return httplib::Server::HandlerResponse::Handled;
      }
      if (changes_state(req.method)) {
        if (const std::string why = origin_policy.check_origin(req.get_header_value("Origin"), host); !why.empty()) {
          error_response(res, 403, "refused: " + why);
          return httplib::Server::HandlerResponse::Handled;
        }
        // A form or a text/plain fetch is what a cross-site page can send
        // without asking: a request that changes state is JSON or empty.
        const std::string type = media_type(req.get_header_value("Content-Type"));
        if (type != "application/json" && !(type.empty() && req.body.empty())) {
          error_response(res, 415,
                         "expected Content-Type: application/json for " + req.method + " (got " +
                             (type.empty() ? std::string("none") : "\"" + type.substr(0, 80) + "\"") + ")");
          return httplib::Server::HandlerResponse::Handled;
        }
      }
      if (options.token.empty()) return httplib::Server::HandlerResponse::Unhandled;
      const std::string bearer = "Bearer " + options.token;
      const bool by_header = req.get_header_value("Authorization") == bearer;
      const bool by_query = req.has_param("token") && req.get_param_value("token") == options.token;
      const bool by_cookie = cookie_token(req.get_header_value("Cookie")) == options.token;
      if (!by_header && !by_query && !by_cookie) {
        error_response(res, 401,
                       "missing or wrong token: send Authorization: Bearer T or ?token=T (seabed serve --token)");
        return httplib::Server::HandlerResponse::Handled;
      }
      // The viewer's own files and modules are fetched without the query:
      // the first page carries it, the cookie carries it on.
      if (by_query && !by_cookie)
        res.set_header("Set-Cookie", "seabed_token=" + options.token + "; Path=/; HttpOnly; SameSite=Strict");
      return httplib::Server::HandlerResponse::Unhandled;
    });
    http.set_exception_handler([](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
      // A bug of ours: the client is told no more than that (the text may
      // name our files or repeat its input); the log says what it was.
      std::string what = "unknown exception";
      try {
        std::rethrow_exception(ep);
      } catch (const std::exception& e) {
        what = e.what();
      } catch (...) {
      }
      std::fprintf(stderr, "seabed serve: internal error answering %s %s: %s\n", req.method.c_str(),
                   clip_echo(req.path).c_str(), bound_echoes(what).c_str());
      error_response(res, 500, "internal error answering " + req.method + " " + clip_echo(req.path));
    });
    http.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
      if (!res.body.empty()) return;
      if (res.status == 404) error_response(res, 404, "not found: " + clip_echo(req.path));
      else if (res.status == 413) error_response(res, 413, "request body larger than 64 KiB");
      else error_response(res, res.status, "request refused");
    });

    http.Get("/healthz", [this](const httplib::Request&, httplib::Response& res) {
      json_response(res, 200, {{"status", "ok"}, {"sim_time_s", runner ? runner->time_s() : 0.0}});
    });
    http.Get("/api/info", [this](const httplib::Request& req, httplib::Response& res) {
      std::string host = req.get_header_value("Host");
      if (host.empty()) host = options.bind_address;
      if (host.front() == '[') host = host.substr(0, host.find(']') + 1);
      else host = host.substr(0, host.find(':'));
      json_response(res, 200, info(host));
    });
    http.Get("/api/params", [this](const httplib::Request&, httplib::Response& res) {
      json_response(res, 200, {{"params", params_now()}});
    });
    http.Post("/api/params", [this](const httplib::Request& req, httplib::Response& res) {
      Json body;
      if (!parse_body(req, res, &body)) return;
      Json changes = body;
      if (body.contains("path")) {
        if (!body["path"].is_string() || !body.contains("value") || body.size() != 2)
          return error_response(res, 400, "expected {\"path\": P, \"value\": V} or {P1: V1, ...}");
        changes = {{body["path"].get<std::string>(), body["value"]}};
      }
      const Json r = call([this, changes](Reply reply) { set_params(changes, reply); });
      if (!r.value("ok", false)) return error_response(res, 400, r.value("message", ""));
      json_response(res, 200, {{"applied", r["applied"]}, {"reset", r["reset"]}});
    });
    http.Post(R"(/api/commands/([A-Za-z_]+))", [this](const httplib::Request& req, httplib::Response& res) {
      Json body;
      if (!parse_body(req, res, &body)) return;
      const std::string name = req.matches[1];
      const Json r = call([this, name, body](Reply reply) { command(name, body, reply); });
      if (!r.value("ok", false)) return error_response(res, 400, r.value("message", ""));
      json_response(res, 200, r);
    });
    http.Get("/api/stats", [this](const httplib::Request&, httplib::Response& res) {
      json_response(res, 200, stats());
    });
    http.Get("/api/scenarios", [this](const httplib::Request&, httplib::Response& res) {
      json_response(res, 200, {{"scenarios", scenarios}});
    });
    http.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
      if (replay) return error_response(res, 404, "no live state: the server is replaying");
      std::lock_guard lock(state_mutex);
      if (latest_state.empty()) return error_response(res, 503, "no state yet: the simulation is starting");
      res.set_content(latest_state, "application/json");
    });
    http.Get("/api/recording.csv", [this](const httplib::Request&, httplib::Response& res) {
      if (replay) return error_response(res, 404, "no recording: the server is replaying (see /api/replay/)");
      res.set_content(runner->recording_csv(), "text/csv; charset=utf-8");
    });
    http.Get(R"(/api/replay/(timeseries\.csv|metrics\.json))",
             [this](const httplib::Request& req, httplib::Response& res) {
               if (!replay) return error_response(res, 404, "not replaying: start seabed serve --replay DIR");
               serve_file(options.replay_dir / std::string(req.matches[1]), res);
             });
    http.Get("/", [this](const httplib::Request&, httplib::Response& res) {
      const fs::path index = files.viewer_folder() / "index.html";
      std::error_code ec;
      if (fs::is_regular_file(index, ec)) return serve_file(index, res);
      res.status = 404;
      res.set_content(
          "<!doctype html><meta charset=utf-8><title>seabed serve</title>"
          "<p>The viewer is not installed here (no web/viewer/index.html under the server's --root). "
          "The API is up: <a href=/api/info>/api/info</a>.</p>",
          "text/html; charset=utf-8");
    });
    http.Get(R"(/(viewer|vendor|robots)/.*)", [this](const httplib::Request& req, httplib::Response& res) {
      const std::optional<fs::path> f = files.resolve(req.path);
      if (!f) return error_response(res, 404, "not found: " + clip_echo(req.path));
      serve_file(*f, res);
    });
  }

  void load_scenario_list() {
    std::error_code ec;
    std::vector<fs::path> found;
    for (const fs::directory_entry& e : fs::directory_iterator(root / "assets" / "scenarios", ec))
      if (e.path().extension() == ".json" && e.path().filename() != "scenario.schema.json") found.push_back(e.path());
    std::sort(found.begin(), found.end());
    for (const fs::path& p : found) {
      try {
        const Scenario s = load_scenario(p);
        const std::string rel = "assets/scenarios/" + p.filename().string();
        scenarios.push_back({{"name", s.name}, {"file", rel}, {"description", s.description},
                             {"duration_s", s.duration_s}});
        scenario_files.insert(rel);
      } catch (const InputError&) {
        // A broken file in the folder is not offered.
      }
    }
  }
};

Server::Server(ServeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  Impl& m = *impl_;
  check_serve_options(m.options);
  {
    // What a client's error texts must not show (browser_text.h).
    std::error_code ec;
    std::vector<std::string> folders = {fs::weakly_canonical(m.root, ec).string(), m.root.string(),
                                        fs::current_path(ec).string()};
    if (!m.options.replay_dir.empty()) {
      folders.push_back(fs::absolute(m.options.replay_dir, ec).lexically_normal().string());
      folders.push_back(fs::weakly_canonical(m.options.replay_dir, ec).string());
    }
    if (const char* home = std::getenv("HOME")) folders.push_back(home);
    set_server_folders(std::move(folders));
  }
  m.stream_hz = m.options.stream_hz;
  m.server_params.stream_hz = m.options.stream_hz;
  m.server_params.time_scale = m.options.time_scale;
  m.load_scenario_list();
  if (!m.options.replay_dir.empty()) {
    m.replay = true;
    try {
      m.replay_metrics = parse_json_input<Json>(read_text(m.options.replay_dir / "metrics.json"), false);
    } catch (const JsonInputError& e) {
      throw InputError((m.options.replay_dir / "metrics.json").string(), e.field(), "not JSON: " + e.problem());
    }
    m.load_replay_scene();
    return;
  }
  m.file = m.options.scenario.empty() ? m.root / "assets/scenarios/table_contact.json" : m.options.scenario;
  m.overrides = m.options.overrides;
  if (!m.options.controller.empty()) m.overrides.push_back("control.controller=" + m.options.controller);
  m.scenario = load_scenario(m.file, m.overrides);
  LiveWorlds worlds = m.build_worlds(m.scenario, m.file, m.overrides, false);
  SimRunnerConfig config;
  config.time_scale = m.options.time_scale;
  config.push_clock = m.options.push_clock;
  m.runner = std::make_unique<SimRunner>(config, std::move(worlds));
  m.runner->set_event_handler([&m](const std::string& name, double t) {
    m.broadcast(event_message(name, t));
    if (name == "reset" || name == "scenario_loaded") m.post({0, "", true});
    // --loop: the worker builds the restart from the current parameters, off
    // the simulation thread, as for a reset command.
    if (name == "run_over" && m.options.loop)
      m.run_on_worker([&m] { m.command("reset", Json::object(), [](const Json&) {}); });
  });
  if (m.options.start_paused) {
    SimCommand c;
    c.kind = SimCommand::Kind::kPause;
    m.runner->submit(std::move(c));
  }
}

Server::~Server() { stop(); }

void Server::start() {
  Impl& m = *impl_;
  WsEndpointConfig ws_config;
  ws_config.bind_address = m.options.bind_address == "localhost" ? "127.0.0.1" : m.options.bind_address;
  ws_config.port = static_cast<std::uint16_t>(
      m.options.ws_port >= 0 ? m.options.ws_port : (m.options.port == 0 ? 0 : m.options.port + 1));
  ws_config.token = m.options.token;
  ws_config.max_clients = static_cast<std::size_t>(m.options.max_clients);
  ws_config.check_handshake = [&m](const std::string& host, const std::string& origin) {
    std::string why = m.origin_policy.check_host(host, true);
    if (why.empty()) why = m.origin_policy.check_origin(origin, host);
    return why.empty() ? why : "refused: " + why;
  };
  WsHandlers handlers;
  handlers.on_open = [&m](ClientId id) { m.on_open(id); };
  handlers.on_close = [&m](ClientId id) { m.on_close(id); };
  handlers.on_message = [&m](ClientId id, const std::string& text) { m.on_message(id, text); };
  m.ws = std::make_unique<WsEndpoint>(ws_config, handlers);

  m.setup_http();
  const std::string host = ws_config.bind_address;
  if (m.options.port == 0) {
    m.http_port = m.http.bind_to_any_port(host);
    if (m.http_port <= 0) throw std::runtime_error("cannot bind HTTP on " + host + " to any port");
  } else {
    if (!m.http.bind_to_port(host, m.options.port))
      throw std::runtime_error("cannot bind HTTP on " + host + ":" + std::to_string(m.options.port) +
                               " (in use? try --port 0 for any free port)");
    m.http_port = m.options.port;
  }
  m.http.widen_backlog();
  m.origin_policy.set_ports(m.http_port, ws_config.port);  // a fixed port is known before
  m.ws_port = m.ws->start();
  m.origin_policy.set_ports(m.http_port, m.ws_port);
  m.started = true;
  m.http_thread = std::thread([&m] { m.http.listen_after_bind(); });
  // httplib's stop() does nothing until the listening thread is running (it
  // would then block in accept() for ever): wait for it.
  while (!m.http.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  m.worker_thread = std::thread([&m] { m.worker_loop(); });
  m.stream_thread = std::thread([&m] { m.stream_loop(); });
  if (m.runner) m.runner->start();
}

void Server::stop() {
  Impl& m = *impl_;
  if (!m.started) return;
  m.started = false;
  m.http.stop();
  if (m.http_thread.joinable()) m.http_thread.join();
  if (m.ws) m.ws->stop();
  {
    std::lock_guard a(m.worker_mutex);
    std::lock_guard b(m.outbox_mutex);
    m.stopping = true;
  }
  m.worker_cv.notify_all();
  m.outbox_cv.notify_all();
  if (m.worker_thread.joinable()) m.worker_thread.join();
  if (m.stream_thread.joinable()) m.stream_thread.join();
  if (m.runner) m.runner->stop();
}

int Server::http_port() const { return impl_->http_port; }
int Server::ws_port() const { return impl_->ws_port; }

std::string Server::http_url() const {
  return "http://" + impl_->options.bind_address + ":" + std::to_string(impl_->http_port) + "/";
}
std::string Server::ws_url() const {
  return "ws://" + impl_->options.bind_address + ":" + std::to_string(impl_->ws_port) + "/";
}

std::vector<double> Server::take_pacing_errors() {
  return impl_->runner ? impl_->runner->take_pacing_errors() : std::vector<double>{};
}

Server::StreamStats Server::stream_stats() const {
  StreamStats s;
  s.frames_serialised = impl_->frames_serialised;
  s.bytes_serialised = impl_->bytes_serialised;
  s.sends = impl_->sends;
  s.drops = impl_->drops;
  return s;
}

}  // namespace seabed::web
