#include "web/params.h"

#include <cctype>
#include <cstdint>
#include <optional>

#include "app/live_params.h"
#include "app/scenario.h"
#include "app/text_format.h"

namespace seabed::web {
namespace {

// "a.b.3" -> "a.b"; anything else unchanged.
std::string without_index(const std::string& path) {
  const auto dot = path.rfind('.');
  if (dot == std::string::npos || dot + 1 == path.size()) return path;
  for (std::size_t i = dot + 1; i < path.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(path[i]))) return path;
  return path.substr(0, dot);
}

nlohmann::json per_joint(const JointVector& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

}  // namespace

ParamKind param_kind(const std::string& path) {
  if (path.rfind("server.", 0) == 0) return ParamKind::kServer;
  const std::string base = without_index(path);
  for (const char* live : kLiveSupervisorPaths)
    if (base == live) return ParamKind::kLive;
  for (const LiveGain& gain : kLiveGains)
    if (base == gain.path) return ParamKind::kLive;
  return ParamKind::kReset;
}

nlohmann::json params_document(const Scenario& s, const ServerParams& server) {
  const SupervisorParams& p = s.supervisor;
  const ControllerGains& g = s.controller.gains;
  const ModelErrors& e = s.controller.model_errors;
  nlohmann::json d = nlohmann::json::object();
  d["control.contact_threshold_N"] = p.contact_threshold_N;
  d["control.contact_hysteresis_N"] = p.hysteresis_N;
  d["control.contact_min_dwell_s"] = p.min_dwell_s;
  d["control.contact_release_distance_m"] = p.release_distance_m;
  d["control.contact_release_blend_s"] = p.release_blend_s;
  d["control.contact_mode"] = p.enabled;
  d["control.contact_hold_friction"] = p.hold_friction;
  d["control.detector.kind"] = to_string(p.detector);
  d["control.detector.joint_contact_threshold_Nm"] = per_joint(p.joint_contact_threshold_Nm);
  d["control.detector.joint_collision_threshold_Nm"] = per_joint(p.joint_collision_threshold_Nm);
  d["control.detector.joint_fallback"] = p.joint_fallback;
  d["control.detector.highpass_time_constant_s"] = p.highpass_time_constant_s;
  d["control.detector.adaptive_speed_gain_Ns_per_m"] = p.adaptive_speed_gain_Ns_per_m;
  d["control.reaction.kind"] = to_string(p.reaction);
  d["control.reaction.retreat_distance_m"] = p.retreat_distance_m;
  d["control.reaction.retreat_time_s"] = p.retreat_time_s;
  d["control.reaction.hold_give_way_m"] = p.hold_give_way_m;
  for (const LiveGain& gain : kLiveGains)
    d[gain.path] = gain.per_joint != nullptr ? per_joint(g.*gain.per_joint) : nlohmann::json(g.*gain.scalar);
  d["server.time_scale"] = server.time_scale;
  d["server.stream_hz"] = server.stream_hz;
  d["control.controller"] = seabed::to_string(s.controller.kind);
  d["control.friction_compensation"] = to_string(s.controller.friction_compensation);
  d["control.bumpless_start"] = s.controller.bumpless_start;
  d["model_errors.motor_offset_deg"] =
      e.motor_offset_deg.size() == 1 ? nlohmann::json(e.motor_offset_deg(0)) : per_joint(e.motor_offset_deg);
  d["model_errors.gravity_scale"] = e.gravity_scale;
  d["model_errors.stiffness_scale"] = e.stiffness_scale;
  d["model_errors.transmission_scale"] = e.transmission_scale;
  d["model_errors.friction_scale"] = e.friction_scale;
  return d;
}

std::string override_text(const std::string& path, const nlohmann::json& value) {
  return path + "=" + value.dump();
}

void set_override(std::vector<std::string>* overrides, const std::string& path, const nlohmann::json& value) {
  std::erase_if(*overrides, [&](const std::string& o) { return o.rfind(path + "=", 0) == 0 || o.rfind(path + ".", 0) == 0; });
  overrides->push_back(override_text(path, value));
}

nlohmann::json lookup_param(const nlohmann::json& document, const std::string& path) {
  if (document.contains(path)) return document[path];
  const std::string base = without_index(path);
  if (base == path || !document.contains(base)) return nullptr;
  const nlohmann::json& whole = document[base];
  // An element index as `--set` reads one (below a million: app/text_format.h).
  const std::optional<std::uint64_t> index = parse_unsigned(path.substr(base.size() + 1), 999999);
  if (!index) return nullptr;  // an index too large for any array
  if (whole.is_array() && *index < whole.size()) return whole[*index];
  if (whole.is_number()) return whole;  // a single value broadcast to every joint
  return nullptr;
}

}  // namespace seabed::web
