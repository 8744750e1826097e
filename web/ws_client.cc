// Built as C++17: see ws_client.h.
#define ASIO_STANDALONE
#define _WEBSOCKETPP_CPP11_STL_
#include "web/ws_client.h"

#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

namespace seabed::web {
namespace {

using WsClientEndpoint = websocketpp::client<websocketpp::config::asio_client>;
using Handle = websocketpp::connection_hdl;

}  // namespace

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
