#include "app/safety_recorder.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "app/session.h"
#include "safety/collision_metrics.h"

namespace seabed {

SafetyRecorder::SafetyRecorder(const Scenario& scenario, const World& world, int periods) {
  for (const PhantomSpec& p : scenario.phantoms) {
    PhantomTrack track;
    track.body = world.find_body(p.name);
    assert(track.body >= 0);
    track.force_N.reserve(static_cast<std::size_t>(periods) + 1);
    track.velocity_m_per_s.reserve(static_cast<std::size_t>(periods) + 1);
    phantoms_.push_back(std::move(track));
  }
  touching_.reserve(static_cast<std::size_t>(periods) + 1);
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
  const std::vector<BodyInfo>& bodies = world.bodies();
  touching_.push_back(arm_touches(world, truth) ? 1 : 0);

  for (PhantomTrack& track : phantoms_) {
    track.force_N.push_back(truth.peak_normal_force_N[track.body]);
    track.velocity_m_per_s.push_back(world.body_linear_velocity(track.body));
    if (track.touched) continue;
    for (const ContactPoint& c : truth.contacts) {
      const bool a = c.body_a == track.body, b = c.body_b == track.body;
      if (!a && !b) continue;
      const BodyId other = a ? c.body_b : c.body_a;
      if (bodies[other].kind != BodyInfo::Kind::kLink) continue;
      // The arm's point at the contact, at the end of the first period in contact.
      const Eigen::Vector3d v = world.point_velocity(other, c.position_m);
      track.impact_speed_m_per_s = v.norm();
      track.impact_normal_speed_m_per_s = std::abs(v.dot(c.normal));
      track.impact_point_m = c.position_m;
      track.impact_normal = c.normal;
      track.touched = true;
      break;
    }
  }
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
    in.impact_speed_m_per_s = track.impact_speed_m_per_s;
    in.impact_normal_speed_m_per_s = track.impact_normal_speed_m_per_s;
    m->safety.push_back(evaluate_phantom_contact(in));
  }

  std::vector<const std::vector<double>*> forces;
  for (const PhantomTrack& track : recorder.phantoms()) forces.push_back(&track.force_N);
  m->detection = detect_contact(samples, recorder.touching(), forces, dt);
}

}  // namespace seabed
