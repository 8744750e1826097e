#pragma once
// The token of `seabed serve --token T` (docs/protocol.md, "Access"): where
// a request may carry it and how it is compared, for the HTTP side
// (web/http_routes.cc) and the WebSocket handshake (web/ws_endpoint.cc)
// alike. Plain C++17, as ws_endpoint.cc is.

#include <string>

namespace seabed::web {

// The value of the seabed_token cookie in a Cookie header ("" when none):
// the first `seabed_token=` at the start or after "; ".
std::string cookie_token(const std::string& cookie_header);

// The ?token= of a request target ("/path?a=1&token=T"), decoded; "" when none.
std::string query_token(const std::string& target);

// Which of the ways a request carried `expected` (never empty). HTTP takes
// all three; the WebSocket handshake passes no Authorization header.
struct TokenSeen {
  bool by_header = false;                // Authorization: Bearer T
  bool by_query = false;                 // ?token=T
  bool by_cookie = false;                // Cookie: seabed_token=T
  bool any() const { return by_header || by_query || by_cookie; }
};
TokenSeen check_token(const std::string& expected, const std::string& authorization_header,
                      const std::string& query_value, const std::string& cookie_header);

// The Set-Cookie value that carries the token on after a first ?token=T.
std::string token_cookie(const std::string& token);

}  // namespace seabed::web
