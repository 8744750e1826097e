#pragma once
// Same-origin protection of `seabed serve` (docs/serve.md, "Which pages may
// drive the arm"). A web page the user visits can send requests to the
// loopback server: a cross-site POST (a form or a text/plain fetch needs no
// CORS preflight) or a WebSocket (which has no same-origin rule at all), and,
// after DNS rebinding, any request under its own host name. So:
//  - Host must name this server: 127.0.0.1, localhost or [::1], the --bind
//    address, or the host of an --allow-origin, with the port of the side
//    (HTTP or WebSocket) it came to. A wildcard bind (0.0.0.0, ::) takes any
//    Host: the server is meant to be reached by names it cannot know, and it
//    needs --token there.
//  - Origin, when a request has one (browsers send it on every cross-site
//    POST and every WebSocket handshake; curl and scripts send none), must be
//    the viewer's own: http://NAME:HTTP_PORT for one of those names (with a
//    wildcard bind, the name the request's Host gives), or one of the
//    --allow-origin list. The WebSocket's Origin is the page's, so it carries
//    the HTTP port, not the WebSocket's.

#include <atomic>
#include <string>
#include <vector>

namespace seabed::web {

class OriginPolicy {
 public:
  // `allowed_origins`: as --allow-origin takes them (scheme://host[:port]).
  OriginPolicy(std::string bind_address, std::vector<std::string> allowed_origins);

  // The ports once bound; requests before that are refused.
  void set_ports(int http_port, int ws_port);

  // Empty when a request with this Host header (empty: none) to the HTTP side
  // (or, with `websocket`, the WebSocket side) may go on; else why not.
  std::string check_host(const std::string& host, bool websocket) const;
  // Empty when a request with this Origin header (empty: none) and Host may
  // go on; else why not.
  std::string check_origin(const std::string& origin, const std::string& host) const;

  // An --allow-origin value in the form kept for comparison
  // ("http://lab.example:8080"), or empty when it is not scheme://host[:port].
  static std::string normalise_origin(const std::string& origin);

 private:
  bool wildcard_;
  std::vector<std::string> names_;            // host names without port, lower case, IPv6 in brackets
  std::vector<std::string> allowed_origins_;  // normalised
  std::vector<std::string> allowed_names_;    // their host names
  std::atomic<int> http_port_{-1};  // set once bound, read by the I/O threads
  std::atomic<int> ws_port_{-1};
};

}  // namespace seabed::web
