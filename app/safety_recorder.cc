#include "app/safety_recorder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "app/session.h"
#include "description/check.h"
#include "safety/collision_metrics.h"

namespace seabed {

SafetyRecorder::SafetyRecorder(const Scenario& scenario, const World& world, int periods)
    : model_(world.description()),
      base_pose_(world.config().base_pose),
      period_s_(scenario.control_period_s) {
  const auto capacity = static_cast<std::size_t>(periods) + 1;
  for (const PhantomSpec& p : scenario.phantoms) {
    PhantomTrack track;
    track.body = world.find_body(p.name);
    track.name = p.name;
    SEABED_CHECK(track.body >= 0);
    track.force_N.reserve(capacity);
    track.velocity_m_per_s.reserve(capacity);
    track.position_m.reserve(capacity);
    // A re-contact needs a period without force first, so at most one event in two periods.
    track.events.reserve(std::min(kMaxRecordedEvents, capacity / 2 + 1));
    track.zero_periods = std::numeric_limits<std::size_t>::max() / 2;
    phantoms_.push_back(std::move(track));
    phantom_velocity_prev_.push_back(world.body_linear_velocity(phantoms_.back().body));
  }
  for (const GraspEvent& e : scenario.grasps) {
    const bool known = std::any_of(objects_.begin(), objects_.end(),
                                   [&](const ObjectTrack& o) { return o.name == e.body; });
    if (known) continue;
    ObjectTrack object;
    object.name = e.body;
    object.body = world.find_body(e.body);
    SEABED_CHECK(object.body >= 0);
    object.pose.reserve(capacity);
    object.grasped.reserve(capacity);
    objects_.push_back(std::move(object));
  }
  touching_.reserve(capacity);
  world.arm_state(&q_prev_, &q_dot_prev_);
}

void SafetyRecorder::start_event(PhantomTrack* track, const Plant& plant) {
  if (track->events.size() >= track->events.capacity()) {
    ++track->unrecorded_events;
    return;
  }
  const World& world = plant.world();
  const std::vector<BodyInfo>& bodies = world.bodies();
  ContactEventRecord e;
  e.period = track->force_N.size() - 1;
  e.q_rad = q_prev_;
  e.q_dot_rad_per_s = q_dot_prev_;
  e.phantom_velocity_m_per_s = phantom_velocity_prev_[static_cast<std::size_t>(track - phantoms_.data())];
  // The arm's contact point with the largest force (a sphere makes one).
  const ContactPoint* best = nullptr;
  for (const ContactPoint& c : plant.truth().contacts) {
    const bool a = c.body_a == track->body, b = c.body_b == track->body;
    if (!a && !b) continue;
    const BodyId other = a ? c.body_b : c.body_a;
    if (bodies[other].kind != BodyInfo::Kind::kLink && !world.is_grasped(other)) continue;
    if (best == nullptr || c.normal_force_N > best->normal_force_N) best = &c;
  }
  if (best != nullptr) {
    const bool phantom_is_a = best->body_a == track->body;
    const BodyId other = phantom_is_a ? best->body_b : best->body_a;
    e.arm_contact = true;
    e.link = bodies[other].kind == BodyInfo::Kind::kLink ? bodies[other].link_index : world.dof() - 1;
    e.point_in_link_m = world.link_pose(e.link).inverse() * best->position_m;
    // The normal points from B towards A: into the phantom when it is A.
    e.normal = phantom_is_a ? best->normal : Eigen::Vector3d(-best->normal);
    if (!track->touched) {
      const Eigen::Vector3d v = world.point_velocity(other, best->position_m);
      track->impact_speed_m_per_s = v.norm();
      track->impact_normal_speed_m_per_s = std::abs(v.dot(best->normal));
      track->impact_point_m = best->position_m;
      track->impact_normal = e.normal;
      track->touched = true;
    }
  }
  // What the gripper holds, combined into one rigid body in the last link's frame.
  const int last = world.dof() - 1;
  const Eigen::Isometry3d link_to_world = world.link_pose(last);
  const Eigen::Matrix3d r = link_to_world.linear();
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  for (const ObjectTrack& o : objects_) {
    if (!world.is_grasped(o.body)) continue;
    const double m = world.body_mass_kg(o.body);
    e.payload_mass_kg += m;
    weighted += m * (link_to_world.inverse() * world.body_pose(o.body).translation());
  }
  if (e.payload_mass_kg > 0.0) {
    e.payload_com_in_link_m = weighted / e.payload_mass_kg;
    for (const ObjectTrack& o : objects_) {
      if (!world.is_grasped(o.body)) continue;
      const double m = world.body_mass_kg(o.body);
      const Eigen::Vector3d d = link_to_world.inverse() * world.body_pose(o.body).translation() -
                                e.payload_com_in_link_m;
      e.payload_inertia_in_link_kgm2 += r.transpose() * world.body_inertia_kgm2(o.body) * r +
                                        m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
  }
  track->events.push_back(e);
}

bool arm_touches(const World& world, const GroundTruth& truth) {
  const std::vector<BodyInfo>& bodies = world.bodies();
  const auto arm_side = [&](BodyId b) {
    return bodies[b].kind == BodyInfo::Kind::kLink || world.is_grasped(b);
  };
  for (const ContactPoint& c : truth.contacts)
    if (arm_side(c.body_a) != arm_side(c.body_b)) return true;
  return false;
}

void SafetyRecorder::record(const Plant& plant) {
  const World& world = plant.world();
  const GroundTruth& truth = plant.truth();
  touching_.push_back(arm_touches(world, truth) ? 1 : 0);

  const std::size_t gap = static_cast<std::size_t>(std::max(1.0, std::round(kRecontactGap_s / period_s_)));
  for (std::size_t i = 0; i < phantoms_.size(); ++i) {
    PhantomTrack& track = phantoms_[i];
    const double force = truth.peak_normal_force_N[track.body];
    track.force_N.push_back(force);
    track.velocity_m_per_s.push_back(world.body_linear_velocity(track.body));
    track.position_m.push_back(truth.body_poses[track.body].translation());
    // The same rule as contact_event_starts(), online.
    if (force > 0.0) {
      if (track.zero_periods >= gap) start_event(&track, plant);
      track.zero_periods = 0;
    } else {
      ++track.zero_periods;
    }
    phantom_velocity_prev_[i] = track.velocity_m_per_s.back();
  }
  for (ObjectTrack& o : objects_) {
    o.pose.push_back(truth.body_poses[o.body]);
    o.grasped.push_back(world.is_grasped(o.body) ? 1 : 0);
  }
  q_prev_ = truth.q_rad;
  q_dot_prev_ = truth.q_dot_rad_per_s;
}

EventImpact event_impact(const RobotModel& model, const Eigen::Isometry3d& base_pose,
                         const ContactEventRecord& e) {
  EventImpact impact;
  if (!e.arm_contact) return impact;
  const Eigen::Matrix3d to_world = base_pose.linear();
  // The contact point where it was a period earlier, on the same link.
  const Eigen::Vector3d point = model.link_pose(e.q_rad, e.link) * e.point_in_link_m;
  PointJacobian jacobian;
  model.point_jacobian(e.q_rad, e.link, point, &jacobian);
  const Eigen::Vector3d v = to_world * (jacobian * e.q_dot_rad_per_s) - e.phantom_velocity_m_per_s;
  impact.speed_m_per_s = v.norm();
  impact.normal_speed_m_per_s = v.dot(e.normal);
  JointMatrix mass;
  model.mass_matrix(e.q_rad, &mass);
  if (e.payload_mass_kg > 0.0) {
    // The payload as a rigid body on the last link: M += m Jc^T Jc + Jw^T I Jw.
    const int last = model.dof() - 1;
    const Eigen::Isometry3d link = model.link_pose(e.q_rad, last);
    const Eigen::Vector3d com = link * e.payload_com_in_link_m;
    PointJacobian jc;
    model.point_jacobian(e.q_rad, last, com, &jc);
    ToolJacobian tool;
    model.tool_jacobian(e.q_rad, &tool);  // its angular rows: the last link's
    const Eigen::Matrix3d inertia = link.linear() * e.payload_inertia_in_link_kgm2 * link.linear().transpose();
    mass += e.payload_mass_kg * jc.transpose() * jc +
            tool.bottomRows(3).transpose() * inertia * tool.bottomRows(3);
  }
  impact.arm_effective_mass_kg = effective_mass_kg(mass, jacobian, to_world.transpose() * e.normal);
  return impact;
}

PhantomApproach phantom_approach(const RobotModel& model, const Eigen::Isometry3d& base_pose,
                                 const GroundTruth& truth, const PhantomSpec& phantom,
                                 const Eigen::Vector3d& phantom_position_m,
                                 const Eigen::Vector3d& phantom_velocity_m_per_s) {
  PhantomApproach a;
  const Eigen::Matrix3d to_world = base_pose.linear();
  const Eigen::Vector3d tool = truth.tool_pose.translation();
  const Eigen::Vector3d line = phantom_position_m - tool;
  if (!(line.norm() > 1e-9)) return a;
  const Eigen::Vector3d u = line.normalized();
  const int last = model.dof() - 1;
  PointJacobian jacobian;
  model.point_jacobian(truth.q_rad, last, base_pose.inverse() * tool, &jacobian);
  const Eigen::Vector3d v = to_world * (jacobian * truth.q_dot_rad_per_s) - phantom_velocity_m_per_s;
  a.normal_speed_m_per_s = v.dot(u);
  JointMatrix mass;
  model.mass_matrix(truth.q_rad, &mass);
  a.arm_effective_mass_kg = effective_mass_kg(mass, jacobian, to_world.transpose() * u);
  a.permissible_speed_m_per_s = permissible_speed(phantom.region, phantom.clamped, a.arm_effective_mass_kg,
                                                  phantom.contact_area_cm2)
                                    .v_max_m_per_s;
  return a;
}

DetectionMetrics detect_contact(const std::vector<Sample>& samples, const std::vector<char>& touching,
                                const std::vector<const std::vector<double>*>& phantom_forces,
                                double period_s) {
  DetectionMetrics d;
  const std::size_t n = std::min(samples.size(), touching.size());
  std::size_t first = n;
  for (std::size_t k = 0; k < n; ++k)
    if (touching[k]) {
      first = k;
      break;
    }
  const auto true_force = [&](std::size_t k) {
    double f = samples[k].f_contact_true_N.norm();
    for (const std::vector<double>* force : phantom_forces)
      if (k < force->size()) f = std::max(f, (*force)[k]);
    return f;
  };
  const std::size_t lookback =
      static_cast<std::size_t>(std::llround(kFalseTriggerLookback_s / period_s));
  // Already holding when the contact comes (after an earlier entry): detected at once.
  if (first < n && samples[first].contact_mode) d.contact_mode_entered_s = samples[first].t_s;
  double error_sq = 0.0;
  int error_n = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const bool entry = samples[k].contact_mode && (k == 0 || !samples[k - 1].contact_mode);
    if (entry) {
      ++d.contact_mode_entries;
      bool explained = false;
      for (std::size_t j = k >= lookback ? k - lookback : 0; j <= k; ++j) explained |= touching[j] != 0;
      if (!explained) {
        ++d.false_triggers;
        if (d.first_false_trigger_s < 0.0) d.first_false_trigger_s = samples[k].t_s;
      }
      if (k >= first && d.contact_mode_entered_s < 0.0) d.contact_mode_entered_s = samples[k].t_s;
    }
    if (k >= first && d.contact_mode_entered_s < 0.0)
      d.peak_force_before_detection_N = std::max(d.peak_force_before_detection_N, true_force(k));
    else if (k >= first)
      d.peak_force_after_detection_N = std::max(d.peak_force_after_detection_N, true_force(k));
    if (samples[k].in_contact) {
      const double e = samples[k].f_ext_hat_N.norm() - samples[k].f_contact_true_N.norm();
      error_sq += e * e;
      d.force_error_max_N = std::max(d.force_error_max_N, std::abs(e));
      ++error_n;
    }
  }
  if (first < n) d.first_true_contact_s = samples[first].t_s;
  if (d.first_true_contact_s >= 0.0 && d.contact_mode_entered_s >= 0.0)
    d.detection_delay_s = d.contact_mode_entered_s - d.first_true_contact_s;
  d.force_error_rms_N = error_n > 0 ? std::sqrt(error_sq / error_n) : 0.0;
  return d;
}

void compute_safety_metrics(const Scenario& scenario, const SafetyRecorder& recorder,
                            const std::vector<Sample>& samples, Metrics* m) {
  const double dt = scenario.control_period_s;
  std::vector<double> t;
  t.reserve(samples.size());
  for (const Sample& s : samples) t.push_back(s.t_s);

  m->safety.clear();
  for (std::size_t i = 0; i < scenario.phantoms.size(); ++i) {
    const PhantomSpec& spec = scenario.phantoms[i];
    const PhantomTrack& track = recorder.phantoms()[i];
    PhantomContactInput in;
    in.name = spec.name;
    in.region = &spec.region;
    in.clamped = spec.clamped;
    in.contact_area_cm2 = spec.contact_area_cm2;
    in.stiffness_N_per_m = spec.stiffness_N_per_m;
    in.period_s = dt;
    in.physics_step_s = dt / scenario.substeps;
    in.t_s = t;
    in.force_N = track.force_N;
    in.force_N.resize(t.size(), 0.0);
    if (!spec.clamped) {
      // Mean acceleration of each period from the velocity change (exact
      // integral of a over the period); the first period starts at rest.
      Eigen::Vector3d previous = Eigen::Vector3d::Zero();
      for (const Eigen::Vector3d& v : track.velocity_m_per_s) {
        in.acceleration_m_per_s2.push_back((v - previous).norm() / dt);
        previous = v;
      }
    }
    // The events as the force series has them; their impact figures from the
    // recorded starts (the same rule, found online).
    std::size_t r = 0;
    for (std::size_t start : contact_event_starts(in.force_N, dt)) {
      ContactEventInput event;
      event.start = start;
      while (r < track.events.size() && track.events[r].period < start) ++r;
      if (r < track.events.size() && track.events[r].period == start) {
        const EventImpact impact = event_impact(recorder.model(), recorder.base_pose(), track.events[r]);
        event.speed_m_per_s = impact.speed_m_per_s;
        event.normal_speed_m_per_s = impact.normal_speed_m_per_s;
        event.arm_effective_mass_kg = impact.arm_effective_mass_kg;
      }
      in.events.push_back(event);
    }
    // The impact speed is the first impact's, just before it.
    if (!in.events.empty() && in.events.front().arm_effective_mass_kg > 0.0) {
      in.impact_speed_m_per_s = in.events.front().speed_m_per_s;
      in.impact_normal_speed_m_per_s = in.events.front().normal_speed_m_per_s;
    }
    PhantomContact contact = evaluate_phantom_contact(in);
    contact.unrecorded_events = track.unrecorded_events;
    m->safety.push_back(std::move(contact));
  }

  std::vector<const std::vector<double>*> forces;
  for (const PhantomTrack& track : recorder.phantoms()) forces.push_back(&track.force_N);
  m->detection = detect_contact(samples, recorder.touching(), forces, dt);
}

}  // namespace seabed
