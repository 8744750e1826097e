#pragma once
// The simulation thread of `seabed serve`. It owns the live Session (and the
// compare session), steps it at real time x time_scale, and talks to the rest
// of the server only through
//   - a command queue: commands validated by the server are queued and applied
//     at the start of the next control period, then acknowledged through the
//     command's `done` callback (called on this thread; it must only queue);
//   - a latest-only frame mailbox: after every control period the thread
//     copies the newest state into a preallocated plain-data Frame and swaps
//     it in (three slots; no allocation, no waiting on a reader);
//   - a bounded recording: every 10th period into a ring of the last 60 s,
//     and between record_start and record_stop into a capped buffer.
// Sessions are built by the caller (off this thread) and handed over.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/session.h"

namespace seabed::web {

// What the viewer needs to know about a loaded scenario that does not change
// while it runs (immutable once built; shared by the threads).
// A body-region phantom of the scenario, for the stream.
struct PhantomInfo {
  std::string name, region, kind;        // kind: "quasi_static" (clamped) | "transient" (free)
  int body = -1;                         // BodyId
  double limit_N = 0.0;                  // ISO/TS 15066 limit for that kind
  double quasi_static_limit_N = 0.0;     // the region's two limits
  double transient_limit_N = 0.0;
};

struct SceneInfo {
  Scenario scenario;                     // as validated (with the overrides)
  std::vector<std::string> overrides;    // what it was loaded with
  std::vector<std::string> body_names;   // by BodyId
  std::vector<bool> body_is_link;        // by BodyId
  std::vector<int> obstacle_ids;         // BodyIds of the obstacles, in order
  std::vector<std::string> joints, links;
  nlohmann::json objects;                // hello's OBJECT list
  nlohmann::json path;                   // hello's planned tool path
  std::vector<PhantomInfo> phantoms;
  int dof = 0;
  long generation = 0;                   // counts loads and resets
};

struct ContactFrame {
  int body = -1, other = -1;             // BodyIds; body is the arm's when one is
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();  // into `body`
  double f_N = 0.0;                      // normal force
};

// What one world did since its run (re)started, kept by the simulation
// thread over every control period (a client sees one period in about 16),
// with the definitions of metrics.json's detection (app/safety_recorder.h):
// the first period the arm touches something; the first contact-mode entry
// at or after it (or that period itself when contact mode already holds);
// the entries, and those with no touching period in the
// kFalseTriggerLookback_s before them (false entries). Per phantom: the peak
// force, when it was, and the first and the latest period over its limit.
struct RunFigures {
  double first_true_contact_s = -1.0;    // -1: no contact yet
  double contact_mode_entered_s = -1.0;  // -1: not detected (yet)
  int entries = 0, false_entries = 0;
  double last_entry_s = -1.0, last_exit_s = -1.0;  // -1: none yet
  bool last_entry_false = false;
  double last_touching_s = -1.0;
  bool contact_mode = false;             // in the previous period
  // -1: never. A stream frame shows one period in many: the last period over
  // the limit lets a client hold its alarm for an excursion shorter than that.
  std::vector<double> phantom_peak_N, phantom_peak_s, phantom_first_over_s, phantom_last_over_s;
  // Latched over every period, so that a spike of one period shows on every
  // later frame: per phantom the excursions over its limit (a period over it
  // after one within it), whether the latest period was over it; over all
  // phantoms the first period over a limit (-1: none), which phantom
  // (index; -1: none) and the excursions.
  std::vector<int> phantom_over_excursions;
  std::vector<char> phantom_over;
  double limit_exceeded_s = -1.0;
  int limit_exceeded_phantom = -1;
  int limit_excursions = 0;

  // The supervisor (SupervisorState::mode): the latest period's mode and
  // disarm reason; when the mode's current stretch began (the first period in
  // it; 0: at the start, where the mode is the one reset() was given); the
  // time disarmed for any reason, switched off included.
  SupervisorMode supervisor_mode = SupervisorMode::kArmed;
  DisarmReason disarm_reason = DisarmReason::kNone;
  double mode_since_s = 0.0;
  double disarmed_total_s = 0.0;
  // A true contact while disarmed: a period in which the arm touches
  // something (as `touching` above) while the supervisor is disarmed for any
  // reason but switched_off, in a contact that contact mode has not held
  // since the contact began. A contact begins with a touching period after
  // kFalseTriggerLookback_s without one (the lookback of false entries): a
  // contact that contact mode held and then left (leaving_contact) does not
  // count, a new strike while disarmed does. The first such period (-1:
  // none) and how many contacts had one.
  double contact_while_disarmed_s = -1.0;
  int contacts_while_disarmed = 0;
  double supervised_touch_s = -1.0;      // the latest touching period supervise() saw
  bool contact_held = false;             // the current contact: contact mode held it
  bool contact_counted = false;          //   counted in contacts_while_disarmed

  // `supervisor_on`: the mode at the start is armed, else disarmed
  // (switched_off).
  void reset(std::size_t phantoms, bool supervisor_on = true);
  // One control period: `force_by_body_N` is the ground truth's peak normal
  // force per BodyId. Does not allocate.
  void add(double t_s, bool touching, bool contact_mode, const std::vector<double>& force_by_body_N,
           const std::vector<PhantomInfo>& phantoms);
  // The same period's supervisor state (Sample::supervisor_mode,
  // disarm_reason); independent of add() and its order.
  void supervise(double t_s, double period_s, bool touching, SupervisorMode mode, DisarmReason reason);
};

// One world's state after a control period (preallocated; copied into).
struct WorldFrame {
  JointVector q_rad, theta_j_rad, q_d_rad, tau_m_Nm, tau_el_hat_Nm, tau_ext_hat_Nm;
  Eigen::Vector3d f_ext_hat_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_contact_true_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d ee_m = Eigen::Vector3d::Zero(), ee_d_m = Eigen::Vector3d::Zero();
  bool contact_mode = false, in_contact = false;
  double threshold_N = 0.0, release_N = 0.0;
  std::vector<ContactFrame> contacts;    // capacity kMaxContacts
  std::vector<Eigen::Vector3d> object_p_m;
  std::vector<Eigen::Quaterniond> object_q;
  std::vector<double> phantom_force_N;   // per scene phantom: largest normal force in the period
  // Per scene phantom, for the arm as it is now (power and force limiting,
  // app/safety_recorder.h phantom_approach): the arm's effective mass at the
  // tool point toward the phantom, the tool's normal speed toward it (> 0:
  // closing in), the permissible speed.
  std::vector<double> phantom_m_R_kg, phantom_v_normal_m_per_s, phantom_v_max_m_per_s;
  double time_rate = 1.0;                // the speed limit's trajectory time rate
  double speed_allowed_m_per_s = -1.0;   // the normal speed it allows now; -1: off or no zone near
  bool f_ext_valid = true;               // the Cartesian estimate is valid (ControlOutput)
  // The supervisor's detector and reaction (docs/safety.md), whether it
  // watched joint space this period, the force it compared (-1: joint
  // space), the threshold it used, and how often it tared.
  DetectorKind detector = DetectorKind::kCartesian;
  ReactionKind reaction = ReactionKind::kHold;
  bool joint_space = false;
  double detector_force_N = -1.0;
  double detector_threshold_N = 0.0;
  int tares = 0;
  bool diverged = false;
  RunFigures run;                        // since the run started
};

struct Frame {
  long seq = 0;
  double t_s = 0.0;
  long periods = 0;
  bool paused = false;
  bool run_over = false;                 // the scenario's duration is reached
  bool recording = false;                // between record_start and record_stop
  double recorded_s = 0.0;               // simulated time recorded so far
  double time_scale = 1.0;
  double real_time_factor = 0.0;         // sim time over wall time of the last second
  long generation = 0;
  bool push_active = false;
  int push_body = -1;
  Eigen::Vector3d push_force_N = Eigen::Vector3d::Zero();
  WorldFrame main;
  bool has_compare = false;
  std::string compare_controller;        // "basic" | "extended" (set at hand-over, not per period)
  WorldFrame compare;
};

inline constexpr std::size_t kMaxContacts = 64;

// A live session ready to run, built off the simulation thread.
struct LiveWorlds {
  std::unique_ptr<Session> main;
  std::unique_ptr<Session> compare;      // null: compare off
  std::shared_ptr<const SceneInfo> scene;
};

// Builds the open-ended session and the scene description (throws InputError).
std::unique_ptr<Session> make_live_session(const Scenario& scenario);
std::shared_ptr<SceneInfo> describe_scene(Session& session, std::vector<std::string> overrides,
                                          long generation);

// What the simulation thread applies at the start of a period: one struct
// per kind of command, with the fields that kind needs.
struct SimCommand {
  struct Pause {};
  struct Resume {};
  struct Step {
    int periods = 1;                     // acknowledged once they are done
  };
  struct Replace {                       // hand over new sessions
    LiveWorlds worlds;
    std::string event;                   // "reset" | "scenario_loaded"
  };
  struct LiveParams {                    // applied to the running sessions
    SupervisorParams supervision;
    ControllerGains gains;
  };
  struct Push {
    int body = -1;                       // BodyId
    Eigen::Vector3d force_N = Eigen::Vector3d::Zero();  // world frame
    Eigen::Vector3d point_m = Eigen::Vector3d::Zero();  // body frame
  };
  struct PushEnd {};
  struct RecordStart {};
  struct RecordStop {};
  struct TimeScale {
    double time_scale = 1.0;
  };
  using Action = std::variant<Pause, Resume, Step, Replace, LiveParams, Push, PushEnd, RecordStart, RecordStop,
                              TimeScale>;

  Action action;
  // Called on the simulation thread once applied: {"ok": true, ...extras}
  // or {"ok": false, "message": why}.
  std::function<void(const nlohmann::json&)> done;
};

struct SimRunnerConfig {
  double time_scale = 1.0;
  int record_every = 10;                 // control periods per recorded sample
  double ring_s = 60.0;                  // the ring holds this much simulated time
  double record_cap_s = 300.0;           // an explicit recording stops here
  double push_timeout_s = 0.5;           // wall time without a repeated push
  // The clock of that timeout; empty: std::chrono::steady_clock::now (tests
  // pass their own so that a push's life does not depend on the machine's load).
  std::function<std::chrono::steady_clock::time_point()> push_clock;
};

class SimRunner {
 public:
  SimRunner(SimRunnerConfig config, LiveWorlds initial);
  ~SimRunner();
  SimRunner(const SimRunner&) = delete;
  SimRunner& operator=(const SimRunner&) = delete;

  void start();
  void stop();

  // Thread-safe: queue for the start of the next control period.
  void submit(SimCommand command);

  // For exactly one reader thread: the newest frame if one was published
  // since the last call, else null. The pointer stays valid until the next call.
  const Frame* take_frame();

  // Events (paused, resumed, reset, scenario_loaded, run_over, diverged,
  // recording_full) as they happen, on the simulation thread: must only
  // queue. (--loop is the server's: it answers run_over with a reset.)
  void set_event_handler(std::function<void(const std::string& name, double t_s)> handler);

  std::shared_ptr<const SceneInfo> scene() const;
  bool paused() const { return paused_.load(); }
  double time_scale() const { return time_scale_.load(); }
  double time_s() const { return time_s_.load(); }
  // Control periods stepped since start, over every reset and load.
  long periods_total() const { return periods_total_.load(); }
  bool compare_on() const { return compare_on_.load(); }

  // timeseries.csv of the recording (or of the ring when none was started).
  std::string recording_csv() const;
  // Simulated-minus-wall-time deviations of the paced periods [s] since the
  // last call (for the load bench); at most the last 100000.
  std::vector<double> take_pacing_errors();

 private:
  void loop();
  void apply(SimCommand& command);
  void step_worlds();
  std::chrono::steady_clock::time_point push_now() const {
    return config_.push_clock ? config_.push_clock() : std::chrono::steady_clock::now();
  }
  void publish();
  void fill(Session& session, const SceneInfo& scene, const RunFigures& run, WorldFrame* frame);
  void track(Session& session, RunFigures* run);
  void record_sample(const Sample& sample);
  void replace(LiveWorlds worlds);
  void event(const std::string& name);

  SimRunnerConfig config_;
  LiveWorlds worlds_;
  std::shared_ptr<const SceneInfo> scene_;
  mutable std::mutex scene_mutex_;

  std::thread thread_;
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<SimCommand> queue_;
  std::deque<SimCommand> applying_;
  bool stop_ = false;

  std::mutex mailbox_mutex_;
  Frame slots_[3];
  int write_ = 0, ready_ = 1, read_ = 2;
  bool fresh_ = false;
  long seq_ = 0;

  std::function<void(const std::string&, double)> on_event_;

  std::atomic<bool> paused_{false};
  std::atomic<double> time_scale_{1.0};
  std::atomic<double> time_s_{0.0};
  std::atomic<long> periods_total_{0};
  std::atomic<bool> compare_on_{false};
  int steps_pending_ = 0;
  std::function<void(const nlohmann::json&)> step_done_;
  bool run_over_sent_ = false;
  bool diverged_ = false;
  RunFigures run_main_, run_compare_;

  bool push_active_ = false;
  int push_body_ = -1;
  Eigen::Vector3d push_force_N_ = Eigen::Vector3d::Zero();
  std::chrono::steady_clock::time_point push_until_;

  // Real-time factor over about the last second of wall time.
  std::chrono::steady_clock::time_point rtf_wall_;
  double rtf_sim_ = 0.0;
  double rtf_ = 0.0;

  mutable std::mutex record_mutex_;
  std::vector<Sample> ring_;
  std::size_t ring_next_ = 0, ring_count_ = 0;
  std::vector<Sample> recording_;
  bool recording_on_ = false, recording_started_ = false;
  std::size_t recording_cap_ = 0;
  long record_counter_ = 0;

  std::mutex pacing_mutex_;
  std::vector<double> pacing_errors_s_;
};

}  // namespace seabed::web
