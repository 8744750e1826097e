// The stream thread: the outbox (hellos, acks, errors, events) and the
// frames at stream_hz; /api/stats.

#include <algorithm>
#include <fstream>
#include <sys/resource.h>
#include <unistd.h>

#include "web/messages.h"

// Last (it brings httplib).
#include "web/server_impl.h"

namespace seabed::web {

void Server::Impl::post(Outgoing message) {
  {
    std::lock_guard lock(outbox_mutex);
    outbox.push_back(std::move(message));
  }
  outbox_cv.notify_all();
}

void Server::Impl::broadcast(const Json& message) { post({0, to_text(message), false}); }

void Server::Impl::send_counted(ClientId id, const std::string& text) {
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

std::vector<ClientId> Server::Impl::greeted_clients() {
  std::vector<ClientId> ids;
  std::lock_guard lock(clients_mutex);
  for (const auto& [id, state] : clients)
    if (state.greeted) ids.push_back(id);
  return ids;
}

void Server::Impl::deliver(const Outgoing& m) {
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

void Server::Impl::serialise_frame() {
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

void Server::Impl::stream_loop() {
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

Json Server::Impl::stats() {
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

}  // namespace seabed::web
