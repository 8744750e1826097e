#pragma once
// A live server on loopback (any free ports) and helpers to talk to it with
// real clients: a websocketpp client (web/ws_client.h) and cpp-httplib's
// client. Every wait has a timeout and waits for a condition, never for time.
// The timeouts only end a hang: the sanitizer build, several times slower,
// stretches each by kWaitScale, so that a loaded machine makes a test slow,
// not failed.

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/support/sanitizers.h"
#include "web/server.h"
#include "web/ws_client.h"

// Last: <resolv.h>, which httplib brings, defines a macro _res that breaks Eigen.
#include <httplib.h>

namespace seabed::testing {

using Json = nlohmann::json;

#if SEABED_UNDER_ASAN
constexpr int kWaitScale = 5;
#else
constexpr int kWaitScale = 1;
#endif

inline std::chrono::steady_clock::time_point deadline_after(int timeout_ms) {
  return std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long long>(timeout_ms) * kWaitScale);
}

inline web::ServeOptions loopback_options() {
  web::ServeOptions o;
  o.port = 0;
  o.ws_port = 0;
  // The first client's restart (a reset queued as it connects) would race
  // the checks of every other test: its own tests turn it on.
  o.restart_on_connect = false;
  return o;
}

struct LiveServer {
  explicit LiveServer(web::ServeOptions options = loopback_options())
      : server(std::make_unique<web::Server>(std::move(options))) {
    server->start();
  }
  std::unique_ptr<web::Server> server;

  httplib::Client http() const {
    httplib::Client c("127.0.0.1", server->http_port());
    c.set_read_timeout(20 * kWaitScale, 0);
    return c;
  }
  std::string ws_url(const std::string& query = "") const {
    return "ws://127.0.0.1:" + std::to_string(server->ws_port()) + "/" + query;
  }
};

// The next message of `type` (skipping others), or null after timeout_ms.
inline Json next_of_type(web::WsClient& client, const std::string& type, int timeout_ms = 20000,
                         const std::function<bool(const Json&)>& also = nullptr) {
  const auto deadline = deadline_after(timeout_ms);
  std::string text;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return nullptr;
    if (!client.next(&text, static_cast<int>(left.count()))) return nullptr;
    Json m = Json::parse(text);
    if (m.value("type", "") == type && (!also || also(m))) return m;
  }
}

// A connected client that has had its hello.
inline std::unique_ptr<web::WsClient> connect(const LiveServer& live, Json* hello = nullptr,
                                              const std::string& query = "") {
  auto client = std::make_unique<web::WsClient>();
  if (!client->connect(live.ws_url(query), 10000 * kWaitScale)) return nullptr;
  Json h = next_of_type(*client, "hello");
  if (h.is_null()) return nullptr;
  if (hello) *hello = h;
  return client;
}

// Sends a message and waits for the ack or error with its id.
inline Json request(web::WsClient& client, Json message, int timeout_ms = 20000) {
  static int next_id = 1;
  const int id = next_id++;
  message["id"] = id;
  client.send(message.dump());
  const auto deadline = deadline_after(timeout_ms);
  std::string text;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0 || !client.next(&text, static_cast<int>(left.count()))) return nullptr;
    Json m = Json::parse(text);
    const std::string type = m.value("type", "");
    if ((type == "ack" || type == "error") && m["id"] == id) return m;
  }
}

inline Json command(web::WsClient& client, const std::string& name, Json args = Json::object()) {
  args["type"] = "command";
  args["name"] = name;
  return request(client, args);
}

inline Json set(web::WsClient& client, const std::string& path, const Json& value) {
  return request(client, {{"type", "set"}, {"path", path}, {"value", value}});
}

// Polls until `condition` holds or timeout_ms passes.
inline bool eventually(const std::function<bool()>& condition, int timeout_ms = 20000) {
  const auto deadline = deadline_after(timeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return condition();
}

}  // namespace seabed::testing
