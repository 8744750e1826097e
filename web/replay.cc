// Replay mode (--replay DIR): the recorded run's scene.

#include "app/scenario_loader.h"

// Last (it brings httplib).
#include "web/server_impl.h"

namespace seabed::web {

void Server::Impl::load_replay_scene() {
  const std::string name = replay_metrics.value("scenario", "");
  std::string found;
  for (const Json& s : scenarios) {
    if (s["name"] != name) continue;
    if (!found.empty()) return;  // ambiguous: draw no scene rather than a wrong one
    found = s["file"].get<std::string>();
  }
  if (found.empty()) return;
  const Scenario s = load_scenario(root / found);
  const std::unique_ptr<Session> session = make_live_session(s);
  replay_scene = describe_scene(*session, {}, 0);
  replay_scene_file = fs::path(found).filename().string();
}

std::string Server::Impl::replay_refusal() const {
  return "the server is replaying the recorded run " + fs::path(options.replay_dir).lexically_normal().filename().string() +
         ": sets and commands are refused (start seabed serve without --replay for a live run)";
}

}  // namespace seabed::web
