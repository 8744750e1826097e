#include "app/scenario_reader.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>

#include "app/text_format.h"
#include "description/user_file.h"

namespace seabed::scenario_reader {

// The shape of the format, for the unknown-key check and for `--set`: objects
// list their keys, arrays hold their element, "*" stands for any key (metric
// paths), strings are leaves. Leaves that `--set` may index into: "vector3",
// "joint_angles" (one per joint) and "per_joint" (one number for all joints or
// one per joint). docs/scenarios.md and scenario.schema.json say the same.
constexpr const char* kFormat = R"({
  "name": "string", "description": "string", "robot": "string", "duration_s": "number",
  "physics": {"control_period_s": "number", "substeps": "integer", "gravity_m_per_s2": "vector3",
              "spring_stiffness_scale": "number", "solver_iterations": "integer",
              "solver_residual_threshold_N2s2": "number", "adaptive_substeps": "boolean",
              "free_substeps": "integer", "adaptive_margin_m": "number"},
  "world": {
    "obstacles": [{
      "name": "string", "shape": "string", "size_m": "vector3", "radius_m": "number",
      "length_m": "number", "mesh": "string", "scale": "vector3", "position_m": "vector3",
      "rpy_deg": "vector3", "mass_kg": "number",
      "material": {"friction": "number", "restitution": "number",
                   "stiffness_N_per_m": "number", "damping_Ns_per_m": "number"}}],
    "phantoms": [{
      "name": "string", "region": "string", "mode": "string", "radius_m": "number",
      "position_m": "vector3", "contact_area_cm2": "number", "damping_Ns_per_m": "number",
      "friction": "number"}],
    "events": [{"time_s": "number", "at_stop": "string", "grasp": "string", "release": "string"}]
  },
  "trajectory": {
    "start_q_deg": "joint_angles",
    "waypoints": [{"name": "string", "duration_s": "number", "q_deg": "joint_angles",
                   "position_m": "vector3", "pitch_deg": "number", "stop": "bool",
                   "tolerance_m": "number", "dwell_s": "number"}]
  },
  "control": {
    "controller": "string", "contact_mode": "bool", "contact_threshold_N": "number",
    "contact_hysteresis_N": "number", "contact_min_dwell_s": "number",
    "contact_release_distance_m": "number", "contact_release_blend_s": "number",
    "contact_hold_friction": "bool", "friction_compensation": "string", "bumpless_start": "bool",
    "detector": {"kind": "string", "joint_contact_threshold_Nm": "per_joint",
                 "joint_collision_threshold_Nm": "per_joint", "joint_fallback": "bool",
                 "highpass_time_constant_s": "number", "adaptive_speed_gain_Ns_per_m": "number",
                 "startup_window_s": "number", "rearm_timeout_s": "number",
                 "tare_settle_s": "number"},
    "reaction": {"kind": "string", "retreat_distance_m": "number", "retreat_time_s": "number",
                 "hold_give_way_m": "number"},
    "gains": {
      "k_theta_Nm_per_rad": "per_joint", "d_theta_Nms_per_rad": "per_joint",
      "k_q_Nm_per_rad": "per_joint", "d_q_Nms_per_rad": "per_joint",
      "k_i_Nm_per_rad_s": "per_joint", "integral_zone_m": "number",
      "integral_limit_Nm": "number", "velocity_filter_s": "number", "tau_el_filter_s": "number",
      "equilibrium_filter_s": "number",
      "theta_d_dot_filter_s": "number", "friction_observer_L_per_s": "number",
      "momentum_observer_gain_per_s": "number", "friction_ff_velocity_rad_per_s": "number"}
  },
  "model_errors": {"motor_offset_deg": "per_joint", "gravity_scale": "number",
                   "stiffness_scale": "number", "transmission_scale": "number",
                   "friction_scale": "number"},
  "sensors": {"joint_noise_std_rad": "number", "motor_offset_rad": "per_joint",
              "quantize": "bool", "seed": "integer"},
  "disturbances": [{"body": "string", "force_N": "vector3", "point_m": "vector3",
                    "start_s": "number", "end_s": "number"}],
  "safety": {
    "speed_limit": {"enabled": "bool", "margin": "number", "distance_m": "number",
                    "deceleration_m_per_s2": "number", "tool_radius_m": "number",
                    "phantoms": "bool",
                    "zones": [{"name": "string", "region": "string", "mode": "string",
                               "position_m": "vector3", "radius_m": "number",
                               "contact_area_cm2": "number"}]}
  },
  "expect": {"*": {"lt": "number", "le": "number", "gt": "number", "ge": "number"}}
})";

const Json& format() {
  static const Json parsed = Json::parse(kFormat);
  return parsed;
}

const std::map<std::string, std::string>& comparison_symbols() {
  static const std::map<std::string, std::string> symbols = {
      {"lt", "<"}, {"le", "<="}, {"gt", ">"}, {"ge", ">="}};
  return symbols;
}

// JSON pointers (RFC 6901).
std::string child(const std::string& pointer, const std::string& key) {
  return pointer + "/" + json_pointer_token(key);
}

std::string child(const std::string& pointer, std::size_t index) {
  return pointer + "/" + std::to_string(index);
}

std::string where(const std::string& pointer) {
  return pointer.empty() ? "at the top level" : "in " + pointer;
}

// A number as people write it: 0.001, 3600, 1e5.
std::string format_number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  std::string s = text;
  const auto e = s.find('e');
  if (e != std::string::npos) {
    std::string mantissa = s.substr(0, e);
    std::string exponent = s.substr(e + 1);
    const bool negative = exponent[0] == '-';
    exponent.erase(0, exponent.find_first_not_of("+-0"));
    s = mantissa + "e" + (negative ? "-" : "") + (exponent.empty() ? "0" : exponent);
  }
  return s;
}

std::string join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? separator : "") + parts[i];
  return out;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts(1);
  for (const char c : text) {
    if (c == separator)
      parts.emplace_back();
    else
      parts.back() += c;
  }
  return parts;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1 : 0)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// "unknown key "substepz" in /physics (did you mean "substeps"?); keys: ..."
std::string unknown_key(const std::string& key, const Json& object_format,
                        const std::string& pointer) {
  std::vector<std::string> keys;
  std::string nearest;
  // Close enough to be a typo: a third of the letters wrong, at least one.
  std::size_t nearest_distance = std::max<std::size_t>(1, key.size() / 3) + 1;
  for (auto it = object_format.begin(); it != object_format.end(); ++it) {
    keys.push_back(it.key());
    const std::size_t d = edit_distance(key, it.key());
    if (d < nearest_distance) {
      nearest = it.key();
      nearest_distance = d;
    }
  }
  std::string message = "unknown key \"" + key + "\" " + where(pointer);
  if (!nearest.empty()) message += " (did you mean \"" + nearest + "\"?)";
  return message + "; keys: " + join(keys, ", ");
}

Range closed(double lo, double hi, std::string what, std::string unit) {
  return {lo, hi, false, false, std::move(what), std::move(unit)};
}
// Positive quantities take a physical lower bound, not just "> 0": a value
// that passes "> 0" but is no physical size (1e-300 kg) made the plant diverge
// in its first period or divided to infinity. Each use says why its bound.
Range at_least(double lo, double hi, std::string what, std::string unit) {
  return closed(lo, hi, std::move(what), std::move(unit));
}
// 0 (off, fixed, rigid) or within [lo, hi].
Range zero_or(double lo, double hi, std::string what, std::string unit) {
  Range r = closed(lo, hi, std::move(what), std::move(unit));
  r.or_zero = true;
  return r;
}


// Unknown keys anywhere, before any value is looked at: a typo is the likeliest
// mistake and the most confusing one to see reported as something else.
void check_keys(const Context& context, const Json& value, const Json& shape,
                const std::string& pointer) {
  if (shape.is_object()) {
    if (!value.is_object()) return;  // the conversion reports the type
    const auto any = shape.find("*");
    for (auto it = value.begin(); it != value.end(); ++it) {
      const std::string at = child(pointer, it.key());
      if (any != shape.end()) {
        check_keys(context, it.value(), *any, at);
        continue;
      }
      const auto known = shape.find(it.key());
      if (known == shape.end()) context.fail(at, unknown_key(it.key(), shape, pointer));
      check_keys(context, it.value(), *known, at);
    }
  } else if (shape.is_array() && value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i)
      check_keys(context, value[i], shape[0], child(pointer, i));
  }
}

// An element index of a --set path: below a million, as the arrays it can
// reach are.
bool parse_index(const std::string& text, std::size_t* index) {
  const std::optional<std::uint64_t> value = parse_unsigned(text, 999999);
  if (value) *index = static_cast<std::size_t>(*value);
  return value.has_value();
}

// Leaves of the format that hold an array `--set` may index into.
bool is_array_leaf(const Json& shape) {
  return shape == "vector3" || shape == "joint_angles" || shape == "per_joint";
}

// `--set path=value` on the parsed document; see docs/scenarios.md.
void apply_override(Context* context, Json* document, const std::string& text) {
  // A file's strings are UTF-8 (the JSON parser checks); an override's path
  // and bare-word value must be too, or the messages and outputs that dump
  // them as JSON would throw (found by fuzz/set_override.cc).
  try {
    (void)Json(text).dump();
  } catch (const Json::type_error&) {
    context->fail_override(text, "expected UTF-8 text: the override has a byte that is not");
  }
  const auto equals = text.find('=');
  if (equals == std::string::npos)
    context->fail_override(text, "expected path=value, e.g. control.contact_threshold_N=12");
  const std::string path = text.substr(0, equals);
  const std::string value_text = text.substr(equals + 1);
  const std::vector<std::string> segments = split(path, '.');
  if (std::any_of(segments.begin(), segments.end(), [](const std::string& s) { return s.empty(); }))
    context->fail_override(
        text, "expected a dotted path before '=', e.g. physics.substeps, got \"" + path + "\"");
  Json value;
  try {
    value = parse_json_input<Json>(value_text, /*comments=*/false);
  } catch (const JsonInputError& error) {
    if (error.kind() != JsonInputError::Kind::kSyntax)
      context->fail_override(text, "the value" + (error.field().empty() ? "" : " at " + error.field()) + ": " +
                                       error.problem());
    value = value_text;  // a bare word: the string itself
  }

  Json* node = document;
  const Json* shape = &format();
  std::string pointer;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const std::string& segment = segments[i];
    const bool last = i + 1 == segments.size();
    if (shape->is_object() && shape->contains("*")) {
      // Metric paths contain dots: everything up to a final comparison is the metric.
      std::vector<std::string> rest(segments.begin() + static_cast<long>(i), segments.end());
      std::string op;
      if (rest.size() >= 2 && comparison_symbols().contains(rest.back())) {
        op = rest.back();
        rest.pop_back();
      }
      const std::string metric = join(rest, ".");
      if (!node->is_object())
        context->fail_override(text, pointer + " is " + describe_json(*node) + ", not an object");
      Json& entry = (*node)[metric];
      pointer = child(pointer, metric);
      if (op.empty()) {
        entry = value;
      } else {
        if (entry.is_null()) entry = Json::object();
        if (!entry.is_object())
          context->fail_override(
              text, pointer + " is " + describe_json(entry) + ", not an object of comparisons");
        entry[op] = value;
        pointer = child(pointer, op);
      }
      context->note_override(pointer, text);
      return;
    }
    if (shape->is_object()) {
      if (!node->is_object())
        context->fail_override(text, (pointer.empty() ? "the document" : pointer) + " is " +
                                         describe_json(*node) + ", not an object");
      const auto known = shape->find(segment);
      if (known == shape->end())
        context->fail_override(text, unknown_key(segment, *shape, pointer));
      const std::string next_pointer = child(pointer, segment);
      if (last) {
        (*node)[segment] = value;
        context->note_override(next_pointer, text);
        return;
      }
      if (!node->contains(segment)) {
        const std::string& next = segments[i + 1];
        std::size_t index = 0;
        if (known->is_object()) {
          (*node)[segment] = Json::object();
        } else if (*known == "per_joint" && i + 2 == segments.size() && parse_index(next, &index)) {
          context->defer_element(next_pointer, {index, value, text});
          context->note_override(child(next_pointer, index), text);
          return;
        } else if (known->is_array() || is_array_leaf(*known)) {
          const std::vector<std::string> whole(segments.begin(),
                                               segments.begin() + static_cast<long>(i) + 1);
          context->fail_override(
              text, next_pointer + " is not in the file, so it has no element \"" + next +
                        "\" (set it whole: --set " + join(whole, ".") + "=[...])");
        } else {
          context->fail_override(text,
                                 next_pointer + " is a value; it has no key \"" + next + "\"");
        }
      }
      node = &(*node)[segment];
      shape = &*known;
      pointer = next_pointer;
      continue;
    }
    // An array of the format, or a leaf that holds an array.
    const bool array_leaf = is_array_leaf(*shape);
    if (!shape->is_array() && !array_leaf)
      context->fail_override(text, pointer + " is a value; it has no key \"" + segment + "\"");
    std::size_t index = 0;
    if (!parse_index(segment, &index))
      context->fail_override(
          text, "expected an array index after " + pointer + ", got \"" + segment + "\"");
    if (array_leaf && !last)
      context->fail_override(
          text, child(pointer, index) + " is a number; it has no key \"" + segments[i + 1] + "\"");
    if (*shape == "per_joint" && node->is_number()) {
      context->defer_element(pointer, {index, value, text});
      context->note_override(child(pointer, index), text);
      return;
    }
    if (!node->is_array())
      context->fail_override(text, pointer + " is " + describe_json(*node) + ", not an array");
    if (index >= node->size())
      context->fail_override(text, "index " + segment + " out of range: " + pointer + " has " +
                                       std::to_string(node->size()) + " elements");
    const std::string next_pointer = child(pointer, index);
    if (last) {
      (*node)[index] = value;
      context->note_override(next_pointer, text);
      return;
    }
    node = &(*node)[index];
    shape = &(*shape)[0];
    pointer = next_pointer;
  }
}

// Depth and duplicate keys: description/json_input.h.
Json parse_document(const Context& context, const std::string& text) {
  try {
    return parse_json_input<Json>(text);
  } catch (const JsonInputError& error) {
    context.fail(error.field(), error.problem());
  }
}

// Relative paths: beside the scenario first, then the project root
// (resolve_user_path, description/user_file.h).
fs::path resolve_path(const Node& node, const std::string& path, const std::string& what) {
  if (path.empty()) node.fail("expected the path of " + what + ", got an empty string");
  std::string problem;
  const fs::path found = resolve_user_path(node.context().file(), path, what, "the scenario", &problem);
  if (!problem.empty()) node.fail(problem);
  return found;
}

std::string list_or_none(const std::vector<std::string>& names) {
  return names.empty() ? "none" : join(names, ", ");
}

}  // namespace seabed::scenario_reader
