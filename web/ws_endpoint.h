#pragma once
// The WebSocket side of `seabed serve` (docs/protocol.md): a websocketpp
// server on standalone Asio with one I/O thread. It checks the handshake
// (token in the query, client limit), enforces the message size limit
// (websocketpp closes with 1009), and sends text frames from any thread
// without ever queueing without bound: a client whose send buffer holds more
// than max_buffered_bytes does not get the frame (a counted drop).
//
// websocketpp 0.8.2 does not compile as C++20 (template-ids on constructors),
// so this header keeps it out of sight and ws_endpoint.cc is built as C++17
// (web/CMakeLists.txt); the header is plain C++17 too.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace seabed::web {

using ClientId = std::uint64_t;

struct WsEndpointConfig {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 0;                         // 0: any free port
  std::string token;                              // empty: no token needed
  std::size_t max_clients = 64;
  std::size_t max_message_bytes = 64 * 1024;
  std::size_t max_buffered_bytes = 256 * 1024;    // per connection, then frames are dropped
  // Called with the handshake's Host and Origin headers (empty when absent):
  // empty to go on, else why not (the 403's text). Empty: every handshake.
  std::function<std::string(const std::string& host, const std::string& origin)> check_handshake;
};

// Called on the I/O thread; they must not block.
struct WsHandlers {
  std::function<void(ClientId)> on_open;
  std::function<void(ClientId)> on_close;
  std::function<void(ClientId, const std::string&)> on_message;
};

class WsEndpoint {
 public:
  enum class SendResult { kSent, kDropped, kGone };

  WsEndpoint(WsEndpointConfig config, WsHandlers handlers);
  ~WsEndpoint();
  WsEndpoint(const WsEndpoint&) = delete;
  WsEndpoint& operator=(const WsEndpoint&) = delete;

  // Binds, listens and starts the I/O thread; returns the port it listens on.
  // Throws std::runtime_error saying what failed (address, port, reason).
  std::uint16_t start();
  // Closes every connection (1001 going away), stops and joins the thread.
  void stop();

  // Thread-safe. kDropped: the client's buffer is over the bound.
  SendResult send(ClientId client, const std::string& text);
  // Thread-safe; closes with a WebSocket close code and reason.
  void close(ClientId client, int code, const std::string& reason);

  std::vector<ClientId> clients() const;
  std::size_t client_count() const;
  // Frames not sent to this client because its buffer was full.
  std::uint64_t drops(ClientId client) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seabed::web
