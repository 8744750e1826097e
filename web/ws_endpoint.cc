// Built as C++17: see ws_endpoint.h.
#define ASIO_STANDALONE
#define _WEBSOCKETPP_CPP11_STL_
#include "web/ws_endpoint.h"

#include "web/auth.h"

#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>
#include <websocketpp/server.hpp>

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ostream>
#include <streambuf>
#include <condition_variable>
#include <deque>
#include <future>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace seabed::web {
namespace {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using WsClientEndpoint = websocketpp::client<websocketpp::config::asio_client>;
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

struct WsClient::Impl {
  WsClientEndpoint client;
  std::thread thread;
  Handle handle;
  mutable std::mutex mutex;
  std::condition_variable changed;
  std::deque<std::string> inbox;
  std::size_t received = 0, received_bytes = 0;
  bool discard = false;
  enum class Phase { kIdle, kConnecting, kOpen, kFailed, kClosed } phase = Phase::kIdle;
  int status = 0;
  int close_code = 0;
  std::string error, close_reason;
  bool paused = false;
};

WsClient::WsClient() : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.client.clear_access_channels(websocketpp::log::alevel::all);
  m.client.clear_error_channels(websocketpp::log::elevel::all);
  m.client.init_asio();
  m.client.set_tcp_pre_init_handler([&m](Handle h) {
    websocketpp::lib::error_code ec;
    WsClientEndpoint::connection_ptr con = m.client.get_con_from_hdl(h, ec);
    asio::error_code ignored;
    if (con) con->get_raw_socket().set_option(asio::ip::tcp::no_delay(true), ignored);
  });
  m.client.set_open_handler([&m](Handle) {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.phase = Impl::Phase::kOpen;
    m.changed.notify_all();
  });
  m.client.set_fail_handler([&m](Handle h) {
    websocketpp::lib::error_code ec;
    WsClientEndpoint::connection_ptr con = m.client.get_con_from_hdl(h, ec);
    std::lock_guard<std::mutex> lock(m.mutex);
    m.phase = Impl::Phase::kFailed;
    if (con) {
      m.status = static_cast<int>(con->get_response_code());
      m.error = con->get_ec().message() + ": " + con->get_response_msg() + " " + con->get_response().get_body();
    }
    m.changed.notify_all();
  });
  m.client.set_close_handler([&m](Handle h) {
    websocketpp::lib::error_code ec;
    WsClientEndpoint::connection_ptr con = m.client.get_con_from_hdl(h, ec);
    std::lock_guard<std::mutex> lock(m.mutex);
    m.phase = Impl::Phase::kClosed;
    if (con) {
      m.close_code = static_cast<int>(con->get_remote_close_code());
      m.close_reason = con->get_remote_close_reason();
    }
    m.changed.notify_all();
  });
  m.client.set_message_handler([&m](Handle, WsClientEndpoint::message_ptr msg) {
    std::unique_lock<std::mutex> lock(m.mutex);
    m.changed.wait(lock, [&m] { return !m.paused; });
    ++m.received;
    m.received_bytes += msg->get_payload().size();
    if (m.discard) return;
    m.inbox.push_back(msg->get_payload());
    m.changed.notify_all();
  });
}

WsClient::~WsClient() {
  resume_reading();
  close();
  impl_->client.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

bool WsClient::connect(const std::string& url, int timeout_ms) {
  Impl& m = *impl_;
  websocketpp::lib::error_code ec;
  WsClientEndpoint::connection_ptr con = m.client.get_connection(url, ec);
  if (ec) {
    m.error = ec.message();
    return false;
  }
  m.handle = con->get_handle();
  m.phase = Impl::Phase::kConnecting;
  m.client.connect(con);
  m.thread = std::thread([&m] { m.client.run(); });
  std::unique_lock<std::mutex> lock(m.mutex);
  m.changed.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                     [&m] { return m.phase != Impl::Phase::kConnecting; });
  if (m.phase == Impl::Phase::kConnecting) m.error = "timed out";
  return m.phase == Impl::Phase::kOpen;
}

bool WsClient::send(const std::string& text) {
  websocketpp::lib::error_code ec;
  impl_->client.send(impl_->handle, text, websocketpp::frame::opcode::text, ec);
  return !ec;
}

bool WsClient::next(std::string* text, int timeout_ms) {
  Impl& m = *impl_;
  std::unique_lock<std::mutex> lock(m.mutex);
  if (!m.changed.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&m] { return !m.inbox.empty(); }))
    return false;
  *text = std::move(m.inbox.front());
  m.inbox.pop_front();
  return true;
}

int WsClient::wait_closed(int timeout_ms) {
  Impl& m = *impl_;
  std::unique_lock<std::mutex> lock(m.mutex);
  m.changed.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                     [&m] { return m.phase == Impl::Phase::kClosed || m.phase == Impl::Phase::kFailed; });
  return m.close_code;
}

void WsClient::close() {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    if (m.phase != Impl::Phase::kOpen) return;
  }
  websocketpp::lib::error_code ec;
  m.client.close(m.handle, websocketpp::close::status::normal, "bye", ec);
  std::unique_lock<std::mutex> lock(m.mutex);
  m.changed.wait_for(lock, std::chrono::milliseconds(1000),
                     [&m] { return m.phase != Impl::Phase::kOpen; });
}

void WsClient::pause_reading() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->paused = true;
}

void WsClient::resume_reading() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->paused = false;
  impl_->changed.notify_all();
}

void WsClient::discard_messages(bool discard) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->discard = discard;
  if (discard) impl_->inbox.clear();
}

std::size_t WsClient::received_bytes() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->received_bytes;
}

int WsClient::handshake_status() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->status;
}

std::string WsClient::error() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->error;
}

std::string WsClient::close_reason() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->close_reason;
}

std::size_t WsClient::received() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->received;
}

}  // namespace seabed::web
