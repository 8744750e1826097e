// Covers: web/http_guard.cc
// The server's HTTP side against clients that misbehave on purpose (issue 19,
// items 8 and 10): slowloris connections, oversized URLs and headers, a bad
// Content-Length, invalid UTF-8 in a URL, long input echoed back, server
// paths in browser-facing texts, and what a client dropping mid-stream logs.
// Real sockets on loopback against the real server. Wall-clock bounds here
// are generous (a hang or a queue, not a speed, is what they catch); the
// figures measured on the development machine are in docs/serve.md.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "tests/web/web_test_support.h"

namespace seabed::testing {
namespace {

using Ms = std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

double ms_since(SteadyClock::time_point start) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - start).count();
}

// A TCP connection to 127.0.0.1:port from `source` (any 127.x address is
// loopback on Linux: a second address stands for another client machine).
int connect_from(const char* source, int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in from{};
  from.sin_family = AF_INET;
  inet_pton(AF_INET, source, &from.sin_addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0) {
    ::close(fd);
    return -1;
  }
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

bool send_all(int fd, const std::string& data) {
  std::size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

// Reads until the peer closes or the answer is complete (headers and
// Content-Length bytes), at most timeout_ms.
std::string read_answer(int fd, int timeout_ms) {
  std::string in;
  const auto deadline = SteadyClock::now() + Ms(timeout_ms);
  char buf[8192];
  for (;;) {
    const auto left = std::chrono::duration_cast<Ms>(deadline - SteadyClock::now()).count();
    if (left <= 0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) break;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    in.append(buf, static_cast<std::size_t>(n));
    const std::size_t head_end = in.find("\r\n\r\n");
    if (head_end == std::string::npos) continue;
    std::smatch m;
    const std::string head = in.substr(0, head_end);
    if (std::regex_search(head, m, std::regex("[Cc]ontent-[Ll]ength: *([0-9]+)")) &&
        in.size() >= head_end + 4 + std::stoul(m[1]))
      break;
  }
  return in;
}

int status_of(const std::string& answer) {
  if (answer.rfind("HTTP/1.1 ", 0) != 0 || answer.size() < 12) return 0;
  return std::stoi(answer.substr(9, 3));
}

std::string body_of(const std::string& answer) {
  const std::size_t at = answer.find("\r\n\r\n");
  return at == std::string::npos ? "" : answer.substr(at + 4);
}

// One request on a fresh connection from `source`; the raw answer.
std::string round_trip(int port, const std::string& request, int timeout_ms = 5000, const char* source = "127.0.0.1") {
  const int fd = connect_from(source, port);
  if (fd < 0) return "";
  send_all(fd, request);
  std::string answer = read_answer(fd, timeout_ms * kWaitScale);
  ::close(fd);
  return answer;
}

std::string get_request(const std::string& target, int port, const std::string& extra_headers = "") {
  return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n" + extra_headers +
         "Connection: close\r\n\r\n";
}

long rss_kib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

// Item 8: 300 slowloris connections (a partial request, then one header line
// a second, from one address) must not keep /healthz from anyone else: the
// per-address cap refuses the surplus at once, the workers left answer. Then
// the header timeout (1 s here) frees the held ones, and the attacking
// address itself is served again.
TEST(HttpLimits, HealthzAnswersWhile300SlowlorisConnectionsAreHeld) {
  web::ServeOptions o = loopback_options();
  o.http_header_timeout_ms = 1000;
  LiveServer live(o);
  const int port = live.server->http_port();
  std::vector<int> slow;
  for (int i = 0; i < 300; ++i) {
    const int fd = connect_from("127.0.0.2", port);
    ASSERT_GE(fd, 0) << "connection " << i;
    send_all(fd, "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n");
    slow.push_back(fd);
  }
  std::atomic<bool> done{false};
  std::thread drip([&] {
    int line = 0;
    while (!done) {
      for (int fd : slow) send_all(fd, "X-Slow-" + std::to_string(line) + ": 1\r\n");
      ++line;
      for (int k = 0; k < 10 && !done; ++k) std::this_thread::sleep_for(Ms(100));
    }
  });
  double worst_ms = 0.0;
  for (int probe = 0; probe < 10; ++probe) {
    const auto start = SteadyClock::now();
    const std::string answer = round_trip(port, get_request("/healthz", port), 3000);
    const double took = ms_since(start);
    worst_ms = std::max(worst_ms, took);
    EXPECT_EQ(status_of(answer), 200) << "probe " << probe << " after " << took << " ms: " << answer.substr(0, 200);
    std::this_thread::sleep_for(Ms(100));
  }
  std::printf("/healthz while 300 slowloris connections are held: worst of 10 %.1f ms\n", worst_ms);
  EXPECT_LT(worst_ms, 1000.0 * kWaitScale);

  // The header timeout ends every held connection; the address is served again.
  int closed = 0;
  const auto deadline = deadline_after(10000);
  for (int fd : slow) {
    char buf[512];
    for (;;) {
      const auto left = std::chrono::duration_cast<Ms>(deadline - SteadyClock::now()).count();
      pollfd p{fd, POLLIN, 0};
      if (left <= 0 || ::poll(&p, 1, static_cast<int>(left)) <= 0) break;
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) {
        ++closed;
        break;
      }
    }
  }
  done = true;
  drip.join();
  for (int fd : slow) ::close(fd);
  EXPECT_EQ(closed, 300);
  EXPECT_EQ(status_of(round_trip(port, get_request("/healthz", port), 3000, "127.0.0.2")), 200);
}

// A connection that sends half a request and then nothing gets 408 and is
// closed once the header timeout passes, not held for ever.
TEST(HttpLimits, AnIdleHalfRequestIsAnsweredWith408AndClosedAfterTheHeaderTimeout) {
  web::ServeOptions o = loopback_options();
  o.http_header_timeout_ms = 500;
  LiveServer live(o);
  const int port = live.server->http_port();
  const auto start = SteadyClock::now();
  const std::string answer = round_trip(port, "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n", 5000);
  const double took = ms_since(start);
  EXPECT_EQ(status_of(answer), 408) << answer;
  EXPECT_NE(body_of(answer).find("timeout"), std::string::npos) << answer;
  EXPECT_GE(took, 400.0);
  EXPECT_LT(took, 3000.0 * kWaitScale);
}

// Item 10: a 1 MB URL gets 414 and a 1 MB header 431, at once, and the server
// keeps nothing of them (before: 400 for the header, and the RSS grew by tens
// of MiB).
TEST(HttpLimits, RefusesA1MBUrlWith414AndA1MBHeaderWith431AtOnceKeepingNothing) {
  LiveServer live;
  const int port = live.server->http_port();
  // Built once, before the first figure: the client's own allocations of
  // 1 MB strings in 8 threads would otherwise be most of the growth.
  const std::string big(1 << 20, 'a');
  const std::string url_request = get_request("/api/info?x=" + big, port);
  const std::string header_request = get_request("/api/info", port, "X-Big: " + big + "\r\n");
  // Warm up the workers and the allocator before the first figure.
  for (int i = 0; i < 8; ++i) round_trip(port, get_request("/healthz", port));
  const long before = rss_kib();
  std::atomic<int> url_414{0}, header_431{0};
  double worst_ms = 0.0;
  std::mutex worst_mutex;
  std::vector<std::thread> senders;
  for (int t = 0; t < 8; ++t) {
    senders.emplace_back([&, t] {
      for (int i = 0; i < 5; ++i) {
        const bool url = (i + t) % 2 == 0;
        const std::string& request = url ? url_request : header_request;
        const auto start = SteadyClock::now();
        const std::string answer = round_trip(port, request, 5000);
        const double took = ms_since(start);
        {
          std::lock_guard lock(worst_mutex);
          worst_ms = std::max(worst_ms, took);
        }
        const int status = status_of(answer);
        if (url && status == 414) ++url_414;
        if (!url && status == 431) ++header_431;
        if (url ? status != 414 : status != 431)
          ADD_FAILURE() << (url ? "URL" : "header") << ": " << answer.substr(0, 300);
        else
          EXPECT_NE(body_of(answer).find(url ? "URL" : "header"), std::string::npos) << body_of(answer);
      }
    });
  }
  for (std::thread& s : senders) s.join();
  const long after = rss_kib();
  std::printf("40 requests of 1 MB: worst answer %.1f ms, RSS %ld -> %ld KiB\n", worst_ms, before, after);
  EXPECT_EQ(url_414, 20);
  EXPECT_EQ(header_431, 20);
  EXPECT_LT(worst_ms, 2000.0 * kWaitScale);
  // The server keeps nothing of them: under 8 MiB of growth. Under
  // AddressSanitizer the freed memory stays in its quarantine, among it the
  // 40 request strings of 1 MB this test's own client threads built, so there
  // the bound allows those too (the release build checks the 8 MiB).
#if SEABED_UNDER_ASAN
  constexpr long kClientQuarantineKiB = 40 * 1024;
#else
  constexpr long kClientQuarantineKiB = 0;
#endif
  EXPECT_LT(after - before, 8 * 1024 + kClientQuarantineKiB)
      << "RSS grew from " << before << " to " << after << " KiB";
}

// Item 10: a Content-Length that is no byte count is answered at once with
// 400 naming the header; one over the 64 KiB limit with 413 before the body.
TEST(HttpLimits, AnswersABadContentLengthWith400NamingTheHeaderAndATooLargeOneWith413AtOnce) {
  LiveServer live;
  const int port = live.server->http_port();
  const auto post = [&](const std::string& length) {
    return "POST /api/params HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
           "\r\nContent-Type: application/json\r\nContent-Length: " + length + "\r\n\r\n";
  };
  for (const std::string length : {"-1", "abc", "1e3", "12 34", "99999999999999999999999", ""}) {
    const auto start = SteadyClock::now();
    const std::string answer = round_trip(port, post(length), 5000);
    const double took = ms_since(start);
    EXPECT_EQ(status_of(answer), 400) << "Content-Length: " << length << ": " << answer.substr(0, 300);
    EXPECT_NE(body_of(answer).find("Content-Length"), std::string::npos) << body_of(answer);
    EXPECT_LT(took, 1000.0 * kWaitScale) << "Content-Length: " << length;
  }
  const auto start = SteadyClock::now();
  const std::string answer = round_trip(port, post("70000"), 5000);
  EXPECT_EQ(status_of(answer), 413) << answer.substr(0, 300);
  EXPECT_NE(body_of(answer).find("64 KiB"), std::string::npos) << body_of(answer);
  EXPECT_LT(ms_since(start), 1000.0 * kWaitScale);
  // A good request still goes through, on the same rules.
  const std::string body = R"({"path": "control.contact_threshold_N", "value": 5})";
  const std::string ok = round_trip(port, post(std::to_string(body.size())) + body, 5000);
  EXPECT_EQ(status_of(ok), 200) << ok.substr(0, 300);
}

// Item 10: invalid UTF-8 in a URL is a URL that is not there (before: 500 with
// nlohmann's "invalid UTF-8 byte" exception text).
TEST(HttpLimits, AnswersInvalidUtf8InAUrlWith404) {
  LiveServer live;
  const int port = live.server->http_port();
  for (const std::string target : {"/%FF%FE", "/viewer/%C3%28.js", "/\xff\xfe", "/api/%80"}) {
    const std::string answer = round_trip(port, get_request(target, port));
    EXPECT_EQ(status_of(answer), 404) << target << ": " << answer.substr(0, 300);
    const std::string body = body_of(answer);
    EXPECT_EQ(body.find("json.exception"), std::string::npos) << body;
    const Json parsed = Json::parse(body, nullptr, false);
    ASSERT_FALSE(parsed.is_discarded()) << body;
    EXPECT_NE(parsed.value("error", "").find("not found"), std::string::npos) << body;
  }
}

// Item 10: what a client sent comes back in an error at most 80 characters
// long (then "..."), cut between UTF-8 characters, over HTTP and WebSocket.
TEST(HttpLimits, EchoesAtMost80CharactersOfWhatAClientSentInAnError) {
  LiveServer live;
  const int port = live.server->http_port();
  const std::string long_text(20000, 'x');
  std::string accented;
  for (int i = 0; i < 5000; ++i) accented += "\xc3\xa9";  // é
  // At most 80 bytes and "..." of any one echo, 1000 and "..." in all.
  const auto bounded = [](const std::string& text) {
    std::size_t run = 0;
    for (const char c : text) {
      run = c == ' ' ? 0 : run + 1;
      if (run > 83) return false;
    }
    return text.size() <= 1003;
  };

  const std::string answer = round_trip(port, get_request("/" + std::string(6000, 'y'), port));
  EXPECT_EQ(status_of(answer), 404);
  const std::string not_found = Json::parse(body_of(answer))["error"].get<std::string>();
  EXPECT_TRUE(bounded(not_found)) << not_found.size();
  EXPECT_NE(not_found.find("..."), std::string::npos) << not_found;

  auto http = live.http();
  for (const Json& body : {Json{{"path", "control.contact_threshold_N"}, {"value", long_text}},
                           Json{{"path", "control." + long_text}, {"value", 1}},
                           Json{{"path", accented}, {"value", 1}},
                           Json{{"path", "server.stream_hz"}, {"value", accented}}}) {
    auto res = http.Post("/api/params", body.dump(), "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400);
    const Json parsed = Json::parse(res->body, nullptr, false);
    ASSERT_FALSE(parsed.is_discarded()) << res->body.substr(0, 200);
    EXPECT_TRUE(bounded(parsed.value("error", ""))) << parsed.value("error", "").size() << ": "
                                                     << parsed.value("error", "").substr(0, 200);
  }
  auto res = http.Post(("/api/commands/" + std::string(5000, 'z')).c_str(), "{}", "application/json");
  ASSERT_TRUE(res);
  EXPECT_TRUE(bounded(Json::parse(res->body).value("error", ""))) << res->body.size();

  auto client = connect(live);
  ASSERT_TRUE(client);
  for (const Json& message : {Json{{"type", "set"}, {"path", "control.contact_threshold_N"}, {"value", long_text}},
                              Json{{"type", "set"}, {"path", accented}, {"value", 1}},
                              Json{{"type", "set"}, {"path", "server.time_scale"}, {"value", accented}},
                              Json{{"type", accented}},
                              Json{{"type", "command"}, {"name", long_text}},
                              Json{{"type", "command"}, {"name", "step"}, {"periods", accented}}}) {
    const Json reply = request(*client, message, 5000);
    ASSERT_FALSE(reply.is_null()) << "no answer to " << message.dump().substr(0, 100);
    EXPECT_EQ(reply["type"], "error");
    EXPECT_TRUE(bounded(reply.value("message", ""))) << reply.value("message", "").size() << ": "
                                                      << reply.value("message", "").substr(0, 200);
  }
}

// Item 10: the texts a browser sees carry no server paths, also the page
// that says the viewer is missing (before: "... under /abs/root").
TEST(HttpLimits, BrowserFacingTextsCarryNoServerPaths) {
  const std::filesystem::path root =
      std::filesystem::temp_directory_path() / ("seabed_no_viewer_" + std::to_string(::getpid()));
  std::filesystem::create_directories(root);
  web::ServeOptions o = loopback_options();
  o.root = root;
  o.scenario = std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/scenarios/table_contact.json";
  {
    LiveServer live(o);
    const int port = live.server->http_port();
    const std::string source = std::filesystem::weakly_canonical(SEABED_SOURCE_ROOT).string();
    std::vector<std::string> answers;
    answers.push_back(round_trip(port, get_request("/", port)));
    answers.push_back(round_trip(port, get_request("/viewer/missing.js", port)));
    answers.push_back(round_trip(port, get_request("/robots/../../etc/passwd", port)));
    auto http = live.http();
    auto res = http.Post("/api/params", R"({"path": "control.contact_threshold_N", "value": -1})", "application/json");
    ASSERT_TRUE(res);
    answers.push_back(res->body);
    res = http.Post("/api/commands/load_scenario", R"({"file": "/etc/passwd"})", "application/json");
    ASSERT_TRUE(res);
    answers.push_back(res->body);
    auto client = connect(live);
    ASSERT_TRUE(client);
    answers.push_back(set(*client, "control.contact_hysteresis_N", 9).dump());
    for (const std::string& a : answers) {
      EXPECT_EQ(a.find(root.string()), std::string::npos) << a.substr(0, 400);
      EXPECT_EQ(a.find(source), std::string::npos) << a.substr(0, 400);
      EXPECT_EQ(a.find(std::filesystem::temp_directory_path().string() + "/"), std::string::npos) << a.substr(0, 400);
    }
    EXPECT_EQ(status_of(answers[0]), 404);
  }
  std::filesystem::remove_all(root);
}

// Item 10: a client that drops while the stream writes to it is no fatal
// error: the server logs nothing about it (before: "[fatal] ...
// handle_write_frame error: ..." on stderr, one per dropped client).
TEST(HttpLimits, AClientDroppingMidStreamLogsNothing) {
  char log_name[] = "/tmp/seabed_ws_log_XXXXXX";
  const int log_fd = ::mkstemp(log_name);
  ASSERT_GE(log_fd, 0);
  std::fflush(stderr);
  const int saved = ::dup(2);
  ::dup2(log_fd, 2);
  {
    web::ServeOptions o = loopback_options();
    o.stream_hz = 240;
    LiveServer live(o);
    const int ws_port = live.server->ws_port();
    std::vector<int> clients;
    for (int c = 0; c < 20; ++c) {
      // A small receive buffer, so that the server's writes back up once
      // the client stops reading after the handshake.
      const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
      ASSERT_GE(fd, 0);
      const int small = 2048;
      ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
      sockaddr_in to{};
      to.sin_family = AF_INET;
      to.sin_port = htons(static_cast<std::uint16_t>(ws_port));
      inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
      ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to), 0);
      send_all(fd, "GET / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(ws_port) +
                       "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                       "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n");
      std::string got;
      char buf[256];
      const auto until = deadline_after(5000);
      while (got.find("\r\n\r\n") == std::string::npos && SteadyClock::now() < until) {
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 100) <= 0) continue;
        const ssize_t n = ::recv(fd, buf, 1, 0);
        if (n <= 0) break;
        got.append(buf, static_cast<std::size_t>(n));
      }
      ASSERT_EQ(got.rfind("HTTP/1.1 101", 0), 0u) << got.substr(0, 200);
      clients.push_back(fd);
    }
    // The stream backs up behind the unread buffers; then each client resets
    // (SO_LINGER 0) with data unread, under writes that are still pending.
    std::this_thread::sleep_for(Ms(1000));
    for (int fd : clients) {
      linger l{1, 0};
      ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &l, sizeof l);
      ::close(fd);
      std::this_thread::sleep_for(Ms(20));
    }
    std::this_thread::sleep_for(Ms(500));
  }
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::ifstream in(log_name);
  const std::string log((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ::close(log_fd);
  std::remove(log_name);
  EXPECT_EQ(log.find("[fatal]"), std::string::npos) << log.substr(0, 1000);
  EXPECT_EQ(log.find("handle_write_frame"), std::string::npos) << log.substr(0, 1000);
}

}  // namespace
}  // namespace seabed::testing
