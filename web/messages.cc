#include "web/messages.h"

#include "web/browser_text.h"

namespace seabed::web {
namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json joints(const JointVector& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

std::string body_name(const SceneInfo& scene, int id) {
  return id >= 0 && id < static_cast<int>(scene.body_names.size()) ? scene.body_names[id] : "";
}

void world_fields(const WorldFrame& w, const SceneInfo& scene, nlohmann::json* j) {
  nlohmann::json& m = *j;
  m["q"] = joints(w.q_rad);
  m["theta"] = joints(w.theta_j_rad);
  m["q_d"] = joints(w.q_d_rad);
  m["tau_m"] = joints(w.tau_m_Nm);
  m["tau_el_hat"] = joints(w.tau_el_hat_Nm);
  m["tau_ext_hat"] = joints(w.tau_ext_hat_Nm);
  m["f_ext_hat"] = vec(w.f_ext_hat_N);
  m["f_ext_hat_norm"] = w.f_ext_hat_N.norm();
  m["f_contact_true"] = vec(w.f_contact_true_N);
  m["f_contact_true_norm"] = w.f_contact_true_N.norm();
  m["contact_mode"] = w.contact_mode;
  m["in_contact"] = w.in_contact;
  m["threshold_N"] = w.threshold_N;
  m["release_N"] = w.release_N;
  nlohmann::json contacts = nlohmann::json::array();
  for (const ContactFrame& c : w.contacts)
    contacts.push_back({{"body", body_name(scene, c.body)},
                        {"other", body_name(scene, c.other)},
                        {"p", vec(c.p_m)},
                        {"n", vec(c.n)},
                        {"f", c.f_N}});
  m["contacts"] = std::move(contacts);
  nlohmann::json phantoms = nlohmann::json::array();
  const auto since = [](double t_s) { return t_s >= 0.0 ? nlohmann::json(t_s) : nlohmann::json(nullptr); };
  for (std::size_t k = 0; k < scene.phantoms.size() && k < w.phantom_force_N.size(); ++k) {
    const PhantomInfo& ph = scene.phantoms[k];
    nlohmann::json p = {{"name", ph.name},
                        {"region", ph.region},
                        {"kind", ph.kind},
                        {"force_N", w.phantom_force_N[k]},
                        {"limit_N", ph.limit_N},
                        {"quasi_static_limit_N", ph.quasi_static_limit_N},
                        {"transient_limit_N", ph.transient_limit_N},
                        {"over_limit", w.phantom_force_N[k] > ph.limit_N}};
    if (k < w.run.phantom_peak_N.size()) {
      p["peak_force_N"] = w.run.phantom_peak_N[k];
      p["peak_time_s"] = since(w.run.phantom_peak_s[k]);
      p["first_over_limit_s"] = since(w.run.phantom_first_over_s[k]);
      p["last_over_limit_s"] = since(w.run.phantom_last_over_s[k]);
    }
    if (k < w.run.phantom_over_excursions.size()) p["over_limit_excursions"] = w.run.phantom_over_excursions[k];
    if (k < w.phantom_m_R_kg.size()) {
      p["m_R_kg"] = w.phantom_m_R_kg[k];
      p["v_normal_m_per_s"] = w.phantom_v_normal_m_per_s[k];
      p["v_max_m_per_s"] = w.phantom_v_max_m_per_s[k];
    }
    phantoms.push_back(std::move(p));
  }
  m["phantoms"] = std::move(phantoms);
  m["speed_limit"] = {{"time_rate", w.time_rate},
                      {"allowed_m_per_s", w.speed_allowed_m_per_s >= 0.0
                                              ? nlohmann::json(w.speed_allowed_m_per_s)
                                              : nlohmann::json(nullptr)}};
  const RunFigures& r = w.run;
  m["detection"] = {{"first_true_contact_s", since(r.first_true_contact_s)},
                    {"contact_mode_entered_s", since(r.contact_mode_entered_s)},
                    {"detection_delay_s", r.first_true_contact_s >= 0.0 && r.contact_mode_entered_s >= 0.0
                                              ? nlohmann::json(r.contact_mode_entered_s - r.first_true_contact_s)
                                              : nlohmann::json(nullptr)},
                    {"contact_mode_entries", r.entries},
                    {"false_entries", r.false_entries},
                    {"last_entry_s", since(r.last_entry_s)},
                    {"last_entry_false", r.last_entry_false},
                    {"last_exit_s", since(r.last_exit_s)}};
  m["supervisor"] = {{"mode", to_string(r.supervisor_mode)},
                     {"reason", to_string(r.disarm_reason)},
                     {"since_s", r.mode_since_s},
                     {"disarmed_total_s", r.disarmed_total_s},
                     {"detector", to_string(w.detector)},
                     {"reaction", to_string(w.reaction)},
                     {"joint_space", w.joint_space},
                     {"detector_force_N", w.detector_force_N >= 0.0 ? nlohmann::json(w.detector_force_N)
                                                                     : nlohmann::json(nullptr)},
                     {"detector_threshold_N", w.detector_threshold_N},
                     {"tares", w.tares}};
  m["f_ext_valid"] = w.f_ext_valid;
  m["alarms"] = {{"limit_exceeded_s", since(r.limit_exceeded_s)},
                 {"limit_exceeded_phantom", r.limit_exceeded_phantom >= 0 &&
                                                    r.limit_exceeded_phantom < static_cast<int>(scene.phantoms.size())
                                                ? nlohmann::json(scene.phantoms[r.limit_exceeded_phantom].name)
                                                : nlohmann::json(nullptr)},
                 {"limit_excursions", r.limit_excursions},
                 {"contact_while_disarmed_s", since(r.contact_while_disarmed_s)},
                 {"contacts_while_disarmed", r.contacts_while_disarmed}};
  nlohmann::json objects = nlohmann::json::array();
  for (std::size_t k = 0; k < w.object_p_m.size() && k < scene.scenario.obstacles.size(); ++k) {
    const Eigen::Quaterniond& q = w.object_q[k];
    objects.push_back({{"name", scene.scenario.obstacles[k].name},
                       {"p", vec(w.object_p_m[k])},
                       {"q", {q.x(), q.y(), q.z(), q.w()}}});
  }
  m["objects"] = std::move(objects);
  m["ee"] = {{"p", vec(w.ee_m)}, {"p_d", vec(w.ee_d_m)}};
  JointVector error = w.q_d_rad - w.q_rad;
  m["joint_error"] = joints(error);
  m["diverged"] = w.diverged;
}

}  // namespace

nlohmann::json state_message(const Frame& f, const SceneInfo& scene) {
  nlohmann::json m = {{"type", "state"}, {"seq", f.seq}, {"t", f.t_s}, {"periods", f.periods}};
  world_fields(f.main, scene, &m);
  m["paused"] = f.paused;
  m["run_over"] = f.run_over;
  m["recording"] = f.recording ? nlohmann::json{{"recorded_s", f.recorded_s}} : nlohmann::json(nullptr);
  m["time_scale"] = f.time_scale;
  m["real_time_factor"] = f.real_time_factor;
  m["push"] = f.push_active ? nlohmann::json{{"body", body_name(scene, f.push_body)},
                                             {"force", vec(f.push_force_N)}}
                            : nlohmann::json(nullptr);
  if (f.has_compare) {
    nlohmann::json c;
    world_fields(f.compare, scene, &c);
    c["controller"] = f.compare_controller;
    m["compare"] = std::move(c);
  }
  return m;
}

nlohmann::json event_message(const std::string& name, double t_s) {
  return {{"type", "event"}, {"name", name}, {"t", t_s}};
}

nlohmann::json error_message(const nlohmann::json& id, const std::string& message) {
  return {{"type", "error"}, {"id", id}, {"message", for_clients(message)}};
}

}  // namespace seabed::web
