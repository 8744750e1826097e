// Load figures of `seabed serve` (docs/serve.md), not a test: starts the
// built server as its own process (so its CPU and memory are its own), hangs
// N reading WebSocket clients and one that stops reading on it, sends a `set`
// every 50 ms from a probe client and times its ack, and every sample
// interval reads /api/stats (pacing error of the simulation thread, CPU, RSS,
// frames, drops). Prints a markdown table.
//
//   serve_load_bench [--clients 32] [--seconds 120] [--stream-hz 60] [--interval 10] [--no-loop]

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <fcntl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "web/ws_client.h"

// Last: <resolv.h>, which httplib brings, defines a macro _res that breaks Eigen.
#include <httplib.h>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  int clients = 32, seconds = 120, interval = 10;
  double stream_hz = 60.0;
  bool loop = true;
  for (int i = 1; i < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--no-loop") {
      loop = false;
      --i;
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "serve_load_bench: %s needs a value\n", key.c_str());
      return 2;
    }
    if (key == "--clients") clients = std::stoi(argv[i + 1]);
    else if (key == "--seconds") seconds = std::stoi(argv[i + 1]);
    else if (key == "--stream-hz") stream_hz = std::stod(argv[i + 1]);
    else if (key == "--interval") interval = std::stoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "serve_load_bench: unknown option %s\n", key.c_str());
      return 2;
    }
  }
  const fs::path out = fs::temp_directory_path() / ("serve_load_bench." + std::to_string(::getpid()));
  const fs::path binary = fs::path(SEABED_BINARY_ROOT) / "app/seabed";
  const std::string hz = std::to_string(stream_hz);
  const std::string max_clients = std::to_string(clients + 8);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, STDOUT_FILENO);
    // --loop: table_contact is 7.5 s; the bench runs minutes. (--no-loop: it
    // goes on holding the last reference.)
    std::vector<std::string> args = {binary.string(), "serve", "--port", "0", "--stream-hz", hz,
                                     "--max-clients", max_clients};
    if (loop) args.push_back("--loop");
    std::vector<char*> argv_c;
    for (std::string& a : args) argv_c.push_back(a.data());
    argv_c.push_back(nullptr);
    ::execv(argv_c[0], argv_c.data());
    ::_exit(127);
  }
  const std::regex line(R"(http://127\.0\.0\.1:(\d+)/ \(WebSocket ws://127\.0\.0\.1:(\d+)/\))");
  std::smatch match;
  std::string text;
  for (int k = 0; k < 600 && !std::regex_search(text, match, line); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    text = read_all(out);
  }
  if (match.empty()) {
    std::fprintf(stderr, "serve_load_bench: the server did not start: %s\n", text.c_str());
    ::kill(pid, SIGTERM);
    return 1;
  }
  const int http_port = std::stoi(match[1]);
  const std::string ws_url = "ws://127.0.0.1:" + match[2].str() + "/";
  httplib::Client http("127.0.0.1", http_port);

  std::vector<std::unique_ptr<seabed::web::WsClient>> readers;
  for (int k = 0; k < clients; ++k) {
    auto c = std::make_unique<seabed::web::WsClient>();
    c->discard_messages(true);
    if (!c->connect(ws_url, 10000)) {
      std::fprintf(stderr, "serve_load_bench: client %d: %s\n", k, c->error().c_str());
      ::kill(pid, SIGTERM);
      return 1;
    }
    readers.push_back(std::move(c));
  }
  seabed::web::WsClient slow;
  slow.connect(ws_url, 10000);
  slow.pause_reading();

  // The probe: a set every 50 ms, the time to its ack.
  std::vector<double> ack_latency_s;
  std::atomic<bool> probing{true};
  std::thread probe([&] {
    seabed::web::WsClient c;
    if (!c.connect(ws_url, 10000)) return;
    int id = 0;
    while (probing) {
      const Json set = {{"type", "set"}, {"id", ++id}, {"path", "control.contact_threshold_N"},
                        {"value", id % 2 ? 4.5 : 4.0}};
      const auto sent = Clock::now();
      c.send(set.dump());
      std::string m;
      while (c.next(&m, 5000)) {
        const Json j = Json::parse(m);
        if ((j["type"] == "ack" || j["type"] == "error") && j["id"] == id) {
          ack_latency_s.push_back(std::chrono::duration<double>(Clock::now() - sent).count());
          break;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });

  struct Row {
    double t_s, sim_s, cpu_s, rss_mb, pacing_p99_ms, pacing_max_ms;
    std::uint64_t drops;
  };
  std::vector<Row> rows;
  const auto start = Clock::now();
  std::vector<std::size_t> received_at_start;
  for (auto& c : readers) received_at_start.push_back(c->received());
  Json first_stats;
  for (int k = 0; k * interval <= seconds; ++k) {
    std::this_thread::sleep_until(start + std::chrono::seconds(k * interval));
    auto res = http.Get("/api/stats");
    if (!res) continue;
    const Json s = Json::parse(res->body);
    if (k == 0) first_stats = s;
    // Simulated time over every --loop restart: periods x 1 ms.
    rows.push_back({std::chrono::duration<double>(Clock::now() - start).count(),
                    1e-3 * static_cast<double>(s["periods_total"].get<long>()),
                    s["cpu_user_s"].get<double>() + s["cpu_system_s"].get<double>(),
                    s["rss_bytes"].get<double>() / 1048576.0,
                    1e3 * s["pacing_error"].value("p99_s", 0.0), 1e3 * s["pacing_error"].value("max_s", 0.0),
                    s["drops"].get<std::uint64_t>()});
  }
  probing = false;
  probe.join();
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  auto res = http.Get("/api/stats");
  const Json last = res ? Json::parse(res->body) : Json::object();
  std::vector<double> rates;
  for (std::size_t k = 0; k < readers.size(); ++k)
    rates.push_back(static_cast<double>(readers[k]->received() - received_at_start[k]) / wall_s);

  std::printf("| t [s] | simulated [s] | CPU [s] | RSS [MiB] | pacing error p99 / max [ms] | drops |\n|---|---|---|---|---|---|\n");
  for (const Row& r : rows)
    std::printf("| %.0f | %.1f | %.2f | %.1f | %.3f / %.3f | %llu |\n", r.t_s, r.sim_s, r.cpu_s, r.rss_mb,
                r.pacing_p99_ms, r.pacing_max_ms, static_cast<unsigned long long>(r.drops));
  std::vector<double> p99s;
  for (std::size_t k = 1; k < rows.size(); ++k) p99s.push_back(rows[k].pacing_p99_ms);
  const double cpu = rows.size() > 1 ? (rows.back().cpu_s - rows.front().cpu_s) / (rows.back().t_s - rows.front().t_s) : 0.0;
  const double real_time = rows.size() > 1 ? (rows.back().sim_s - rows.front().sim_s) / (rows.back().t_s - rows.front().t_s) : 0.0;
  std::printf("\n%d reading clients + 1 not reading + 1 probe, stream %.0f Hz, %.0f s\n", clients, stream_hz, wall_s);
  std::printf("- simulated time / wall time: %.4f\n", real_time);
  std::printf("- pacing error p99 per %d s window: worst %.3f ms, median %.3f ms\n", interval,
              p99s.empty() ? 0.0 : *std::max_element(p99s.begin(), p99s.end()), quantile(p99s, 0.5));
  std::printf("- set-to-ack latency (%zu sets): p50 %.3f ms, p99 %.3f ms, max %.3f ms\n", ack_latency_s.size(),
              1e3 * quantile(ack_latency_s, 0.5), 1e3 * quantile(ack_latency_s, 0.99),
              1e3 * quantile(ack_latency_s, 1.0));
  std::printf("- state frame: %.0f bytes on average\n", last.value("bytes_per_frame", 0.0));
  std::printf("- frames per second per reading client: min %.1f, median %.1f\n",
              *std::min_element(rates.begin(), rates.end()), quantile(rates, 0.5));
  std::printf("- server CPU: %.1f %% of one core\n", 100.0 * cpu);
  std::printf("- server RSS: %.1f MiB at the start, %.1f MiB at the end\n", rows.front().rss_mb, rows.back().rss_mb);
  std::printf("- frames dropped (the non-reading client): %llu\n",
              static_cast<unsigned long long>(last.value("drops", std::uint64_t{0})));
  slow.resume_reading();
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  fs::remove(out);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
}
