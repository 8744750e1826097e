// The control worker: sets and commands in arrival order, validated with the
// scenario loader, built into SimCommands for the simulation thread.

#include <cstdio>
#include <variant>

#include "app/scenario_loader.h"
#include "description/input_error.h"
#include "web/controller_name.h"
#include "web/overloaded.h"
#include "web/requests.h"

// Last (it brings httplib).
#include "web/server_impl.h"

namespace seabed::web {

void Server::Impl::run_on_worker(std::function<void()> job) {
  {
    std::lock_guard lock(worker_mutex);
    worker_queue.push_back(std::move(job));
  }
  worker_cv.notify_all();
}

void Server::Impl::worker_loop() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock lock(worker_mutex);
      worker_cv.wait(lock, [this] { return stopping || !worker_queue.empty(); });
      if (stopping) return;
      job = std::move(worker_queue.front());
      worker_queue.pop_front();
    }
    try {
      job();
    } catch (const std::exception& e) {
      // A bug of ours, not bad input (that is answered inside the job):
      // keep serving, say what happened.
      std::fprintf(stderr, "seabed serve: internal error in the control worker: %s\n", bound_echoes(e.what()).c_str());
    }
  }
}

LiveWorlds Server::Impl::build_worlds(const Scenario& s, const fs::path& f, const std::vector<std::string>& o,
                                      bool with_compare) {
  LiveWorlds w;
  w.main = make_live_session(s);
  if (with_compare) {
    std::vector<std::string> other = o;
    other.push_back(std::string("control.controller=") +
                    seabed::to_string(other_controller(s.controller.kind)));
    w.compare = make_live_session(load_scenario(f, other));
  }
  w.scene = describe_scene(*w.main, o, ++generation);
  return w;
}

void Server::Impl::set_params(const Json& changes, Reply reply) {
  if (replay) return reply(refused(replay_refusal()));
  const std::variant<Refusal, ParamChanges> classified = classify_params(changes);
  if (const Refusal* why = std::get_if<Refusal>(&classified)) return reply(refused(why->message));
  const ParamChanges& set = std::get<ParamChanges>(classified);
  std::unique_lock lock(config_mutex);
  std::vector<std::string> next = overrides;
  for (const std::string& path : set.scenario_paths) set_override(&next, path, changes[path]);
  Scenario validated = scenario;
  if (!set.scenario_paths.empty()) {
    try {
      validated = load_scenario(file, next);
    } catch (const InputError& e) {
      return reply(refused(e.what()));
    }
  }
  LiveWorlds worlds;
  if (set.reset) {
    try {
      worlds = build_worlds(validated, file, next, compare);
    } catch (const InputError& e) {
      return reply(refused(e.what()));
    }
  }
  scenario = validated;
  overrides = next;
  if (set.time_scale > 0) server_params.time_scale = set.time_scale;
  if (set.stream_hz > 0) server_params.stream_hz = set.stream_hz;
  const Json document = params_document(scenario, server_params);
  Json applied = Json::object();
  for (const auto& [path, value] : changes.items()) {
    const Json as_applied = lookup_param(document, path);
    applied[path] = as_applied.is_null() ? value : as_applied;
  }
  lock.unlock();

  if (set.stream_hz > 0) stream_hz = set.stream_hz;
  const Json done_message = {{"ok", true}, {"applied", applied}, {"reset", set.reset}};
  auto finish = [this, reply, done_message, applied, document](const Json& result) {
    if (!result.value("ok", false)) return reply(result);
    broadcast({{"type", "params"}, {"params", document}, {"changed", applied}});
    reply(done_message);
  };
  if (set.time_scale > 0) {
    SimCommand c{SimCommand::TimeScale{set.time_scale}, nullptr};
    if (set.scenario_paths.empty()) c.done = finish;
    runner->submit(std::move(c));
  }
  if (set.reset) {
    runner->submit({SimCommand::Replace{std::move(worlds), "reset"}, finish});
  } else if (!set.scenario_paths.empty()) {
    runner->submit({SimCommand::LiveParams{validated.supervisor, validated.controller.gains}, finish});
  } else if (set.time_scale <= 0) {
    finish({{"ok", true}});  // only the stream rate, which is the server's own
  }
}

void Server::Impl::command(const std::string& name, const Json& args, Reply reply) {
  if (replay) return reply(refused(replay_refusal()));
  const std::variant<Refusal, Command> parsed = parse_command(name, args, *runner->scene(), scenario_files);
  if (const Refusal* why = std::get_if<Refusal>(&parsed)) return reply(refused(why->message));
  const Command& command = std::get<Command>(parsed);
  // The commands that rebuild the worlds, on this thread, from the current
  // parameters (load_scenario: from the file alone; compare: with the
  // compare world on or off).
  const auto rebuild = [&](const LoadScenarioCommand* load, const CompareCommand* compare_command) {
    std::lock_guard lock(config_mutex);
    Scenario s = scenario;
    fs::path f = file;
    std::vector<std::string> o = overrides;
    bool compare_next = compare;
    SimCommand::Replace replace{{}, "reset"};
    if (load) {
      f = root / load->file;
      o.clear();
      try {
        s = load_scenario(f, o);
      } catch (const InputError& e) {
        return reply(refused(e.what()));
      }
      replace.event = "scenario_loaded";
    }
    if (compare_command) compare_next = compare_command->on;
    try {
      replace.worlds = build_worlds(s, f, o, compare_next);
    } catch (const InputError& e) {
      return reply(refused(e.what()));
    }
    scenario = s;
    file = f;
    overrides = o;
    compare = compare_next;
    Reply done = reply;
    if (compare_command) {
      const Json other = compare_next ? Json(seabed::to_string(other_controller(s.controller.kind))) : Json(nullptr);
      done = [reply, other](const Json& result) {
        Json r = result;
        r["compare"] = other;
        r["reset"] = true;
        reply(r);
      };
    }
    runner->submit({std::move(replace), std::move(done)});
  };
  std::visit(Overloaded{
                 [&](const PauseCommand&) { runner->submit({SimCommand::Pause{}, reply}); },
                 [&](const ResumeCommand&) { runner->submit({SimCommand::Resume{}, reply}); },
                 [&](const StepCommand& c) { runner->submit({SimCommand::Step{c.periods}, reply}); },
                 [&](const ResetCommand&) { rebuild(nullptr, nullptr); },
                 [&](const LoadScenarioCommand& c) { rebuild(&c, nullptr); },
                 [&](const CompareCommand& c) { rebuild(nullptr, &c); },
                 [&](const PushCommand& c) {
                   runner->submit({SimCommand::Push{c.body, c.force_N, c.point_m}, reply});
                 },
                 [&](const PushEndCommand&) { runner->submit({SimCommand::PushEnd{}, reply}); },
                 [&](const RecordStartCommand&) { runner->submit({SimCommand::RecordStart{}, reply}); },
                 [&](const RecordStopCommand&) { runner->submit({SimCommand::RecordStop{}, reply}); },
             },
             command);
}

}  // namespace seabed::web
