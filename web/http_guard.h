#pragma once
// cpp-httplib's server with the limits a slow or hostile client needs
// (issue 19, item 8): httplib 0.11 (Debian 12) reads a request's headers a
// byte at a time with only a per-read timeout, so a client that sends one
// header line every few seconds holds a worker for ever; it reads a request
// line or header of any length into memory before refusing it; and it has
// eight workers. GuardedHttpServer replaces the per-connection loop
// (httplib's process_and_close_socket, overridden the way its SSLServer does)
// and hands httplib a request only once its head has arrived in full:
//   - a connection cap per client address (503 past it, at once);
//   - the request line and headers within header_timeout of the first byte
//     (408), the body within body_timeout of it;
//   - at most max_request_line bytes of request line (414) and
//     max_head_bytes of head or max_headers header lines (431), never more
//     kept in memory;
//   - a Content-Length that is a decimal byte count (400 naming the header)
//     and at most max_body_bytes (413), both before any body is read;
//   - `workers` threads, so that one address at its cap leaves others free.
// Refusals are JSON {"error": "..."} with Connection: close.

#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

// Last in any file that includes this one with Eigen: <resolv.h>, which
// httplib brings, defines a macro _res that breaks Eigen.
#include <httplib.h>

namespace seabed::web {

struct HttpGuardConfig {
  std::size_t workers = 64;
  std::size_t max_connections_per_address = 32;
  std::chrono::milliseconds header_timeout{5000};
  std::chrono::milliseconds body_timeout{10000};
  std::size_t max_request_line = 8192;
  std::size_t max_head_bytes = 16384;
  std::size_t max_headers = 100;
  std::size_t max_body_bytes = 64 * 1024;
  int listen_backlog = 128;
};

// The checks of a request head (request line and headers, as read, up to
// the empty line) before its body is read: "" when fine, else why not, with
// the status in `status` (431 past `max_headers` header lines; 400 for a
// Content-Length that is not a decimal byte count or given twice with two
// values; 413 past `max_body` bytes). Pure, for the fuzz target (fuzz/).
std::string check_content_length(std::string_view head, std::size_t max_body, std::size_t max_headers, int* status);

class GuardedHttpServer : public httplib::Server {
 public:
  explicit GuardedHttpServer(HttpGuardConfig config = {});

  // After bind_to_port: a deeper accept queue than httplib's 5, so that a
  // burst of connections is accepted (and refused or served) rather than
  // left to the clients' SYN retries.
  void widen_backlog();

  // Connections open now from `address` (for tests and /api/stats).
  std::size_t connections_from(const std::string& address) const;

 private:
  bool process_and_close_socket(socket_t sock) override;

  HttpGuardConfig config_;
  mutable std::mutex count_mutex_;
  std::map<std::string, std::size_t> open_by_address_;
};

}  // namespace seabed::web
