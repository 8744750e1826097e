// Built as C++17: see ws_endpoint.h.
#define ASIO_STANDALONE
#define _WEBSOCKETPP_CPP11_STL_
#include "web/ws_endpoint.h"

#include "web/auth.h"

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ostream>
#include <streambuf>
#include <future>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace seabed::web {
namespace {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;

// websocketpp's error log, a line at a time. A failed write
// (handle_write_frame) means the client has gone, reset or dropped: no
// error of the server's (websocketpp logs it as fatal), so it is not
// logged. Other lines go to stderr as "seabed serve: websocket: ...",
// at most 300 bytes.
class ErrorLogFilter : public std::streambuf {
 protected:
  int overflow(int c) override {
    if (c == traits_type::eof()) return 0;
    if (c == '\n') {
      emit();
    } else if (line_.size() < 1024) {
      line_ += static_cast<char>(c);
    }
    return c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    for (std::streamsize i = 0; i < n; ++i) overflow(static_cast<unsigned char>(s[i]));
    return n;
  }

 private:
  void emit() {
    if (line_.find("handle_write_frame") == std::string::npos) {
      if (line_.size() > 300) line_ = line_.substr(0, 300) + "...";
      std::fprintf(stderr, "seabed serve: websocket: %s\n", line_.c_str());
    }
    line_.clear();
  }
  std::string line_;
};

}  // namespace

struct WsEndpoint::Impl {
  ErrorLogFilter log_filter;
  std::ostream log_stream{&log_filter};
  WsEndpointConfig config;
  WsHandlers handlers;
  WsServer server;
  std::thread thread;
  mutable std::mutex mutex;
  struct Connection {
    Handle handle;
    std::uint64_t drops = 0;
  };
  std::map<ClientId, Connection> connections;
  std::map<Handle, ClientId, std::owner_less<Handle>> ids;
  ClientId next_id = 1;
  bool running = false;

  bool validate(Handle handle) {
    WsServer::connection_ptr con = server.get_con_from_hdl(handle);
    if (config.check_handshake) {
      const std::string why =
          config.check_handshake(con->get_request_header("Host"), con->get_request_header("Origin"));
      if (!why.empty()) {
        std::string escaped;
        for (const char c : why) {
          if (c == '"' || c == '\\') escaped += '\\';
          escaped += c;
        }
        con->set_status(websocketpp::http::status_code::forbidden);
        con->set_body("{\"error\": \"" + escaped + "\"}");
        return false;
      }
    }
    if (!config.token.empty() &&
        !check_token(config.token, "", query_token(con->get_resource()), con->get_request_header("Cookie")).any()) {
      con->set_status(websocketpp::http::status_code::unauthorized);
      con->set_body(R"({"error": "missing or wrong token: connect to ws://HOST:PORT/?token=T"})");
      return false;
    }
    std::lock_guard<std::mutex> lock(mutex);
    if (connections.size() >= config.max_clients) {
      con->set_status(websocketpp::http::status_code::service_unavailable);
      con->set_body("{\"error\": \"too many WebSocket clients: at most " +
                    std::to_string(config.max_clients) + " (seabed serve --max-clients)\"}");
      return false;
    }
    return true;
  }

  void open(Handle handle) {
    ClientId id = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      id = next_id++;
      connections[id] = Connection{handle, 0};
      ids[handle] = id;
    }
    if (handlers.on_open) handlers.on_open(id);
  }

  void closed(Handle handle) {
    ClientId id = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const auto it = ids.find(handle);
      if (it == ids.end()) return;
      id = it->second;
      ids.erase(it);
      connections.erase(id);
    }
    if (handlers.on_close) handlers.on_close(id);
  }

  void message(Handle handle, WsServer::message_ptr msg) {
    ClientId id = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const auto it = ids.find(handle);
      if (it == ids.end()) return;
      id = it->second;
    }
    if (handlers.on_message) handlers.on_message(id, msg->get_payload());
  }

  bool handle_of(ClientId id, Handle* handle) {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = connections.find(id);
    if (it == connections.end()) return false;
    *handle = it->second.handle;
    return true;
  }
};

WsEndpoint::WsEndpoint(WsEndpointConfig config, WsHandlers handlers) : impl_(std::make_unique<Impl>()) {
  impl_->config = std::move(config);
  impl_->handlers = std::move(handlers);
}

WsEndpoint::~WsEndpoint() { stop(); }

std::uint16_t WsEndpoint::start() {
  Impl& m = *impl_;
  WsServer& s = m.server;
  s.clear_access_channels(websocketpp::log::alevel::all);
  s.clear_error_channels(websocketpp::log::elevel::all);
  s.set_error_channels(websocketpp::log::elevel::fatal);
  s.get_elog().set_ostream(&m.log_stream);
  s.init_asio();
  s.set_reuse_addr(true);
  s.set_max_message_size(m.config.max_message_bytes);
  // Small frames (acks, errors) must not wait for the peer's delayed ACK
  // behind Nagle's algorithm (40 ms on Linux).
  // (After accept: the socket-init handler runs before the socket is open.)
  s.set_tcp_pre_init_handler([&s](Handle h) {
    websocketpp::lib::error_code ec;
    WsServer::connection_ptr con = s.get_con_from_hdl(h, ec);
    asio::error_code ignored;
    if (con) con->get_raw_socket().set_option(asio::ip::tcp::no_delay(true), ignored);
  });
  s.set_validate_handler([&m](Handle h) { return m.validate(h); });
  s.set_open_handler([&m](Handle h) { m.open(h); });
  s.set_close_handler([&m](Handle h) { m.closed(h); });
  s.set_message_handler([&m](Handle h, WsServer::message_ptr msg) { m.message(h, msg); });
  asio::error_code asio_error;
  const asio::ip::address address = asio::ip::make_address(m.config.bind_address, asio_error);
  if (asio_error)
    throw std::runtime_error("--bind " + m.config.bind_address + ": not an IP address (" +
                             asio_error.message() + ")");
  websocketpp::lib::error_code ec;
  s.listen(asio::ip::tcp::endpoint(address, m.config.port), ec);
  if (ec)
    throw std::runtime_error("cannot listen for WebSocket on " + m.config.bind_address + ":" +
                             std::to_string(m.config.port) + ": " + ec.message());
  const asio::ip::tcp::endpoint local = s.get_local_endpoint(asio_error);
  if (asio_error) throw std::runtime_error("WebSocket listener: " + asio_error.message());
  s.start_accept(ec);
  if (ec) throw std::runtime_error("WebSocket accept: " + ec.message());
  m.running = true;
  m.thread = std::thread([&s] { s.run(); });
  return local.port();
}

void WsEndpoint::stop() {
  Impl& m = *impl_;
  if (!m.running) return;
  m.running = false;
  // The acceptor belongs to the io thread: closing it from here races with an
  // accept completing there (websocketpp re-arms the accept in its handler),
  // which crashed in asio's reactor. So the io thread closes it itself.
  std::promise<void> stopped_listening;
  asio::post(m.server.get_io_service(), [&m, &stopped_listening] {
    websocketpp::lib::error_code ec;
    m.server.stop_listening(ec);
    stopped_listening.set_value();
  });
  stopped_listening.get_future().wait();
  for (ClientId id : clients()) close(id, websocketpp::close::status::going_away, "server shutting down");
  // Give the closing handshakes a moment, then stop whatever is left.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(1000);
  while (client_count() > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  m.server.stop();
  if (m.thread.joinable()) m.thread.join();
}

WsEndpoint::SendResult WsEndpoint::send(ClientId client, const std::string& text) {
  Handle handle;
  if (!impl_->handle_of(client, &handle)) return SendResult::kGone;
  websocketpp::lib::error_code ec;
  WsServer::connection_ptr con = impl_->server.get_con_from_hdl(handle, ec);
  if (ec || !con) return SendResult::kGone;
  if (con->get_buffered_amount() > impl_->config.max_buffered_bytes) {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    const auto it = impl_->connections.find(client);
    if (it != impl_->connections.end()) ++it->second.drops;
    return SendResult::kDropped;
  }
  ec = con->send(text, websocketpp::frame::opcode::text);
  return ec ? SendResult::kGone : SendResult::kSent;
}

void WsEndpoint::close(ClientId client, int code, const std::string& reason) {
  Handle handle;
  if (!impl_->handle_of(client, &handle)) return;
  websocketpp::lib::error_code ec;
  impl_->server.close(handle, static_cast<websocketpp::close::status::value>(code), reason, ec);
}

std::vector<ClientId> WsEndpoint::clients() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<ClientId> ids;
  ids.reserve(impl_->connections.size());
  for (const auto& entry : impl_->connections) ids.push_back(entry.first);
  return ids;
}

std::size_t WsEndpoint::client_count() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->connections.size();
}

std::uint64_t WsEndpoint::drops(ClientId client) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const auto it = impl_->connections.find(client);
  return it == impl_->connections.end() ? 0 : it->second.drops;
}

}  // namespace seabed::web
