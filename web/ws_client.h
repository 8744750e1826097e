#pragma once
// The client side of the WebSocket protocol, for the tests and the load bench
// (tests/web/) against web/ws_endpoint.h's server. Built as C++17 beside the
// endpoint, in seabed_ws (websocketpp 0.8.2 does not compile as C++20;
// web/CMakeLists.txt); the header is plain C++17 too.

#include <cstddef>
#include <memory>
#include <string>

namespace seabed::web {

// A WebSocket client for the tests and the load bench (a real websocketpp
// client with its own I/O thread). Messages are queued as they arrive; a
// paused client stops reading its socket (its I/O thread blocks in the
// message handler), so the server sees a slow reader.
class WsClient {
 public:
  WsClient();
  ~WsClient();
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  // Connects to `url` (ws://host:port/path?query) and waits up to timeout_ms
  // for the handshake. False on failure; handshake_status() then has the HTTP
  // status of the refusal (0 if none) and error() the reason.
  bool connect(const std::string& url, int timeout_ms);
  bool send(const std::string& text);
  // The next received text frame, waiting up to timeout_ms; false if none.
  bool next(std::string* text, int timeout_ms);
  // Waits up to timeout_ms for the connection to close; the close code the
  // server sent (0 if it has not closed).
  int wait_closed(int timeout_ms);
  void close();
  void pause_reading();
  void resume_reading();

  // Counts arriving messages without keeping them (a load-test client).
  void discard_messages(bool discard);
  std::size_t received_bytes() const;

  int handshake_status() const;
  std::string error() const;
  std::string close_reason() const;
  std::size_t received() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seabed::web
