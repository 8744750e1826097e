#include "web/sim_runner.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

#include "app/recorder.h"
#include "app/safety_recorder.h"
#include "web/controller_name.h"
#include "web/overloaded.h"

namespace seabed::web {
namespace {

using Clock = std::chrono::steady_clock;

void prepare(WorldFrame* f, int dof, std::size_t objects, std::size_t phantoms) {
  for (JointVector* v : {&f->q_rad, &f->theta_j_rad, &f->q_d_rad, &f->tau_m_Nm, &f->tau_el_hat_Nm,
                         &f->tau_ext_hat_Nm})
    v->setZero(dof);
  f->contacts.clear();
  f->contacts.reserve(kMaxContacts);
  f->object_p_m.assign(objects, Eigen::Vector3d::Zero());
  f->object_q.assign(objects, Eigen::Quaterniond::Identity());
  f->phantom_force_N.assign(phantoms, 0.0);
  f->phantom_m_R_kg.assign(phantoms, 0.0);
  f->phantom_v_normal_m_per_s.assign(phantoms, 0.0);
  f->phantom_v_max_m_per_s.assign(phantoms, 0.0);
  f->run.reset(phantoms);
}

}  // namespace

SimRunner::SimRunner(SimRunnerConfig config, LiveWorlds initial) : config_(config) {
  time_scale_ = config_.time_scale;
  const double period_s = initial.main->scenario().control_period_s;
  const auto ring_size = static_cast<std::size_t>(
      std::max(1.0, std::ceil(config_.ring_s / (period_s * config_.record_every))));
  recording_cap_ = static_cast<std::size_t>(
      std::max(1.0, std::ceil(config_.record_cap_s / (period_s * config_.record_every))));
  Sample blank = initial.main->last_sample();
  ring_.assign(ring_size, blank);
  pacing_errors_s_.reserve(100000);
  replace(std::move(initial));
}

SimRunner::~SimRunner() { stop(); }

void SimRunner::set_event_handler(std::function<void(const std::string&, double)> handler) {
  on_event_ = std::move(handler);
}

std::shared_ptr<const SceneInfo> SimRunner::scene() const {
  std::lock_guard lock(scene_mutex_);
  return scene_;
}

void SimRunner::start() {
  thread_ = std::thread([this] { loop(); });
}

void SimRunner::stop() {
  {
    std::lock_guard lock(queue_mutex_);
    stop_ = true;
  }
  queue_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SimRunner::submit(SimCommand command) {
  {
    std::lock_guard lock(queue_mutex_);
    queue_.push_back(std::move(command));
  }
  queue_cv_.notify_all();
}

const Frame* SimRunner::take_frame() {
  std::lock_guard lock(mailbox_mutex_);
  if (!fresh_) return nullptr;
  std::swap(read_, ready_);
  fresh_ = false;
  return &slots_[read_];
}

void SimRunner::event(const std::string& name) {
  if (on_event_) on_event_(name, worlds_.main->time_s());
}

void SimRunner::replace(LiveWorlds worlds) {
  worlds_ = std::move(worlds);
  {
    std::lock_guard lock(scene_mutex_);
    scene_ = worlds_.scene;
  }
  const SceneInfo& scene = *scene_;
  // Frames are sized here, at hand-over, so that publishing never allocates.
  {
    std::lock_guard lock(mailbox_mutex_);
    for (Frame& f : slots_) {
      prepare(&f.main, scene.dof, scene.obstacle_ids.size(), scene.phantoms.size());
      prepare(&f.compare, scene.dof, scene.obstacle_ids.size(), scene.phantoms.size());
      f.has_compare = worlds_.compare != nullptr;
      f.compare_controller =
          seabed::to_string(worlds_.compare ? worlds_.compare->scenario().controller.kind : ControllerKind::kExtended);
    }
  }
  compare_on_ = worlds_.compare != nullptr;
  time_s_ = worlds_.main->time_s();
  run_main_.reset(scene.phantoms.size(), worlds_.main->supervisor().params().enabled);
  run_compare_.reset(scene.phantoms.size(),
                     worlds_.compare ? worlds_.compare->supervisor().params().enabled : true);
  run_over_sent_ = false;
  diverged_ = false;
  push_active_ = false;
  steps_pending_ = 0;
  if (step_done_) {
    step_done_({{"ok", false}, {"message", "step cancelled: the scenario was reset"}});
    step_done_ = nullptr;
  }
  {
    std::lock_guard lock(record_mutex_);
    ring_next_ = ring_count_ = 0;
  }
  record_counter_ = 0;
}

void SimRunner::apply(SimCommand& c) {
  using C = SimCommand;
  nlohmann::json result = {{"ok", true}};
  bool answered_later = false;           // a step is acknowledged when its periods are done
  std::visit(
      Overloaded{
          [&](C::Pause&) {
            if (!paused_) {
              paused_ = true;
              event("paused");
            }
          },
          [&](C::Resume&) {
            if (paused_) {
              paused_ = false;
              steps_pending_ = 0;
              event("resumed");
            }
          },
          [&](C::Step& step) {
            if (!paused_) {
              result = {{"ok", false}, {"message", "step: only while paused (send pause first)"}};
            } else if (steps_pending_ > 0) {
              result = {{"ok", false}, {"message", "step: the previous step has not finished"}};
            } else if (diverged_) {
              result = {{"ok", false}, {"message", "step: the run diverged; reset it"}};
            } else {
              steps_pending_ = step.periods;
              step_done_ = std::move(c.done);
              answered_later = true;
            }
          },
          [&](C::Replace& replace_with) {
            replace(std::move(replace_with.worlds));
            // The real-time factor measures the new session from its start.
            rtf_wall_ = Clock::now();
            rtf_sim_ = worlds_.main->time_s();
            event(replace_with.event);
          },
          [&](C::LiveParams& live) {
            std::string why = worlds_.main->apply_live_params(live.supervision, live.gains);
            if (why.empty() && worlds_.compare) why = worlds_.compare->apply_live_params(live.supervision, live.gains);
            if (!why.empty()) result = {{"ok", false}, {"message", why}};
          },
          [&](C::Push& push) {
            push_active_ = true;
            push_body_ = push.body;
            push_force_N_ = push.force_N;
            push_until_ = push_now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(config_.push_timeout_s));
            worlds_.main->set_user_push(push.body, push.force_N, push.point_m);
            if (worlds_.compare) worlds_.compare->set_user_push(push.body, push.force_N, push.point_m);
          },
          [&](C::PushEnd&) {
            push_active_ = false;
            worlds_.main->clear_user_push();
            if (worlds_.compare) worlds_.compare->clear_user_push();
          },
          [&](C::RecordStart&) {
            std::lock_guard lock(record_mutex_);
            recording_.clear();
            recording_.reserve(recording_cap_);
            recording_on_ = true;
            recording_started_ = true;
            result["cap_s"] = config_.record_cap_s;
          },
          [&](C::RecordStop&) {
            std::lock_guard lock(record_mutex_);
            if (!recording_on_ && !recording_started_)
              result = {{"ok", false}, {"message", "record_stop: no recording was started (record_start)"}};
            recording_on_ = false;
            result["samples"] = recording_.size();
          },
          [&](C::TimeScale& scale) { time_scale_ = scale.time_scale; },
      },
      c.action);
  if (answered_later) return;
  result["t"] = worlds_.main->time_s();
  if (c.done) c.done(result);
}

void SimRunner::record_sample(const Sample& sample) {
  if (record_counter_++ % config_.record_every != 0) return;
  std::lock_guard lock(record_mutex_);
  ring_[ring_next_] = sample;
  ring_next_ = (ring_next_ + 1) % ring_.size();
  ring_count_ = std::min(ring_count_ + 1, ring_.size());
  if (recording_on_) {
    if (recording_.size() < recording_cap_) {
      recording_.push_back(sample);  // within the reserved capacity
    } else {
      recording_on_ = false;
      // Queued by the handler; the control path only hands it the name.
      if (on_event_) on_event_("recording_full", sample.t_s);
    }
  }
}

void SimRunner::step_worlds() {
  Session& main = *worlds_.main;
  if (push_active_ && push_now() > push_until_) {
    push_active_ = false;
    main.clear_user_push();
    if (worlds_.compare) worlds_.compare->clear_user_push();
  }
  const bool ok = main.step();
  track(main, &run_main_);
  if (worlds_.compare) {
    worlds_.compare->step();
    track(*worlds_.compare, &run_compare_);
  }
  record_sample(main.last_sample());
  time_s_ = main.time_s();
  periods_total_.fetch_add(1, std::memory_order_relaxed);
  if (!ok && main.plant().status().diverged && !diverged_) {
    diverged_ = true;
    paused_ = true;
    event("diverged");
  }
  if (!run_over_sent_ && main.time_s() >= main.scenario().duration_s - 1e-9) {
    run_over_sent_ = true;
    event("run_over");
  }
}

void SimRunner::track(Session& s, RunFigures* run) {
  const GroundTruth& truth = s.plant().truth();
  const Sample& x = s.last_sample();
  const bool touching = arm_touches(s.plant().world(), truth);
  run->add(s.time_s(), touching, x.contact_mode, truth.peak_normal_force_N, scene_->phantoms);
  run->supervise(s.time_s(), s.scenario().control_period_s, touching, x.supervisor_mode, x.disarm_reason);
}

void SimRunner::fill(Session& s, const SceneInfo& scene, const RunFigures& run, WorldFrame* f) {
  const Sample& x = s.last_sample();
  const GroundTruth& truth = s.plant().truth();
  f->q_rad = x.q_rad;
  f->theta_j_rad = x.theta_j_rad;
  f->q_d_rad = x.q_d_rad;
  f->tau_m_Nm = x.tau_m_Nm;
  f->tau_el_hat_Nm = x.tau_el_hat_Nm;
  f->tau_ext_hat_Nm = x.tau_ext_hat_Nm;
  f->f_ext_hat_N = x.f_ext_hat_N;
  f->f_contact_true_N = x.f_contact_true_N;
  f->ee_m = x.tool_m;
  f->ee_d_m = x.tool_d_m;
  f->contact_mode = x.contact_mode;
  f->in_contact = x.in_contact;
  const SupervisorParams& p = s.supervisor().params();
  f->threshold_N = p.contact_threshold_N;
  f->release_N = p.contact_threshold_N - p.hysteresis_N;
  f->diverged = s.plant().status().diverged;
  f->contacts.clear();
  for (const ContactPoint& c : truth.contacts) {
    if (f->contacts.size() >= kMaxContacts) break;
    ContactFrame cf;
    const bool a_link = c.body_a >= 0 && c.body_a < static_cast<int>(scene.body_is_link.size()) &&
                        scene.body_is_link[c.body_a];
    const bool b_link = c.body_b >= 0 && c.body_b < static_cast<int>(scene.body_is_link.size()) &&
                        scene.body_is_link[c.body_b];
    // The normal points from B towards A: into A.
    if (b_link && !a_link) {
      cf.body = c.body_b;
      cf.other = c.body_a;
      cf.n = -c.normal;
    } else {
      cf.body = c.body_a;
      cf.other = c.body_b;
      cf.n = c.normal;
    }
    cf.p_m = c.position_m;
    cf.f_N = c.normal_force_N;
    f->contacts.push_back(cf);
  }
  for (std::size_t k = 0; k < scene.phantoms.size() && k < f->phantom_force_N.size(); ++k) {
    const int id = scene.phantoms[k].body;
    f->phantom_force_N[k] =
        id >= 0 && id < static_cast<int>(truth.peak_normal_force_N.size()) ? truth.peak_normal_force_N[id] : 0.0;
    if (id < 0 || id >= static_cast<int>(truth.body_poses.size()) || k >= scene.scenario.phantoms.size() ||
        k >= f->phantom_m_R_kg.size())
      continue;
    const PhantomApproach a = phantom_approach(
        s.safety_record().model(), s.safety_record().base_pose(), truth, scene.scenario.phantoms[k],
        truth.body_poses[id].translation(), s.plant().world().body_linear_velocity(id));
    f->phantom_m_R_kg[k] = a.arm_effective_mass_kg;
    f->phantom_v_normal_m_per_s[k] = a.normal_speed_m_per_s;
    f->phantom_v_max_m_per_s[k] = a.permissible_speed_m_per_s;
  }
  f->time_rate = x.time_rate;
  f->speed_allowed_m_per_s = x.speed_allowed_m_per_s;
  f->f_ext_valid = x.f_ext_valid;
  {
    const SupervisorState& st = s.supervisor().state();
    f->detector = s.supervisor().params().detector;
    // The reaction that runs (a collision level's stop), else the one set.
    f->reaction = st.contact_mode ? st.reaction : s.supervisor().params().reaction;
    f->joint_space = st.joint_space;
    f->detector_force_N = st.detector_force_N;
    f->detector_threshold_N = st.detector_threshold_N;
    f->tares = st.tares;
  }
  f->run.first_true_contact_s = run.first_true_contact_s;
  f->run.contact_mode_entered_s = run.contact_mode_entered_s;
  f->run.entries = run.entries;
  f->run.false_entries = run.false_entries;
  f->run.last_entry_s = run.last_entry_s;
  f->run.last_exit_s = run.last_exit_s;
  f->run.last_entry_false = run.last_entry_false;
  // Same sizes (both prepared for the scene's phantoms): copies, no allocation.
  f->run.phantom_peak_N = run.phantom_peak_N;
  f->run.phantom_peak_s = run.phantom_peak_s;
  f->run.phantom_first_over_s = run.phantom_first_over_s;
  f->run.phantom_last_over_s = run.phantom_last_over_s;
  f->run.phantom_over_excursions = run.phantom_over_excursions;
  f->run.phantom_over = run.phantom_over;
  f->run.limit_exceeded_s = run.limit_exceeded_s;
  f->run.limit_exceeded_phantom = run.limit_exceeded_phantom;
  f->run.limit_excursions = run.limit_excursions;
  f->run.supervisor_mode = run.supervisor_mode;
  f->run.disarm_reason = run.disarm_reason;
  f->run.mode_since_s = run.mode_since_s;
  f->run.disarmed_total_s = run.disarmed_total_s;
  f->run.contact_while_disarmed_s = run.contact_while_disarmed_s;
  f->run.contacts_while_disarmed = run.contacts_while_disarmed;
  const std::size_t n = std::min(scene.obstacle_ids.size(), f->object_p_m.size());
  for (std::size_t k = 0; k < n; ++k) {
    const int id = scene.obstacle_ids[k];
    if (id < 0 || id >= static_cast<int>(truth.body_poses.size())) continue;
    f->object_p_m[k] = truth.body_poses[id].translation();
    f->object_q[k] = Eigen::Quaterniond(truth.body_poses[id].rotation());
  }
}

void SimRunner::publish() {
  std::lock_guard lock(mailbox_mutex_);
  Frame& f = slots_[write_];
  f.seq = ++seq_;
  f.t_s = worlds_.main->time_s();
  f.periods = worlds_.main->periods_done();
  f.paused = paused_;
  f.run_over = run_over_sent_;
  // recording_ changes on this thread only: read without the lock.
  f.recording = recording_on_;
  f.recorded_s = static_cast<double>(recording_.size()) * config_.record_every *
                 worlds_.main->scenario().control_period_s;
  f.time_scale = time_scale_;
  f.real_time_factor = rtf_;
  f.generation = scene_->generation;
  f.push_active = push_active_;
  f.push_body = push_body_;
  f.push_force_N = push_force_N_;
  fill(*worlds_.main, *scene_, run_main_, &f.main);
  f.has_compare = worlds_.compare != nullptr;
  if (worlds_.compare) fill(*worlds_.compare, *scene_, run_compare_, &f.compare);
  std::swap(write_, ready_);
  fresh_ = true;
}

std::string SimRunner::recording_csv() const {
  std::vector<Sample> samples;
  int dof = 0;
  {
    std::lock_guard lock(record_mutex_);
    if (recording_started_) {
      samples = recording_;
    } else {
      samples.reserve(ring_count_);
      const std::size_t first = (ring_next_ + ring_.size() - ring_count_) % ring_.size();
      for (std::size_t k = 0; k < ring_count_; ++k) samples.push_back(ring_[(first + k) % ring_.size()]);
    }
    dof = static_cast<int>(ring_.front().q_rad.size());
  }
  std::ostringstream out;
  write_timeseries_csv(samples, dof, 1, &out);
  return out.str();
}

std::vector<double> SimRunner::take_pacing_errors() {
  std::lock_guard lock(pacing_mutex_);
  std::vector<double> out = pacing_errors_s_;
  pacing_errors_s_.clear();
  return out;
}

void SimRunner::loop() {
  // Pacing: simulated time since `sim_origin` runs at time_scale x the wall
  // time since `wall_origin`; both are rebased whenever the pace changes
  // (pause, step, time scale, reset) or the simulation falls far behind.
  Clock::time_point wall_origin = Clock::now();
  double sim_origin = worlds_.main->time_s();
  double scale_at_origin = time_scale_;
  rtf_wall_ = wall_origin;
  rtf_sim_ = sim_origin;
  const auto rebase = [&] {
    wall_origin = Clock::now();
    sim_origin = worlds_.main->time_s();
    scale_at_origin = time_scale_;
  };
  publish();
  for (;;) {
    {
      std::lock_guard lock(queue_mutex_);
      if (stop_) return;
      applying_.swap(queue_);
    }
    if (!applying_.empty()) {
      const long generation = scene_->generation;
      for (SimCommand& c : applying_) apply(c);
      applying_.clear();
      if (scene_->generation != generation) rebase();
      publish();
    }
    const bool stepping = paused_ && steps_pending_ > 0;
    if ((paused_ && !stepping) || diverged_) {
      std::unique_lock lock(queue_mutex_);
      queue_cv_.wait_for(lock, std::chrono::milliseconds(50), [this] { return stop_ || !queue_.empty(); });
      lock.unlock();
      rebase();
      continue;
    }
    if (time_scale_ != scale_at_origin) rebase();
    if (!stepping) {
      const double period_s = worlds_.main->scenario().control_period_s;
      const double sim_ahead_s = worlds_.main->time_s() + period_s - sim_origin;
      const Clock::time_point due =
          wall_origin + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(sim_ahead_s / scale_at_origin));
      const Clock::time_point now = Clock::now();
      if (now < due) {
        std::unique_lock lock(queue_mutex_);
        if (queue_cv_.wait_until(lock, due, [this] { return stop_ || !queue_.empty(); })) continue;
      } else if (now - due > std::chrono::milliseconds(200)) {
        rebase();  // far behind (too slow for this time scale): go on from here, no burst
      }
      const double error_s = std::chrono::duration<double>(Clock::now() - due).count();
      std::lock_guard lock(pacing_mutex_);
      if (pacing_errors_s_.size() < pacing_errors_s_.capacity()) pacing_errors_s_.push_back(error_s);
    }
    step_worlds();
    if (stepping) {
      steps_pending_ = diverged_ ? 0 : steps_pending_ - 1;
      if (steps_pending_ == 0 && step_done_) {
        if (diverged_)
          step_done_({{"ok", false}, {"message", "step: the run diverged while stepping; reset it"}});
        else
          step_done_({{"ok", true}, {"t", worlds_.main->time_s()}, {"periods", worlds_.main->periods_done()}});
        step_done_ = nullptr;
      }
    }
    const Clock::time_point now = Clock::now();
    const double wall_s = std::chrono::duration<double>(now - rtf_wall_).count();
    if (wall_s >= 1.0) {
      rtf_ = (worlds_.main->time_s() - rtf_sim_) / wall_s;
      rtf_wall_ = now;
      rtf_sim_ = worlds_.main->time_s();
    }
    publish();
  }
}

}  // namespace seabed::web
