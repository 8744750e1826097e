// HTTP: the pre-routing checks (rate, Host/Origin, Content-Type, token) and
// the routes of docs/protocol.md.

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <future>
#include <optional>
#include <variant>

#include "description/input_error.h"
#include "description/user_file.h"
#include "web/auth.h"
#include "web/requests.h"

// Last (it brings httplib).
#include "web/server_impl.h"

namespace seabed::web {

namespace {

// Size of the per-address HTTP rate table from which idle entries are dropped.
constexpr std::size_t kRateTablePruneAt = 256;

}  // namespace

void Server::Impl::json_response(httplib::Response& res, int status, const Json& body) {
  res.status = status;
  res.set_content(to_text(body), "application/json");
}

void Server::Impl::error_response(httplib::Response& res, int status, const std::string& message) {
  json_response(res, status, {{"error", for_clients(message)}});
}

Json Server::Impl::call(std::function<void(Reply)> job) {
  auto promise = std::make_shared<std::promise<Json>>();
  std::future<Json> answer = promise->get_future();
  auto once = std::make_shared<std::once_flag>();
  run_on_worker([job, promise, once] {
    job([promise, once](const Json& r) { std::call_once(*once, [&] { promise->set_value(r); }); });
  });
  if (answer.wait_for(std::chrono::seconds(10)) != std::future_status::ready)
    return refused("the simulation did not apply the request within 10 s");
  return answer.get();
}

bool Server::Impl::parse_body(const httplib::Request& req, httplib::Response& res, Json* body) {
  std::variant<Refusal, Json> parsed = parse_request_body(req.body);
  if (const Refusal* why = std::get_if<Refusal>(&parsed)) {
    error_response(res, 400, why->message);
    return false;
  }
  *body = std::move(std::get<Json>(parsed));
  return true;
}

void Server::Impl::serve_file(const fs::path& f, httplib::Response& res) {
  std::shared_ptr<std::string> content;
  try {
    content = std::make_shared<std::string>(read_user_text_file(f, "", kMaxServedFileBytes));
  } catch (const InputError& e) {
    std::fprintf(stderr, "seabed serve: cannot serve %s: %s\n", f.string().c_str(), e.problem().c_str());
    return error_response(res, 404, "cannot read the file: " + e.problem());
  }
  res.status = 200;
  res.set_header("Cache-Control", "no-cache");
  res.set_content_provider(content->size(), mime_type(f),
                           [content](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             sink.write(content->data() + offset, length);
                             return true;
                           });
}

void Server::Impl::setup_http() {
  http.set_payload_max_length(kMaxBodyBytes);
  http.set_keep_alive_max_count(100);
  http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    {
      std::lock_guard lock(http_rate_mutex);
      // A bucket idle for a second is full again: the same as a fresh one.
      // Drop those once the table grows, so that many addresses over a long
      // run (with --bind) do not pile up.
      const Clock::time_point now = rate_now();
      if (http_rate.size() >= kRateTablePruneAt) {
        std::erase_if(http_rate, [now](const auto& item) {
          return now - item.second.last > std::chrono::seconds(1);
        });
      }
      const auto [entry, fresh] = http_rate.try_emplace(req.remote_addr);
      RateBucket& bucket = entry->second;
      if (fresh) bucket.fill(options.rate_limit_per_s, now);
      if (!bucket.take(options.rate_limit_per_s, now)) {
        error_response(res, 429, "rate limit: at most " + std::to_string(options.rate_limit_per_s) +
                                     " requests per second per address");
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    // Same origin (web/origin_policy.h), before the token: a foreign page
    // is told it is foreign, whatever it guessed.
    const std::string host = req.get_header_value("Host");
    if (const std::string why = origin_policy.check_host(host, false); !why.empty()) {
      error_response(res, 403, "refused: " + why);
      return httplib::Server::HandlerResponse::Handled;
    }
    if (changes_state(req.method)) {
      if (const std::string why = origin_policy.check_origin(req.get_header_value("Origin"), host); !why.empty()) {
        error_response(res, 403, "refused: " + why);
        return httplib::Server::HandlerResponse::Handled;
      }
      // A form or a text/plain fetch is what a cross-site page can send
      // without asking: a request that changes state is JSON or empty.
      const std::string type = media_type(req.get_header_value("Content-Type"));
      if (type != "application/json" && !(type.empty() && req.body.empty())) {
        error_response(res, 415,
                       "expected Content-Type: application/json for " + req.method + " (got " +
                           (type.empty() ? std::string("none") : "\"" + type.substr(0, 80) + "\"") + ")");
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    if (options.token.empty()) return httplib::Server::HandlerResponse::Unhandled;
    const TokenSeen token = check_token(options.token, req.get_header_value("Authorization"),
                                        req.has_param("token") ? req.get_param_value("token") : "",
                                        req.get_header_value("Cookie"));
    if (!token.any()) {
      error_response(res, 401,
                     "missing or wrong token: send Authorization: Bearer T or ?token=T (seabed serve --token)");
      return httplib::Server::HandlerResponse::Handled;
    }
    // The viewer's own files and modules are fetched without the query:
    // the first page carries it, the cookie carries it on.
    if (token.by_query && !token.by_cookie) res.set_header("Set-Cookie", token_cookie(options.token));
    return httplib::Server::HandlerResponse::Unhandled;
  });
  http.set_exception_handler([](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
    // A bug of ours: the client is told no more than that (the text may
    // name our files or repeat its input); the log says what it was.
    std::string what = "unknown exception";
    try {
      std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    std::fprintf(stderr, "seabed serve: internal error answering %s %s: %s\n", req.method.c_str(),
                 clip_echo(req.path).c_str(), bound_echoes(what).c_str());
    error_response(res, 500, "internal error answering " + req.method + " " + clip_echo(req.path));
  });
  http.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    if (res.status == 404) error_response(res, 404, "not found: " + clip_echo(req.path));
    else if (res.status == 413) error_response(res, 413, "request body larger than 64 KiB");
    else error_response(res, res.status, "request refused");
  });

  http.Get("/healthz", [this](const httplib::Request&, httplib::Response& res) {
    json_response(res, 200, {{"status", "ok"}, {"sim_time_s", runner ? runner->time_s() : 0.0}});
  });
  http.Get("/api/info", [this](const httplib::Request& req, httplib::Response& res) {
    std::string host = req.get_header_value("Host");
    if (host.empty()) host = options.bind_address;
    if (host.front() == '[') host = host.substr(0, host.find(']') + 1);
    else host = host.substr(0, host.find(':'));
    json_response(res, 200, info(host));
  });
  http.Get("/api/params", [this](const httplib::Request&, httplib::Response& res) {
    json_response(res, 200, {{"params", params_now()}});
  });
  http.Post("/api/params", [this](const httplib::Request& req, httplib::Response& res) {
    Json body;
    if (!parse_body(req, res, &body)) return;
    std::variant<Refusal, Json> shaped = params_changes(body);
    if (const Refusal* why = std::get_if<Refusal>(&shaped)) return error_response(res, 400, why->message);
    Json changes = std::move(std::get<Json>(shaped));
    const Json r = call([this, changes](Reply reply) { set_params(changes, reply); });
    if (!r.value("ok", false)) return error_response(res, 400, r.value("message", ""));
    json_response(res, 200, {{"applied", r["applied"]}, {"reset", r["reset"]}});
  });
  http.Post(R"(/api/commands/([A-Za-z_]+))", [this](const httplib::Request& req, httplib::Response& res) {
    Json body;
    if (!parse_body(req, res, &body)) return;
    const std::string name = req.matches[1];
    const Json r = call([this, name, body](Reply reply) { command(name, body, reply); });
    if (!r.value("ok", false)) return error_response(res, 400, r.value("message", ""));
    json_response(res, 200, r);
  });
  http.Get("/api/stats", [this](const httplib::Request&, httplib::Response& res) {
    json_response(res, 200, stats());
  });
  http.Get("/api/scenarios", [this](const httplib::Request&, httplib::Response& res) {
    json_response(res, 200, {{"scenarios", scenarios}});
  });
  http.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
    if (replay) return error_response(res, 404, "no live state: the server is replaying");
    std::lock_guard lock(state_mutex);
    if (latest_state.empty()) return error_response(res, 503, "no state yet: the simulation is starting");
    res.set_content(latest_state, "application/json");
  });
  http.Get("/api/recording.csv", [this](const httplib::Request&, httplib::Response& res) {
    if (replay) return error_response(res, 404, "no recording: the server is replaying (see /api/replay/)");
    res.set_content(runner->recording_csv(), "text/csv; charset=utf-8");
  });
  http.Get(R"(/api/replay/(timeseries\.csv|metrics\.json))",
           [this](const httplib::Request& req, httplib::Response& res) {
             if (!replay) return error_response(res, 404, "not replaying: start seabed serve --replay DIR");
             serve_file(options.replay_dir / std::string(req.matches[1]), res);
           });
  http.Get("/", [this](const httplib::Request&, httplib::Response& res) {
    const fs::path index = files.viewer_folder() / "index.html";
    std::error_code ec;
    if (fs::is_regular_file(index, ec)) return serve_file(index, res);
    res.status = 404;
    res.set_content(
        "<!doctype html><meta charset=utf-8><title>seabed serve</title>"
        "<p>The viewer is not installed here (no web/viewer/index.html under the server's --root). "
        "The API is up: <a href=/api/info>/api/info</a>.</p>",
        "text/html; charset=utf-8");
  });
  http.Get(R"(/(viewer|vendor|robots)/.*)", [this](const httplib::Request& req, httplib::Response& res) {
    const std::optional<fs::path> f = files.resolve(req.path);
    if (!f) return error_response(res, 404, "not found: " + clip_echo(req.path));
    serve_file(*f, res);
  });
}

}  // namespace seabed::web
