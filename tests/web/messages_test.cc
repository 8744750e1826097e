// web/messages.cc: the JSON of state, event and error messages, from a
// hand-made Frame and SceneInfo (no session, no server).

#include "web/messages.h"

#include <gtest/gtest.h>

namespace seabed::web {
namespace {

using Json = nlohmann::json;

SceneInfo scene_of_two_joints() {
  SceneInfo s;
  s.body_names = {"link1", "link2", "hand"};
  s.body_is_link = {true, true, false};
  s.obstacle_ids = {2};
  s.joints = {"j1", "j2"};
  s.links = {"link1", "link2"};
  s.dof = 2;
  ObstacleSpec hand;
  hand.name = "hand";
  s.scenario.obstacles = {hand};
  PhantomInfo p;
  p.name = "hand";
  p.region = "hand_palm";
  p.kind = "quasi_static";
  p.body = 2;
  p.limit_N = 140.0;
  p.quasi_static_limit_N = 140.0;
  p.transient_limit_N = 280.0;
  s.phantoms = {p};
  return s;
}

WorldFrame world_of_two_joints() {
  WorldFrame w;
  w.q_rad = JointVector::Constant(2, 0.5);
  w.q_d_rad = JointVector::Constant(2, 0.75);
  w.theta_j_rad = w.tau_m_Nm = w.tau_el_hat_Nm = w.tau_ext_hat_Nm = JointVector::Zero(2);
  w.f_ext_hat_N = {3.0, 4.0, 0.0};
  w.contacts = {ContactFrame{0, 2, {0.1, 0.2, 0.3}, {0.0, 0.0, 1.0}, 12.5}, ContactFrame{0, 99, {}, {}, 1.0}};
  w.object_p_m = {{1.0, 2.0, 3.0}};
  w.object_q = {Eigen::Quaterniond::Identity()};
  w.phantom_force_N = {150.0};
  w.phantom_m_R_kg = {2.0};
  w.phantom_v_normal_m_per_s = {0.1};
  w.phantom_v_max_m_per_s = {0.2};
  w.run.reset(1);
  w.run.first_true_contact_s = 1.25;
  w.run.contact_mode_entered_s = 1.5;
  w.run.phantom_peak_N = {150.0};
  w.run.phantom_peak_s = {1.3};
  w.run.phantom_first_over_s = {1.3};
  w.run.phantom_last_over_s = {-1.0};
  w.run.limit_exceeded_phantom = 0;
  w.run.limit_exceeded_s = 1.3;
  return w;
}

TEST(Messages, StateCarriesTheFrameAndTheScene) {
  Frame f;
  f.seq = 7;
  f.t_s = 2.5;
  f.periods = 2500;
  f.main = world_of_two_joints();
  const Json m = state_message(f, scene_of_two_joints());
  EXPECT_EQ(m["type"], "state");
  EXPECT_EQ(m["seq"], 7);
  EXPECT_DOUBLE_EQ(m["t"].get<double>(), 2.5);
  EXPECT_EQ(m["q"], (Json{0.5, 0.5}));
  // joint_error is q_d - q, computed here.
  ASSERT_EQ(m["joint_error"].size(), 2u);
  EXPECT_NEAR(m["joint_error"][0].get<double>(), 0.25, 1e-15);
  EXPECT_NEAR(m["f_ext_hat_norm"].get<double>(), 5.0, 1e-12);
  // Bodies by name; an id out of range is "".
  EXPECT_EQ(m["contacts"][0]["body"], "link1");
  EXPECT_EQ(m["contacts"][0]["other"], "hand");
  EXPECT_DOUBLE_EQ(m["contacts"][0]["f"].get<double>(), 12.5);
  EXPECT_EQ(m["contacts"][1]["other"], "");
  EXPECT_EQ(m["objects"][0]["name"], "hand");
  EXPECT_EQ(m["objects"][0]["q"], (Json{0.0, 0.0, 0.0, 1.0}));
  EXPECT_FALSE(m.contains("compare"));
  EXPECT_TRUE(m["push"].is_null());
  EXPECT_TRUE(m["recording"].is_null());
}

TEST(Messages, PhantomsAndDetectionWithNullForNever) {
  Frame f;
  f.main = world_of_two_joints();
  const Json m = state_message(f, scene_of_two_joints());
  const Json& p = m["phantoms"][0];
  EXPECT_EQ(p["name"], "hand");
  EXPECT_TRUE(p["over_limit"].get<bool>());  // 150 N over 140 N
  EXPECT_DOUBLE_EQ(p["peak_force_N"].get<double>(), 150.0);
  EXPECT_TRUE(p["last_over_limit_s"].is_null());  // -1: never
  EXPECT_DOUBLE_EQ(p["m_R_kg"].get<double>(), 2.0);
  const Json& d = m["detection"];
  EXPECT_NEAR(d["detection_delay_s"].get<double>(), 0.25, 1e-12);
  EXPECT_TRUE(d["last_entry_s"].is_null());
  EXPECT_EQ(m["alarms"]["limit_exceeded_phantom"], "hand");
  EXPECT_TRUE(m["alarms"]["contact_while_disarmed_s"].is_null());
  EXPECT_TRUE(m["speed_limit"]["allowed_m_per_s"].is_null());  // -1: off
  EXPECT_TRUE(m["supervisor"]["detector_force_N"].is_null());  // -1: joint space
  EXPECT_EQ(m["supervisor"]["mode"], "armed");
}

TEST(Messages, NoDetectionDelayBeforeBothTimes) {
  Frame f;
  f.main = world_of_two_joints();
  f.main.run.contact_mode_entered_s = -1.0;
  const Json m = state_message(f, scene_of_two_joints());
  EXPECT_TRUE(m["detection"]["detection_delay_s"].is_null());
  EXPECT_TRUE(m["detection"]["contact_mode_entered_s"].is_null());
}

TEST(Messages, CompareRecordingAndPush) {
  Frame f;
  f.main = world_of_two_joints();
  f.has_compare = true;
  f.compare = world_of_two_joints();
  f.compare.q_rad = JointVector::Constant(2, 0.25);
  f.compare_controller = "basic";
  f.recording = true;
  f.recorded_s = 4.5;
  f.push_active = true;
  f.push_body = 1;
  f.push_force_N = {0.0, 10.0, 0.0};
  const Json m = state_message(f, scene_of_two_joints());
  ASSERT_TRUE(m.contains("compare"));
  EXPECT_EQ(m["compare"]["controller"], "basic");
  EXPECT_EQ(m["compare"]["q"], (Json{0.25, 0.25}));
  EXPECT_DOUBLE_EQ(m["recording"]["recorded_s"].get<double>(), 4.5);
  EXPECT_EQ(m["push"]["body"], "link2");
  EXPECT_EQ(m["push"]["force"], (Json{0.0, 10.0, 0.0}));
}

TEST(Messages, EventAndError) {
  EXPECT_EQ(event_message("paused", 1.5), (Json{{"type", "event"}, {"name", "paused"}, {"t", 1.5}}));
  const Json e = error_message(nullptr, "set: \"value\": missing");
  EXPECT_EQ(e["type"], "error");
  EXPECT_TRUE(e["id"].is_null());
  EXPECT_EQ(e["message"], "set: \"value\": missing");
  EXPECT_EQ(error_message(3, "x")["id"], 3);
}

}  // namespace
}  // namespace seabed::web
