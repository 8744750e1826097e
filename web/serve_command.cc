#include "web/serve_command.h"

#include <chrono>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "app/interrupt.h"
#include "app/log.h"
#include "app/scenario.h"
#include "description/input_error.h"

namespace seabed::web {
namespace {

constexpr const char* kServeLog = "seabed serve";

}  // namespace

ServeCommand::ServeCommand(CLI::App& app) {
  CLI::App* c = app.add_subcommand(
      "serve", "Run a scenario live at real time with the browser viewer and the HTTP/WebSocket API "
               "(docs/serve.md, docs/protocol.md). Stops on SIGINT/SIGTERM (exit 0); exit 2: bad input");
  command_ = c;
  c->add_option("scenario", scenario_,
                "Scenario file [default: assets/scenarios/table_contact.json under the project root]");
  c->add_option("--port", options_.port, "HTTP port; 0: any free port (printed)")->capture_default_str();
  c->add_option("--ws-port", options_.ws_port, "WebSocket port [default: --port + 1; any free one with --port 0]");
  c->add_option("--bind", options_.bind_address,
                "Address to listen on; anything but loopback needs --token")->capture_default_str();
  c->add_option("--token", options_.token,
                "Every request must carry it (Authorization: Bearer T, ?token=T or the cookie set from it)");
  c->add_option("--root", root_, "Project root with web/viewer, web/node_modules and assets [default: the source tree]");
  c->add_option("--stream-hz", options_.stream_hz, "State frames per second to each client (1 to 240)")
      ->capture_default_str();
  c->add_option("--time-scale", options_.time_scale, "Simulated seconds per wall second (0.1 to 10)")
      ->capture_default_str();
  c->add_flag("--loop", options_.loop, "Restart the scenario at its end (else it goes on holding the last reference)");
  c->add_flag("--paused", options_.start_paused, "Start paused (resume from the viewer or the API)");
  c->add_flag_callback("--no-restart-on-connect", [this] { options_.restart_on_connect = false; },
                       "Keep the run going when the first browser connects (else it starts again from t = 0)");
  c->add_option("--replay", replay_, "Serve a folder written by seabed run --out instead of a live run");
  c->add_option("--controller", options_.controller, "Shorthand for --set control.controller=...")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(kControllerKindNames), std::end(kControllerKindNames))));
  c->add_option("--set", options_.overrides, "Override a scenario value: path=value (repeatable)")
      ->take_all()
      ->expected(1);
  c->add_option("--max-clients", options_.max_clients, "WebSocket connections at most")->capture_default_str();
  c->add_option("--allow-origin", options_.allowed_origins,
                "Another origin (scheme://host[:port]) whose pages may drive the server, e.g. behind a "
                "proxy (repeatable); by default only the viewer's own")
      ->take_all()
      ->expected(1);
}

int ServeCommand::run() {
  options_.root = root_;
  options_.replay_dir = replay_;
  if (!replay_.empty() && !scenario_.empty())
    throw InputError("", "--replay", "serves a recorded run: give no SCENARIO with it");
  std::error_code error;  // a symlink loop or a name too long: said, not thrown
  if (!root_.empty() && !std::filesystem::is_directory(root_, error))
    throw InputError(root_, "--root",
                     "expected the project folder (with web/ and assets/)" + (error ? ": " + error.message() : ""));
  options_.scenario = scenario_;
  InterruptGuard guard;
  Server server(options_);
  try {
    server.start();
  } catch (const std::runtime_error& e) {
    log_error(kServeLog, e.what());
    return 2;
  }
  // On stdout: scripts and tests read the addresses from this line.
  log_info(kServeLog, server.http_url() + " (WebSocket " + server.ws_url() + ")");
  while (InterruptGuard::signal_received() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  server.stop();
  log_info(kServeLog, "stopped by signal " + std::to_string(InterruptGuard::signal_received()));
  return 0;
}

}  // namespace seabed::web
