#include "web/http_guard.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <string_view>

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "web/browser_text.h"

namespace seabed::web {
namespace {

using Clock = std::chrono::steady_clock;

// Waits up to `timeout` for `events` on `sock`, in slices, so that a server
// stopping (`running` false) ends the wait within 100 ms.
bool wait_for(int sock, short events, Clock::duration timeout, const std::function<bool()>& running) {
  const Clock::time_point end = Clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(end - Clock::now()).count();
    if (left <= 0 || !running()) return false;
    pollfd p{sock, events, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 100)));
    if (r > 0) return true;
    if (r < 0 && errno != EINTR) return false;
  }
}

std::string numeric_address(const sockaddr_storage& addr, socklen_t len, int* port) {
  char host[NI_MAXHOST] = "";
  char serv[NI_MAXSERV] = "";
  if (::getnameinfo(reinterpret_cast<const sockaddr*>(&addr), len, host, sizeof host, serv, sizeof serv,
                    NI_NUMERICHOST | NI_NUMERICSERV) != 0)
    return "";
  if (port) *port = std::atoi(serv);
  return host;
}

const char* reason(int status) {
  switch (status) {
    case 400: return "Bad Request";
    case 408: return "Request Timeout";
    case 413: return "Payload Too Large";
    case 414: return "URI Too Long";
    case 431: return "Request Header Fields Too Large";
    case 503: return "Service Unavailable";
    default: return "Error";
  }
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// A connection's socket as httplib's Stream: what the head read left in the
// buffer first, then the socket; reads fail once the request's deadline
// passes, whatever the per-read timeout.
class GuardedStream : public httplib::Stream {
 public:
  GuardedStream(int sock, std::string remote_ip, int remote_port, Clock::duration read_timeout,
                Clock::duration write_timeout, std::function<bool()> running)
      : sock_(sock),
        remote_ip_(std::move(remote_ip)),
        remote_port_(remote_port),
        read_timeout_(read_timeout),
        write_timeout_(write_timeout),
        running_(std::move(running)) {}

  void set_deadline(Clock::time_point deadline) { deadline_ = deadline; }
  bool has_buffered() const { return pos_ < buffer_.size(); }

  enum class Head { kComplete, kClosed, kTimeout, kLineTooLong, kTooLarge };

  // Reads until the buffer holds a whole request head (request line and
  // headers, up to the empty line), at most max_head bytes of it; `head`
  // is then a view of it.
  Head read_head(Clock::time_point deadline, std::size_t max_line, std::size_t max_head, std::string_view* head) {
    compact();
    std::size_t scanned = pos_;
    for (;;) {
      const std::string_view data(buffer_.data() + pos_, buffer_.size() - pos_);
      // The empty line: "\r\n\r\n" or a bare "\n\n".
      std::size_t end = std::string_view::npos;
      for (std::size_t i = scanned > pos_ + 2 ? scanned - pos_ - 2 : 0; i < data.size(); ++i) {
        if (data[i] != '\n') continue;
        if (i + 1 < data.size() && data[i + 1] == '\n') { end = i + 2; break; }
        if (i + 2 < data.size() && data[i + 1] == '\r' && data[i + 2] == '\n') { end = i + 3; break; }
      }
      scanned = buffer_.size();
      const std::size_t line_end = data.find('\n');
      if ((line_end == std::string_view::npos && data.size() > max_line) ||
          (line_end != std::string_view::npos && line_end > max_line))
        return Head::kLineTooLong;
      if (end != std::string_view::npos) {
        if (end > max_head) return Head::kTooLarge;
        *head = data.substr(0, end);
        return Head::kComplete;
      }
      if (data.size() > max_head) return Head::kTooLarge;
      const auto left = deadline - Clock::now();
      if (left <= Clock::duration::zero()) return Head::kTimeout;
      // Nothing within the deadline or the per-read timeout: too slow.
      if (!wait_for(sock_, POLLIN, std::min<Clock::duration>(left, read_timeout_), running_))
        return running_() ? Head::kTimeout : Head::kClosed;
      char chunk[4096];
      const ssize_t n = ::recv(sock_, chunk, sizeof chunk, 0);
      if (n <= 0) return Head::kClosed;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  bool is_readable() const override { return has_buffered() || wait_readable(); }
  bool is_writable() const override { return wait_for(sock_, POLLOUT, write_timeout_, running_); }

  ssize_t read(char* ptr, std::size_t size) override {
    if (!has_buffered()) {
      if (!wait_readable()) return -1;
      if (size >= 4096) return ::recv(sock_, ptr, size, 0);
      compact();
      char chunk[4096];
      const ssize_t n = ::recv(sock_, chunk, sizeof chunk, 0);
      if (n <= 0) return n;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
    const std::size_t n = std::min(size, buffer_.size() - pos_);
    std::memcpy(ptr, buffer_.data() + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, std::size_t size) override {
    if (!is_writable()) return -1;
    return ::send(sock_, ptr, size, MSG_NOSIGNAL);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = remote_ip_;
    port = remote_port_;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    port = 0;
    ip.clear();
    if (::getsockname(sock_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) ip = numeric_address(addr, len, &port);
  }
  socket_t socket() const override { return sock_; }

 private:
  bool wait_readable() const {
    const auto left = deadline_ - Clock::now();
    if (left <= Clock::duration::zero()) return false;
    return wait_for(sock_, POLLIN, std::min<Clock::duration>(left, read_timeout_), running_);
  }
  // Drops what has been read, keeping the rest (a pipelined request).
  void compact() {
    buffer_.erase(0, pos_);
    pos_ = 0;
    if (buffer_.empty() && buffer_.capacity() > 64 * 1024) std::string().swap(buffer_);
  }

  int sock_;
  std::string remote_ip_;
  int remote_port_;
  Clock::duration read_timeout_, write_timeout_;
  std::function<bool()> running_;
  Clock::time_point deadline_ = Clock::time_point::max();
  std::string buffer_;
  std::size_t pos_ = 0;
};

// Answers `status` with {"error": text} and ends the connection. With
// `linger`, what the client still sends (the rest of a 1 MB URL) is read and
// dropped for a moment, so that the answer is not lost to a reset; without,
// only what has arrived already.
void refuse(int sock, int status, const std::string& text, bool linger) {
  const std::string body =
      nlohmann::json{{"error", for_clients(text)}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  const std::string answer = "HTTP/1.1 " + std::to_string(status) + " " + reason(status) +
                             "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
                             "\r\nConnection: close\r\n\r\n" + body;
  std::size_t sent = 0;
  const auto always = [] { return true; };
  while (sent < answer.size()) {
    if (!wait_for(sock, POLLOUT, std::chrono::seconds(1), always)) break;
    const ssize_t n = ::send(sock, answer.data() + sent, answer.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  char sink[16384];
  std::size_t drained = 0;
  while (drained < (1u << 20) && ::recv(sock, sink, sizeof sink, MSG_DONTWAIT) > 0) drained += sizeof sink;
  ::shutdown(sock, SHUT_WR);
  if (!linger) return;
  const Clock::time_point end = Clock::now() + std::chrono::milliseconds(500);
  drained = 0;
  while (drained < (8u << 20) && wait_for(sock, POLLIN, end - Clock::now(), always)) {
    const ssize_t n = ::recv(sock, sink, sizeof sink, 0);
    if (n <= 0) break;
    drained += static_cast<std::size_t>(n);
  }
}

}  // namespace

std::string check_content_length(std::string_view head, std::size_t max_body, std::size_t max_headers, int* status) {
  std::size_t lines = 0;
  std::string seen;
  std::size_t at = head.find('\n');
  while (at != std::string_view::npos && at + 1 < head.size()) {
    const std::size_t next = head.find('\n', at + 1);
    const std::string_view line = trim(head.substr(at + 1, next == std::string_view::npos ? std::string_view::npos : next - at - 1));
    at = next;
    if (line.empty()) break;
    if (++lines > max_headers) {
      *status = 431;
      return "more than " + std::to_string(max_headers) + " header lines";
    }
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos || lower(trim(line.substr(0, colon))) != "content-length") continue;
    const std::string_view value = trim(line.substr(colon + 1));
    const bool digits = !value.empty() && value.size() <= 18 &&
                        std::all_of(value.begin(), value.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
    *status = 400;
    if (!digits)
      return "Content-Length header: expected a decimal byte count, got \"" + clip_echo(value) + "\"";
    if (!seen.empty() && seen != value) return "Content-Length header: given twice, " + seen + " and " + std::string(value);
    seen = std::string(value);
    if (std::stoull(seen) > max_body) {
      *status = 413;
      return "request body larger than " + std::to_string(max_body / 1024) + " KiB (Content-Length: " + seen + ")";
    }
  }
  *status = 0;
  return "";
}

GuardedHttpServer::GuardedHttpServer(HttpGuardConfig config) : config_(config) {
  const std::size_t workers = config_.workers;
  new_task_queue = [workers] { return new httplib::ThreadPool(workers); };
  set_payload_max_length(config_.max_body_bytes);
}

void GuardedHttpServer::widen_backlog() {
  const socket_t s = svr_sock_;
  if (s != INVALID_SOCKET) ::listen(s, config_.listen_backlog);
}

std::size_t GuardedHttpServer::connections_from(const std::string& address) const {
  std::lock_guard lock(count_mutex_);
  const auto it = open_by_address_.find(address);
  return it == open_by_address_.end() ? 0 : it->second;
}

bool GuardedHttpServer::process_and_close_socket(socket_t sock) {
  sockaddr_storage peer{};
  socklen_t peer_len = sizeof peer;
  int remote_port = 0;
  std::string remote_ip;
  if (::getpeername(sock, reinterpret_cast<sockaddr*>(&peer), &peer_len) == 0)
    remote_ip = numeric_address(peer, peer_len, &remote_port);
  bool admitted = false;
  {
    std::lock_guard lock(count_mutex_);
    std::size_t& open = open_by_address_[remote_ip];
    if (open < config_.max_connections_per_address) {
      ++open;
      admitted = true;
    }
  }
  if (!admitted) {
    refuse(sock, 503,
           "too many connections from this address: at most " + std::to_string(config_.max_connections_per_address) +
               " at once",
           false);
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    return false;
  }

  const auto running = [this] { return svr_sock_ != INVALID_SOCKET; };
  GuardedStream stream(sock, remote_ip, remote_port,
                       std::chrono::seconds(read_timeout_sec_) + std::chrono::microseconds(read_timeout_usec_),
                       std::chrono::seconds(write_timeout_sec_) + std::chrono::microseconds(write_timeout_usec_),
                       running);
  bool ok = false;
  for (std::size_t count = keep_alive_max_count_; count > 0 && running(); --count) {
    const bool first = count == keep_alive_max_count_;
    if (!stream.has_buffered()) {
      const Clock::duration idle =
          first ? Clock::duration(config_.header_timeout) : Clock::duration(std::chrono::seconds(keep_alive_timeout_sec_));
      if (!wait_for(sock, POLLIN, idle, running)) break;  // idle: closed quietly
    }
    const Clock::time_point start = Clock::now();
    std::string_view head;
    const GuardedStream::Head got =
        stream.read_head(start + config_.header_timeout, config_.max_request_line, config_.max_head_bytes, &head);
    if (got == GuardedStream::Head::kClosed) break;
    if (got == GuardedStream::Head::kTimeout) {
      refuse(sock, 408,
             "request timeout: the request line and headers must arrive within " +
                 std::to_string(config_.header_timeout.count()) + " ms",
             false);
      break;
    }
    if (got == GuardedStream::Head::kLineTooLong) {
      refuse(sock, 414, "request URL too long: the request line is at most " +
                            std::to_string(config_.max_request_line) + " bytes", true);
      break;
    }
    if (got == GuardedStream::Head::kTooLarge) {
      refuse(sock, 431, "request header fields too large: at most " + std::to_string(config_.max_head_bytes) +
                            " bytes of request line and headers", true);
      break;
    }
    int status = 0;
    const std::string why = check_content_length(head, config_.max_body_bytes, config_.max_headers, &status);
    if (!why.empty()) {
      refuse(sock, status, why, status != 400);
      break;
    }
    stream.set_deadline(start + config_.body_timeout);
    bool closed = false;
    ok = process_request(stream, count == 1, closed, nullptr);
    if (!ok || closed) break;
  }
  {
    std::lock_guard lock(count_mutex_);
    const auto it = open_by_address_.find(remote_ip);
    if (it != open_by_address_.end() && --it->second == 0) open_by_address_.erase(it);
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return ok;
}

}  // namespace seabed::web
