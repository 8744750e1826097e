#include "web/server.h"

#include <algorithm>
#include <cstdlib>

#include "app/scenario_loader.h"
#include "description/input_error.h"
#include "description/json_input.h"
#include "description/resources.h"
#include "description/user_file.h"
#include "web/controller_name.h"
#include "web/messages.h"

// Last (it brings httplib).
#include "web/server_impl.h"

namespace seabed::web {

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
  ControllerKind chosen;
  if (!o.controller.empty() && !controller_kind_from_string(o.controller, &chosen))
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

void Server::Impl::load_scenario_list() {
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
      m.replay_metrics = parse_json_input<Json>(read_user_text_file(m.options.replay_dir / "metrics.json"), false);
    } catch (const JsonInputError& e) {
      throw InputError((m.options.replay_dir / "metrics.json").string(), e.field(), "not JSON: " + e.problem());
    }
    m.load_replay_robot();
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
  if (m.options.start_paused) m.runner->submit({SimCommand::Pause{}, nullptr});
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
