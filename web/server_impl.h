#pragma once
// The inside of Server (web/server.h), shared by the files that implement it,
// one job each:
//   server.cc          the options check, start-up, start and stop;
//   hello.cc           what a client is told about the run (hello, /api/info);
//   replay.cc          replay mode (--replay DIR): the recorded run's robot and scene;
//   control_worker.cc  the control worker: sets and commands, validated in
//                      arrival order, built into SimCommands;
//   ws_sessions.cc     WebSocket clients (open, close, message) on the I/O thread;
//   stream.cc          the stream thread: the outbox, frames, /api/stats;
//   http_routes.cc     HTTP: the pre-routing checks and the routes.
// Only those files include it.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/scenario.h"
#include "description/resources.h"
#include "description/robot_description.h"
#include "web/browser_text.h"
#include "web/origin_policy.h"
#include "web/params.h"
#include "web/requests.h"
#include "web/server.h"
#include "web/sim_runner.h"
#include "web/static_files.h"
#include "web/ws_endpoint.h"

// Last: <resolv.h>, which httplib brings, defines a macro _res that breaks Eigen.
#include "web/http_guard.h"

namespace seabed::web {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

inline constexpr std::size_t kMaxBodyBytes = 64 * 1024;

// The result of a set or command once applied: {"ok": true, ...} or
// {"ok": false, "message": why}.
using Reply = std::function<void(const Json&)>;

inline Json refused(const std::string& message) { return {{"ok", false}, {"message", message}}; }

// Every text a client gets: invalid UTF-8 (a URL's %FF, decoded) becomes
// U+FFFD instead of an exception.
inline std::string to_text(const Json& message) { return message.dump(-1, ' ', false, Json::error_handler_t::replace); }

inline HttpGuardConfig guard_config(const ServeOptions& o) {
  HttpGuardConfig c;
  c.header_timeout = std::chrono::milliseconds(o.http_header_timeout_ms);
  c.body_timeout = std::chrono::milliseconds(2 * o.http_header_timeout_ms);
  c.max_body_bytes = kMaxBodyBytes;
  return c;
}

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

namespace fs = std::filesystem;

// The most of one file that an answer holds in memory (serve_file): the
// viewer's files are a few MB at most, a replay's timeseries.csv of a long run
// some hundred.
inline constexpr std::size_t kMaxServedFileBytes = std::size_t{1} << 30;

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
  // Replay: the robot metrics.json records (load_replay_robot), and why it
  // is the default one when metrics.json records none (empty: it records one).
  fs::path replay_robot_file;
  RobotDescription replay_robot;
  std::string replay_robot_missing;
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

  // ---- what a client is told about the run: hello, /api/info (web/hello.cc) ----

  std::string robot_url(const fs::path& robot) const;
  std::string display_file(const fs::path& f) const;
  Json scenario_summary(const Scenario& s, const fs::path& f) const;
  Json params_now() const;
  Json hello(ClientId client) const;
  Json objects_for_clients(const SceneInfo& scene) const;
  Json info(const std::string& host) const;

  // ---- replay mode (web/replay.cc) ----

  // The replay's scene: the one scenario of the server's list with the name
  // metrics.json records (none when no file or several files have it).
  void load_replay_scene();
  // metrics.json's "robot" (relative: to the root), or the default robot
  // when it has none, said on stderr; InputError when it cannot be loaded.
  void load_replay_robot();
  // hello's replay fields, on top of `h` (type, protocol, client_id, mode).
  Json replay_hello(Json h) const;
  std::string replay_refusal() const;

  // ---- the control worker (web/control_worker.cc) ----

  void run_on_worker(std::function<void()> job);
  void worker_loop();
  // New worlds for `s` (and the compare world with the other controller).
  LiveWorlds build_worlds(const Scenario& s, const fs::path& f, const std::vector<std::string>& o,
                          bool with_compare);
  // Sets (one or more paths) as one change: validated together, applied together.
  void set_params(const Json& changes, Reply reply);
  void command(const std::string& name, const Json& args, Reply reply);

  // ---- WebSocket clients, on the I/O thread (web/ws_sessions.cc) ----

  void on_open(ClientId id);
  void on_close(ClientId id);
  void send_to(ClientId id, const Json& message);
  void on_message(ClientId client, const std::string& text);

  // ---- the stream thread and the outbox (web/stream.cc) ----

  void post(Outgoing message);
  void broadcast(const Json& message);
  void send_counted(ClientId id, const std::string& text);
  std::vector<ClientId> greeted_clients();
  void deliver(const Outgoing& m);
  void serialise_frame();
  void stream_loop();
  // Figures for monitoring and the load bench (docs/serve.md). The pacing
  // errors are those since the previous call.
  Json stats();

  // ---- HTTP (web/http_routes.cc) ----

  static void json_response(httplib::Response& res, int status, const Json& body);
  static void error_response(httplib::Response& res, int status, const std::string& message);
  // Waits for the worker and the simulation to answer.
  Json call(std::function<void(Reply)> job);
  // false: refused, with the 400 answered (parse_request_body).
  bool parse_body(const httplib::Request& req, httplib::Response& res, Json* body);
  // Through a provider of known length: httplib compresses only plain bodies,
  // and its on-the-fly brotli took 2.5-3.5 s for three.js (a 9.5 s page load,
  // against 2 s uncompressed on loopback).
  // A file that cannot be read (gone since it was resolved, not readable,
  // larger than kMaxServedFileBytes) is a 404 with the reason alone: the
  // log names the file, the answer no path.
  void serve_file(const fs::path& f, httplib::Response& res);
  void setup_http();

  // ---- start-up (web/server.cc) ----

  void load_scenario_list();
};

}  // namespace seabed::web
