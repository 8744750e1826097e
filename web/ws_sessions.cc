// WebSocket clients, on the I/O thread: open, close and the messages, checked
// for rate, JSON and envelope, then queued for the control worker.

#include <variant>

#include "web/messages.h"
#include "web/overloaded.h"
#include "web/requests.h"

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
      send_to(client, error_message(message_id(text), "rate limit: at most " + std::to_string(options.rate_limit_per_s) +
                                                          " messages per second per client; this one was not applied"));
      return;
    }
  }
  const WsRequest request = classify_ws_message(text);
  const Json id = request.id;
  std::visit(Overloaded{
                 [&](const Refusal& why) { send_to(client, error_message(id, why.message)); },
                 [&](const SetMessage& set) {
                   const std::string path = set.path;
                   Json changes = {{path, set.value}};
                   run_on_worker([this, client, id, path, changes] {
                     set_params(changes, [this, client, id, path](const Json& r) {
                       if (!r.value("ok", false)) return send_to(client, error_message(id, r.value("message", "")));
                       send_to(client, {{"type", "ack"}, {"id", id}, {"path", path}, {"value", r["applied"][path]},
                                        {"reset", r["reset"]}});
                     });
                   });
                 },
                 [&](const CommandMessage& command_message) {
                   const std::string name = command_message.name;
                   const Json args = command_message.args;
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
                 },
             },
             request.body);
}

}  // namespace seabed::web
