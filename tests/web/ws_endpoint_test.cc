// Covers: web/ws_client.cc
// web/ws_endpoint.cc on its own, without the server: a WsEndpoint on
// loopback and real WsClients (web/ws_client.cc, whose handshake status,
// close codes and reasons, paused reading and queue every test here reads).
// The handshake (token, the check_handshake hook, the client limit), the
// handlers, the size limit, and sends to a client that is gone.

#include "web/ws_endpoint.h"

#include "web/ws_client.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace seabed::web {
namespace {

// Handlers that record what the I/O thread told them.
struct Seen {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<ClientId> opened, closed;
  std::vector<std::string> messages;

  WsHandlers handlers() {
    WsHandlers h;
    h.on_open = [this](ClientId id) { note([&] { opened.push_back(id); }); };
    h.on_close = [this](ClientId id) { note([&] { closed.push_back(id); }); };
    h.on_message = [this](ClientId, const std::string& text) { note([&] { messages.push_back(text); }); };
    return h;
  }
  template <class F>
  void note(F f) {
    std::lock_guard lock(mutex);
    f();
    changed.notify_all();
  }
  template <class P>
  bool wait(P done) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, std::chrono::seconds(10), done);
  }
};

std::string url(std::uint16_t port, const std::string& query = "") {
  return "ws://127.0.0.1:" + std::to_string(port) + "/" + query;
}

TEST(WsEndpoint, OpensDeliversAndCloses) {
  Seen seen;
  WsEndpoint endpoint(WsEndpointConfig{}, seen.handlers());
  const std::uint16_t port = endpoint.start();
  ASSERT_GT(port, 0);
  WsClient client;
  ASSERT_TRUE(client.connect(url(port), 10000)) << client.error();
  ASSERT_TRUE(seen.wait([&] { return seen.opened.size() == 1; }));
  EXPECT_EQ(endpoint.client_count(), 1u);
  ASSERT_TRUE(client.send("hello"));
  ASSERT_TRUE(seen.wait([&] { return seen.messages.size() == 1; }));
  EXPECT_EQ(seen.messages[0], "hello");
  const ClientId id = seen.opened[0];
  EXPECT_EQ(endpoint.send(id, "back"), WsEndpoint::SendResult::kSent);
  std::string text;
  ASSERT_TRUE(client.next(&text, 10000));
  EXPECT_EQ(text, "back");
  client.close();
  ASSERT_TRUE(seen.wait([&] { return seen.closed.size() == 1; }));
  EXPECT_EQ(seen.closed[0], id);
  EXPECT_EQ(endpoint.send(id, "late"), WsEndpoint::SendResult::kGone);
  endpoint.stop();
}

TEST(WsEndpoint, TokenInTheQuery) {
  Seen seen;
  WsEndpointConfig config;
  config.token = "s3cret";
  WsEndpoint endpoint(config, seen.handlers());
  const std::uint16_t port = endpoint.start();
  WsClient none, wrong, right;
  EXPECT_FALSE(none.connect(url(port), 10000));
  EXPECT_EQ(none.handshake_status(), 401);
  EXPECT_FALSE(wrong.connect(url(port, "?token=guess"), 10000));
  EXPECT_EQ(wrong.handshake_status(), 401);
  EXPECT_NE(wrong.error().find("missing or wrong token"), std::string::npos) << wrong.error();
  EXPECT_TRUE(right.connect(url(port, "?a=1&token=s3cret"), 10000)) << right.error();
  endpoint.stop();
}

TEST(WsEndpoint, CheckHandshakeRefusesWith403AndEscapedText) {
  Seen seen;
  WsEndpointConfig config;
  std::atomic<bool> asked{false};
  config.check_handshake = [&](const std::string& host, const std::string&) {
    asked = true;
    return host.empty() ? std::string() : std::string("refused: \"") + host + "\" is not ours";
  };
  WsEndpoint endpoint(config, seen.handlers());
  const std::uint16_t port = endpoint.start();
  WsClient client;
  EXPECT_FALSE(client.connect(url(port), 10000));
  EXPECT_TRUE(asked);
  EXPECT_EQ(client.handshake_status(), 403);
  // The body is JSON: the quotes of the reason escaped.
  EXPECT_NE(client.error().find(R"({"error": "refused: \"127.0.0.1:)"), std::string::npos) << client.error();
  endpoint.stop();
}

TEST(WsEndpoint, ClientLimitAnswers503) {
  Seen seen;
  WsEndpointConfig config;
  config.max_clients = 1;
  WsEndpoint endpoint(config, seen.handlers());
  const std::uint16_t port = endpoint.start();
  WsClient first, second;
  ASSERT_TRUE(first.connect(url(port), 10000));
  ASSERT_TRUE(seen.wait([&] { return seen.opened.size() == 1; }));
  EXPECT_FALSE(second.connect(url(port), 10000));
  EXPECT_EQ(second.handshake_status(), 503);
  EXPECT_NE(second.error().find("at most 1"), std::string::npos) << second.error();
  endpoint.stop();
}

TEST(WsEndpoint, OverlongMessageClosesWith1009) {
  Seen seen;
  WsEndpointConfig config;
  config.max_message_bytes = 1024;
  WsEndpoint endpoint(config, seen.handlers());
  const std::uint16_t port = endpoint.start();
  WsClient client;
  ASSERT_TRUE(client.connect(url(port), 10000));
  ASSERT_TRUE(client.send(std::string(1024, 'a')));  // at the limit: delivered
  ASSERT_TRUE(seen.wait([&] { return seen.messages.size() == 1; }));
  ASSERT_TRUE(client.send(std::string(1025, 'a')));
  EXPECT_EQ(client.wait_closed(10000), 1009);
  EXPECT_EQ(seen.messages.size(), 1u);
  endpoint.stop();
}

TEST(WsEndpoint, UnknownClientIsGone) {
  Seen seen;
  WsEndpoint endpoint(WsEndpointConfig{}, seen.handlers());
  endpoint.start();
  EXPECT_EQ(endpoint.send(12345, "x"), WsEndpoint::SendResult::kGone);
  EXPECT_EQ(endpoint.drops(12345), 0u);
  endpoint.stop();
}

}  // namespace
}  // namespace seabed::web
