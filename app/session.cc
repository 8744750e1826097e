#include "app/session.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "app/live_params.h"
#include "app/text_format.h"
#include "description/input_error.h"

namespace seabed {
namespace {

// Asks for transparent huge pages under a large buffer not yet touched (where
// the kernel leaves that to madvise): one fault per 2 MiB instead of per
// 4 KiB. A hint only; nothing changes where it is refused.
void advise_huge_pages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

BodyId find_named_body(const World& world, const std::string& name, const std::string& field) {
  const BodyId id = world.find_body(name);
  if (id < 0) throw InputError("", field, "no body named '" + name + "' in the world");
  return id;
}

}  // namespace

Session::Session(const Scenario& scenario)
    : scenario_(scenario), robot_(load_robot_description(scenario.robot)) {
  const int n = robot_.dof();
  for (DriveDescription& drive : robot_.drives) {
    drive.spring_k1_N_per_m *= scenario_.spring_stiffness_scale;
    drive.spring_k2_N_per_m *= scenario_.spring_stiffness_scale;
    drive.stiffness_Nm_per_rad *= scenario_.spring_stiffness_scale;
  }
  PlantConfig plant_config;
  plant_config.control_period_s = scenario_.control_period_s;
  plant_config.substeps = scenario_.substeps;
  plant_config.adaptive_substeps = scenario_.adaptive_substeps;
  plant_config.free_substeps = scenario_.free_substeps;
  plant_config.adaptive_margin_m = scenario_.adaptive_margin_m;
  plant_config.world.gravity_m_per_s2 = scenario_.gravity_m_per_s2;
  plant_config.world.solver_iterations = scenario_.solver_iterations;
  plant_config.world.solver_residual_threshold_N2s2 = scenario_.solver_residual_threshold_N2s2;
  plant_config.sensors = scenario_.sensors;
  plant_config.obstacles = scenario_.obstacles;
  plant_config.initial_q_rad = scenario_.trajectory.start_q_rad;
  plant_config.start_held_by_motors = scenario_.controller.bumpless_start;
  plant_ = std::make_unique<Plant>(robot_, plant_config);

  ControllerConfig controller_config = scenario_.controller;
  controller_config.period_s = scenario_.control_period_s;
  controller_ = std::make_unique<Controller>(robot_, controller_config);
  controller_->reset(plant_->readings());
  SupervisorParams supervision = scenario_.supervisor;
  const std::string why = supervision.validate(n);
  if (!why.empty()) throw InputError(scenario_.file.string(), "/control", why);
  supervisor_ = std::make_unique<ContactSupervisor>(supervision, robot_.torque_limits());
  trajectory_ = std::make_unique<Trajectory>(scenario_.trajectory, controller_->model(), robot_);
  if (scenario_.speed_limit.enabled) {
    SpeedLimitParams limit = scenario_.speed_limit;
    const std::string problem = limit.validate();
    if (!problem.empty()) throw InputError(scenario_.file.string(), "/safety/speed_limit", problem);
    // Declared in the world; the controller's model works in the base frame.
    const Eigen::Isometry3d world_to_base = plant_->world().config().base_pose.inverse();
    for (SpeedLimitZone& zone : limit.zones) zone.centre_m = world_to_base * zone.centre_m;
    speed_limiter_ = std::make_unique<SpeedLimiter>(limit, controller_->model(), scenario_.trajectory, robot_);
  }

  // In the order listed (the loader checked it is the planned order of firing).
  const std::vector<StopPointRecord>& stops = trajectory_->stop_points();
  for (const GraspEvent& e : scenario_.grasps) {
    event_bodies_.push_back(find_named_body(plant_->world(), e.body, "/world/events"));
    int stop = -1;
    if (e.bound()) {
      const auto it = std::find_if(stops.begin(), stops.end(),
                                   [&](const StopPointRecord& r) { return r.name == e.at_stop; });
      if (it == stops.end())
        throw InputError(scenario_.file.string(), "/world/events",
                         "no stop point named '" + e.at_stop + "' in the trajectory");
      stop = static_cast<int>(it - stops.begin());
    }
    event_stops_.push_back(stop);
  }
  event_fired_s_.assign(scenario_.grasps.size(), -1.0);
  for (const Disturbance& d : scenario_.disturbances)
    disturbance_bodies_.push_back(find_named_body(plant_->world(), d.body, "/disturbances"));

  command_.motor_torque_Nm.setZero(n);
  periods_total_ = static_cast<int>(std::llround(scenario_.duration_s / scenario_.control_period_s));
  // Preallocated and touched once here, so that the loop neither grows nor
  // first-touches (page-faults) the recording: the samples are built in place.
  samples_.reserve(static_cast<std::size_t>(periods_total_) + 1);
  advise_huge_pages(samples_.data(), samples_.capacity() * sizeof(Sample));
  samples_.resize(samples_.capacity());
  samples_.clear();
  safety_ = std::make_unique<SafetyRecorder>(scenario_, plant_->world(), periods_total_);
  last_sample_.q_rad.setZero(n);
  last_sample_.q_dot_rad_per_s.setZero(n);
  last_sample_.q_d_rad = last_sample_.theta_j_rad = last_sample_.tau_m_Nm = last_sample_.tau_c_Nm =
      last_sample_.q_rad;
  last_sample_.tau_el_true_Nm = last_sample_.tau_el_hat_Nm = last_sample_.tau_ext_hat_Nm = last_sample_.q_rad;
  // Before the first period: the start pose, held (what a live viewer shows
  // after a reset or a paused start).
  const GroundTruth& start = plant_->truth();
  last_sample_.q_rad = last_sample_.q_d_rad = start.q_rad;
  last_sample_.theta_j_rad = start.theta_j_rad;
  last_sample_.tau_el_true_Nm = start.tau_el_Nm;
  last_sample_.tool_m = last_sample_.tool_d_m = start.tool_pose.translation();
  wall_start_ = std::chrono::steady_clock::now();
}

Session::~Session() = default;

bool Session::over() const {
  return (!open_ended_ && periods_done_ >= periods_total_) || plant_->status().diverged;
}

void Session::set_open_ended(bool open_ended) {
  open_ended_ = open_ended;
  if (open_ended) {
    std::vector<Sample>().swap(samples_);
    safety_ = std::make_unique<SafetyRecorder>(scenario_, plant_->world(), 0);
  }
}

bool Session::set_user_push(BodyId body, const Eigen::Vector3d& force_world_N,
                            const Eigen::Vector3d& point_in_body_m) {
  if (body < 0 || body >= static_cast<BodyId>(plant_->world().bodies().size())) return false;
  user_push_body_ = body;
  user_push_force_N_ = force_world_N;
  user_push_point_m_ = point_in_body_m;
  return true;
}

std::string Session::apply_live_params(const SupervisorParams& supervision,
                                       const ControllerGains& gains) {
  const std::string why = supervisor_->set_params(supervision);
  if (!why.empty()) return why;
  ControllerGains& g = controller_->gains();
  for (const LiveGain& gain : kLiveGains) {
    if (gain.per_joint != nullptr)
      g.*gain.per_joint = gains.*gain.per_joint;
    else
      g.*gain.scalar = gains.*gain.scalar;
  }
  return "";
}

void Session::set_times(StepTimes* times) {
  times_ = times;
  plant_->set_times(times != nullptr ? &times->plant : nullptr);
}

namespace {

// Adds the time since the last lap to a part of StepTimes (nothing when off).
class Laps {
 public:
  using Clock = std::chrono::steady_clock;
  explicit Laps(StepTimes* times) : times_(times), start_(times ? Clock::now() : Clock::time_point()), last_(start_) {}
  void lap(double StepTimes::*part) {
    if (times_ == nullptr) return;
    const Clock::time_point now = Clock::now();
    times_->*part += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }
  // The time from here to the next lap is the plant's own (timed inside it).
  void skip() {
    if (times_ != nullptr) last_ = Clock::now();
  }
  void end() {
    if (times_ == nullptr) return;
    times_->step_s += std::chrono::duration<double>(Clock::now() - start_).count();
    ++times_->periods;
  }

 private:
  StepTimes* times_;
  Clock::time_point start_, last_;
};

}  // namespace

bool Session::step() {
  if (over()) return false;
  Laps laps(times_);
  const double t = plant_->time_s();
  // World events and the scripted pushes due now.
  fire_due_events(t);
  plant_->clear_push();
  for (std::size_t k = 0; k < scenario_.disturbances.size(); ++k) {
    const Disturbance& d = scenario_.disturbances[k];
    if (t >= d.start_s && t < d.end_s) plant_->add_push(disturbance_bodies_[k], d.force_N, d.point_m);
  }
  if (user_push_body_ >= 0) plant_->add_push(user_push_body_, user_push_force_N_, user_push_point_m_);

  laps.skip();  // events and pushes: the rest of the period (step_s less the parts)

  const SensorReadings& readings = plant_->readings();
  const ControlOutput& estimates = controller_->estimate(readings);
  if (speed_limiter_) {
    const SpeedLimitState& limit =
        speed_limiter_->update(estimates, trajectory_->reference(), scenario_.control_period_s);
    trajectory_->set_time_rate(limit.rate, limit.rate_dot_per_s);
  }
  // A stop or retreat reaction replaces the trajectory's reference while it runs.
  override_reference_ = trajectory_->update(t, estimates.tool_position_m);
  laps.lap(&StepTimes::controller_s);
  // An event bound to a stop point fires in the period its gate opened, before the plant steps.
  fire_due_events(t);
  laps.skip();
  supervisor_->override_reference(t, &override_reference_);
  laps.lap(&StepTimes::supervisor_s);
  const Reference& reference = override_reference_;
  const ControlOutput& control = controller_->update(readings, reference);
  laps.lap(&StepTimes::controller_s);
  const SupervisorState& supervision = supervisor_->apply(t, control, reference);
  laps.lap(&StepTimes::supervisor_s);
  controller_->to_motor_command(supervision.tau_m_Nm, &command_);
  laps.lap(&StepTimes::controller_s);
  plant_->step(command_);  // timed inside (StepTimes::plant)
  laps.skip();
  ++periods_done_;
  // The period that diverged is not recorded: its state is non-finite or
  // beyond the divergence limit and would poison the metrics and the time
  // series. What was recorded before it stays, and the metrics cover it.
  if (plant_->status().diverged) {
    laps.end();
    return false;
  }
  record(control, supervision, reference);
  if (!open_ended_) safety_->record(*plant_);
  laps.lap(&StepTimes::recorder_s);
  laps.end();
  return !over();
}

void Session::fire_due_events(double t) {
  const std::vector<StopPointRecord>& stops = trajectory_->stop_points();
  while (next_event_ < scenario_.grasps.size()) {
    const GraspEvent& e = scenario_.grasps[next_event_];
    const int stop = event_stops_[next_event_];
    const bool due = stop >= 0 ? stops[static_cast<std::size_t>(stop)].reached_s >= 0.0 : e.time_s <= t + 1e-12;
    if (!due) return;
    const BodyId body = event_bodies_[next_event_];
    if (e.kind == GraspEvent::Kind::kGrasp)
      plant_->world().grasp(body);
    else
      plant_->world().release(body);
    event_fired_s_[next_event_] = t;
    ++next_event_;
  }
}

void Session::record(const ControlOutput& control, const SupervisorState& supervision,
                     const Reference& reference) {
  const GroundTruth& truth = plant_->truth();
  // In place: the next preallocated sample, or (open-ended) the one kept.
  Sample& s = open_ended_ ? last_sample_ : samples_.emplace_back();
  s.t_s = truth.time_s;
  s.q_rad = truth.q_rad;
  s.q_dot_rad_per_s = truth.q_dot_rad_per_s;
  s.q_d_rad = reference.q_d_rad;
  s.theta_j_rad = truth.theta_j_rad;
  s.tau_m_Nm = supervision.tau_m_Nm;
  s.tau_c_Nm = supervision.contact_mode && supervision.reaction == ReactionKind::kHold
                   ? supervision.held_tau_c_Nm
                   : control.tau_c_Nm;
  s.tau_el_true_Nm = truth.tau_el_Nm;
  s.tau_el_hat_Nm = control.tau_el_hat_Nm;
  s.tau_ext_hat_Nm = control.tau_ext_hat_Nm;
  s.f_ext_hat_N = control.f_ext_hat_N;
  s.contact_mode = supervision.contact_mode;
  s.supervisor_mode = supervision.mode;
  s.disarm_reason = supervision.disarm_reason;
  s.f_ext_valid = control.f_ext_valid;
  s.tool_m = truth.tool_pose.translation();
  s.tool_d_m = reference.x_d_m;
  s.time_rate = reference.time_rate;
  s.trajectory_finished = reference.finished;
  s.speed_allowed_m_per_s = speed_limiter_ ? speed_limiter_->state().allowed_m_per_s : -1.0;
  s.f_contact_true_N.setZero();
  s.in_contact = s.obstacle_contact = false;
  // True contact force on the arm from obstacles (not arm-payload contacts of a grasp).
  const World& world = plant_->world();
  const std::vector<BodyInfo>& bodies = world.bodies();
  // The arm's side: its links, what it holds and its own base.
  const auto arm_side = [&](BodyId b) { return bodies[b].kind != BodyInfo::Kind::kObstacle || world.is_grasped(b); };
  const auto payload = [&](BodyId b) {
    return std::find(event_bodies_.begin(), event_bodies_.end(), b) != event_bodies_.end();
  };
  for (const ContactPoint& c : truth.contacts) {
    const bool a_side = arm_side(c.body_a), b_side = arm_side(c.body_b);
    if (a_side != b_side && !payload(a_side ? c.body_b : c.body_a)) s.obstacle_contact = true;
    const bool a_arm = bodies[c.body_a].kind == BodyInfo::Kind::kLink;
    const bool b_arm = bodies[c.body_b].kind == BodyInfo::Kind::kLink;
    if (a_arm == b_arm) continue;
    s.f_contact_true_N += a_arm ? c.force_on_a_N : Eigen::Vector3d(-c.force_on_a_N);
    s.in_contact = true;
  }
}

const Metrics& Session::run() {
  while (step()) {
  }
  return finish();
}

const Metrics& Session::finish() {
  Metrics& m = metrics_;
  m = Metrics{};
  m.scenario = scenario_.name;
  m.controller = to_string(scenario_.controller.kind);
  m.complete = periods_done_ >= periods_total_;
  if (plant_->status().diverged) {
    m.diverged = plant_->status().reason;
    m.complete = false;
  }
  // Diverged: the time of the last recorded period, which the metrics cover
  // (the diverging one is not recorded; metrics.diverged says when it was).
  m.sim_time_s = plant_->status().diverged ? last_sample().t_s : plant_->time_s();
  m.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  m.real_time_factor = m.wall_time_s > 0.0 ? m.sim_time_s / m.wall_time_s : 0.0;
  m.planned_time_s = trajectory_->planned_duration_s();
  m.execution_time_s = trajectory_->finished_at_s();
  m.stop_points = trajectory_->stop_points();
  compute_sample_metrics(samples_, scenario_.control_period_s, &m);
  m.speed_limit.enabled = speed_limiter_ != nullptr;
  if (speed_limiter_) {
    for (const SpeedLimitZone& zone : speed_limiter_->params().zones) m.speed_limit.zones.push_back(zone.name);
    m.speed_limit.segment_rates = speed_limiter_->segment_rates();
  }
  compute_safety_metrics(scenario_, *safety_, samples_, &m);
  compute_supervisor_metrics(samples_, scenario_.control_period_s, &m);
  compute_limit_metrics(samples_, robot_, scenario_.control_period_s, &m);
  check_expectations(scenario_.expect, &m);
  // The phantoms, the supervisor, the limits and the divergence (docs/safety.md).
  apply_verdict_rules(&m);
  const SupervisorState& supervision = supervisor_->state();
  m.detection.hold_gave_way_s = supervision.hold_gave_way_s;
  m.detection.hold_gave_way_depth_m = supervision.hold_gave_way_depth_m;
  if (supervision.hold_gave_way_s >= 0.0)
    m.warnings.push_back(printf_string(
        "contact mode's hold gave way at t = %.3f s: the tool went %.1f mm into the contact after the dwell "
        "(more than reaction.hold_give_way_m, %.1f mm), so nothing held it there or what it pressed yielded; "
        "a protective stop brought the arm to rest there and holds it to the end of the run",
        supervision.hold_gave_way_s, 1e3 * supervision.hold_gave_way_depth_m,
        1e3 * supervisor_->params().hold_give_way_m));
  // What else a person would want to know: a timed event of the world that
  // fired before its stop point's gate opened (the arm lagged the plan: a
  // grasp where the gripper is not yet), and how long the tool-force estimate
  // was invalid (detection watched joint space then). A timed event's stop
  // point is the last one planned to be reached at or before its time.
  for (std::size_t k = 0; k < scenario_.grasps.size(); ++k) {
    const GraspEvent& e = scenario_.grasps[k];
    if (e.bound()) continue;
    const StopPointRecord* own = nullptr;
    for (const StopPointRecord& stop : m.stop_points)
      if (stop.planned_s <= e.time_s + 1e-9) own = &stop;
    const double fired_s = event_fired_s_[k];
    if (own == nullptr || fired_s < 0.0) continue;
    if (own->reached_s >= 0.0 && own->reached_s <= fired_s + 1e-9) continue;
    m.warnings.push_back(printf_string(
        "a timed event before its stop point: the %s of '%s' at t = %.3f s fired before the gate of stop point "
        "'%s' (planned %.3f s) opened (%s); \"at_stop\": \"%s\" would wait for it",
        e.kind == GraspEvent::Kind::kGrasp ? "grasp" : "release", e.body.c_str(), fired_s, own->name.c_str(),
        own->planned_s, own->reached_s < 0.0 ? "never" : printf_string("at %.3f s", own->reached_s).c_str(),
        own->name.c_str()));
  }
  const auto invalid = std::count_if(samples_.begin(), samples_.end(), [](const Sample& x) { return !x.f_ext_valid; });
  if (invalid > 0)
    m.warnings.push_back(printf_string(
        "the tool-force estimate was invalid (near a singular pose) for %.3f s: detection watched joint space then",
        static_cast<double>(invalid) * scenario_.control_period_s));
  return m;
}

}  // namespace seabed
