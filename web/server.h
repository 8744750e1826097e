#pragma once
// `seabed serve`: one scenario live at real time, a browser viewer and the
// API of docs/protocol.md. Threads:
//   - simulation (SimRunner): owns the sessions; commands in, frames out;
//   - control worker: validates sets and commands in arrival order (the
//     scenario loader's checks, building new sessions off the simulation
//     thread) and queues them for the simulation;
//   - stream: at stream_hz serialises the newest frame once and sends it to
//     every client, then the queued acks, errors, events and hellos; a client
//     whose buffer is full misses frames (counted), it never holds up others;
//   - HTTP (cpp-httplib's pool) and WebSocket I/O (websocketpp, one thread).
// In replay mode (--replay DIR) there is no simulation: DIR's files are
// served and every set and command is refused.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace seabed::web {

struct ServeOptions {
  std::filesystem::path scenario;        // empty: assets/scenarios/table_contact.json
  std::string controller;                // "basic" | "extended" | "" (the file's)
  std::vector<std::string> overrides;    // --set path=value
  std::string bind_address = "127.0.0.1";
  int port = 8080;                       // 0: any free port
  int ws_port = -1;                      // -1: port + 1 (any free port when port is 0)
  std::string token;                     // required when bind_address is not loopback
  std::filesystem::path root;            // empty: SEABED_SOURCE_ROOT
  double stream_hz = 60.0;
  double time_scale = 1.0;
  bool loop = false;
  std::filesystem::path replay_dir;      // non-empty: replay mode
  int max_clients = 64;
  int rate_limit_per_s = 200;            // per WebSocket client and per HTTP address
  // An HTTP request's line and headers must all arrive within this many
  // milliseconds of its first byte (else 408 and the connection is closed).
  int http_header_timeout_ms = 5000;
  // The rate limiter's clock (called from the I/O threads at once, so it must
  // be thread-safe); empty: std::chrono::steady_clock::now. Tests pass their
  // own to count refills exactly instead of racing the wall clock.
  std::function<std::chrono::steady_clock::time_point()> rate_clock;
  // The same for a push's 0.5 s without repetition (docs/protocol.md).
  std::function<std::chrono::steady_clock::time_point()> push_clock;
  bool start_paused = false;
  bool restart_on_connect = true;        // the first browser to connect restarts the run
  // --allow-origin: more origins whose pages may drive the server (web/origin_policy.h).
  std::vector<std::string> allowed_origins;
};

// Checks the options that do not need the scenario (ranges, --bind without
// --token, --replay folder). Throws InputError naming the option.
void check_serve_options(const ServeOptions& options);

// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_address(const std::string& address);

class SimRunner;

class Server {
 public:
  // Loads the scenario (or the replay folder); throws InputError.
  explicit Server(ServeOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds HTTP and WebSocket and starts every thread. Throws
  // std::runtime_error when an address cannot be bound.
  void start();
  // Stops and joins everything; idempotent.
  void stop();

  int http_port() const;
  int ws_port() const;
  // "http://127.0.0.1:PORT/" and "ws://127.0.0.1:PORT/".
  std::string http_url() const;
  std::string ws_url() const;

  // For the load bench: pacing errors of the simulation thread [s] since
  // the last call, and the stream figures.
  std::vector<double> take_pacing_errors();
  struct StreamStats {
    std::uint64_t frames_serialised = 0;
    std::uint64_t bytes_serialised = 0;
    std::uint64_t sends = 0;
    std::uint64_t drops = 0;
  };
  StreamStats stream_stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seabed::web
