// WebSocket clients, on the I/O thread: open, close and the messages, checked
// for rate, JSON and envelope, then queued for the control worker.

#include "description/json_input.h"
#include "web/messages.h"

// Last (it brings httplib).
#include "web/server_impl.h"

namespace seabed::web {

void Server::Impl::on_open(ClientId id) {
  bool first = false;
  {
    std::lock_guard lock(clients_mutex);
    clients[id].bucket.fill(options.rate_limit_per_s, rate_now());
    first = clients.size() == 1;
  }
  post({id, "", true});
  // The first browser sees the run from its start (--no-restart-on-connect
  // keeps it going): a reset, as the command, off the simulation thread.
  if (first && options.restart_on_connect && !replay && runner->time_s() > 0.0)
    run_on_worker([this] { command("reset", Json::object(), [](const Json&) {}); });
}

void Server::Impl::on_close(ClientId id) {
  std::lock_guard lock(clients_mutex);
  clients.erase(id);
}

void Server::Impl::send_to(ClientId id, const Json& message) { post({id, to_text(message), false}); }

void Server::Impl::on_message(ClientId client, const std::string& text) {
  {
    std::lock_guard lock(clients_mutex);
    const auto it = clients.find(client);
    if (it == clients.end()) return;
    if (!it->second.bucket.take(options.rate_limit_per_s, rate_now())) {
      Json id = nullptr;
      try {
        const Json m = parse_json_input<Json>(text, /*comments=*/false);
        if (m.is_object() && m.contains("id")) id = m["id"];
      } catch (const JsonInputError&) {
      }
      send_to(client, error_message(id, "rate limit: at most " + std::to_string(options.rate_limit_per_s) +
                                            " messages per second per client; this one was not applied"));
      return;
    }
  }
  Json m;
  try {
    m = parse_json_input<Json>(text, /*comments=*/false);
  } catch (const JsonInputError& e) {
    send_to(client, error_message(nullptr, "malformed JSON (" + e.message() +
                                               "): expected one JSON object with a \"type\""));
    return;
  }
  if (!m.is_object()) {
    send_to(client, error_message(nullptr, "expected a JSON object with a \"type\", got " + describe(m)));
    return;
  }
  const Json id = m.contains("id") ? m["id"] : Json(nullptr);
  if (!m.contains("type") || !m["type"].is_string()) {
    send_to(client, error_message(id, "\"type\": expected \"set\" or \"command\""));
    return;
  }
  const std::string type = m["type"].get<std::string>();
  if (type == "set") {
    if (!m.contains("path") || !m["path"].is_string()) {
      send_to(client, error_message(id, "set: \"path\": expected a parameter path, e.g. control.contact_threshold_N"));
      return;
    }
    if (!m.contains("value")) {
      send_to(client, error_message(id, "set: \"value\": missing"));
      return;
    }
    const std::string path = m["path"].get<std::string>();
    Json changes = {{path, m["value"]}};
    run_on_worker([this, client, id, path, changes] {
      set_params(changes, [this, client, id, path](const Json& r) {
        if (!r.value("ok", false)) return send_to(client, error_message(id, r.value("message", "")));
        send_to(client, {{"type", "ack"}, {"id", id}, {"path", path}, {"value", r["applied"][path]},
                         {"reset", r["reset"]}});
      });
    });
    return;
  }
  if (type == "command") {
    if (!m.contains("name") || !m["name"].is_string()) {
      send_to(client, error_message(id, std::string("command: \"name\": expected one of ") + kCommandNames));
      return;
    }
    const std::string name = m["name"].get<std::string>();
    Json args = m;
    for (const char* key : {"type", "id", "name"}) args.erase(key);
    run_on_worker([this, client, id, name, args] {
      command(name, args, [this, client, id, name](const Json& r) {
        if (!r.value("ok", false)) return send_to(client, error_message(id, r.value("message", "")));
        Json ack = r;
        ack.erase("ok");
        ack["type"] = "ack";
        ack["id"] = id;
        ack["name"] = name;
        send_to(client, ack);
      });
    });
    return;
  }
  send_to(client, error_message(id, "\"type\": unknown message type \"" + clip_echo(type) +
                                        "\": expected \"set\" or \"command\""));
}

}  // namespace seabed::web
