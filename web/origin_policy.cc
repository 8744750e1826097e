#include "web/origin_policy.h"

#include <algorithm>
#include <cctype>
#include <utility>

namespace seabed::web {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool is_digits(const std::string& s) {
  return !s.empty() && s.size() <= 5 && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// "name:port", "[v6]:port", "name" (port `default_port`); false if malformed.
bool split_host_port(const std::string& text, int default_port, std::string* name, int* port) {
  std::string rest;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos) return false;
    *name = lower(text.substr(0, close + 1));
    rest = text.substr(close + 1);
  } else {
    const auto colon = text.find(':');
    *name = lower(text.substr(0, colon));
    rest = colon == std::string::npos ? "" : text.substr(colon);
  }
  if (name->empty()) return false;
  if (rest.empty()) {
    *port = default_port;
    return true;
  }
  if (rest.front() != ':' || !is_digits(rest.substr(1))) return false;
  *port = std::stoi(rest.substr(1));
  return true;
}

// Shown in refusals: long or odd headers are not echoed whole.
std::string shown(const std::string& header) {
  std::string s;
  for (const char c : header.substr(0, 100)) s += (c >= 0x20 && c < 0x7f) ? c : '?';
  return header.size() > 100 ? s + "..." : s;
}

}  // namespace

OriginPolicy::OriginPolicy(std::string bind_address, std::vector<std::string> allowed_origins) {
  bind_address = lower(std::move(bind_address));
  if (bind_address.size() > 2 && bind_address.front() == '[' && bind_address.back() == ']')
    bind_address = bind_address.substr(1, bind_address.size() - 2);
  wildcard_ = bind_address.empty() || bind_address == "0.0.0.0" || bind_address == "::";
  names_ = {"127.0.0.1", "localhost", "[::1]"};
  if (!wildcard_) names_.push_back(bind_address.find(':') != std::string::npos ? "[" + bind_address + "]" : bind_address);
  for (const std::string& o : allowed_origins) {
    const std::string n = normalise_origin(o);
    if (n.empty()) continue;
    allowed_origins_.push_back(n);
    std::string name;
    int port = 0;
    split_host_port(n.substr(n.find("://") + 3), 0, &name, &port);
    allowed_names_.push_back(name);
  }
}

void OriginPolicy::set_ports(int http_port, int ws_port) {
  http_port_ = http_port;
  ws_port_ = ws_port;
}

std::string OriginPolicy::normalise_origin(const std::string& origin) {
  const std::string o = lower(origin);
  const auto scheme_end = o.find("://");
  if (scheme_end == std::string::npos) return "";
  const std::string scheme = o.substr(0, scheme_end);
  if (scheme != "http" && scheme != "https") return "";
  std::string host = o.substr(scheme_end + 3);
  if (!host.empty() && host.back() == '/') host.pop_back();
  std::string name;
  int port = 0;
  if (host.find_first_of("/?#@ ") != std::string::npos || !split_host_port(host, 0, &name, &port)) return "";
  return scheme + "://" + host;
}

std::string OriginPolicy::check_host(const std::string& host, bool websocket) const {
  if (host.empty() || wildcard_) return "";
  const int expected = websocket ? ws_port_ : http_port_;
  std::string name;
  int port = 0;
  if (split_host_port(host, 80, &name, &port)) {
    if (port == expected && std::find(names_.begin(), names_.end(), name) != names_.end()) return "";
    // Behind a proxy the port may be any.
    if (std::find(allowed_names_.begin(), allowed_names_.end(), name) != allowed_names_.end()) return "";
  }
  return "Host \"" + shown(host) + "\" is not this server's: expected 127.0.0.1, localhost or [::1]" +
         (names_.size() > 3 ? " or " + names_.back() : "") + " with port " + std::to_string(expected) +
         " (a page that renamed itself to this address, DNS rebinding, is refused; "
         "seabed serve --allow-origin adds a name)";
}

std::string OriginPolicy::check_origin(const std::string& origin, const std::string& host) const {
  if (origin.empty()) return "";
  const std::string refused = "Origin \"" + shown(origin) +
                              "\" is not this server's viewer: a page of another site may not drive the arm "
                              "(seabed serve --allow-origin ORIGIN allows one)";
  const std::string o = normalise_origin(origin);
  if (o.empty()) return refused;
  if (std::find(allowed_origins_.begin(), allowed_origins_.end(), o) != allowed_origins_.end()) return "";
  if (o.rfind("http://", 0) != 0) return refused;
  std::string name;
  int port = 0;
  if (!split_host_port(o.substr(7), 80, &name, &port) || port != http_port_) return refused;
  if (std::find(names_.begin(), names_.end(), name) != names_.end()) return "";
  // A wildcard bind: the page must come from the name this request came to.
  std::string host_name;
  int host_port = 0;
  if (wildcard_ && split_host_port(host, 80, &host_name, &host_port) && host_name == name) return "";
  return refused;
}

}  // namespace seabed::web
