// Built as C++17, in seabed_ws: see auth.h.
#include "web/auth.h"

#include <httplib.h>

namespace seabed::web {

std::string cookie_token(const std::string& header) {
  const std::string key = "seabed_token=";
  for (std::size_t at = header.find(key); at != std::string::npos; at = header.find(key, at + 1)) {
    if (at != 0 && header[at - 1] != ' ' && header[at - 1] != ';') continue;
    const std::size_t start = at + key.size();
    const std::size_t end = header.find(';', start);
    return header.substr(start, end == std::string::npos ? std::string::npos : end - start);
  }
  return "";
}

std::string query_token(const std::string& target) {
  const auto question = target.find('?');
  if (question == std::string::npos) return "";
  httplib::Params params;
  httplib::detail::parse_query_text(target.substr(question + 1), params);
  const auto it = params.find("token");
  return it == params.end() ? "" : it->second;
}

TokenSeen check_token(const std::string& expected, const std::string& authorization_header,
                      const std::string& query_value, const std::string& cookie_header) {
  TokenSeen seen;
  if (expected.empty()) return seen;
  seen.by_header = authorization_header == "Bearer " + expected;
  seen.by_query = query_value == expected;
  seen.by_cookie = cookie_token(cookie_header) == expected;
  return seen;
}

std::string token_cookie(const std::string& token) {
  return "seabed_token=" + token + "; Path=/; HttpOnly; SameSite=Strict";
}

}  // namespace seabed::web
