#pragma once
// The checked reading of a scenario document (app/scenario_loader.h is its
// one user): the format's shape (kFormat, for the unknown-key check and for
// `--set`), JSON pointers and messages, Range for bounded numbers, the
// Context of one load (file, overrides), the typed Node accessors that fail
// with an InputError naming the pointer, and `--set` applied to the document.
// The scenario's sections (world, trajectory, control, ...) are read in
// scenario_loader.cc with these.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "description/check.h"
#include "description/input_error.h"
#include "description/joint_vector.h"
#include "description/json_input.h"

namespace seabed::scenario_reader {

// Ordered, so that expectations keep the order they were written in.
using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

// The shape of the format (kFormat in scenario_reader.cc), parsed once.
const Json& format();
// "lt" -> "<", "le" -> "<=", "gt" -> ">", "ge" -> ">=".
const std::map<std::string, std::string>& comparison_symbols();

// JSON pointers (RFC 6901).
std::string child(const std::string& pointer, const std::string& key);
std::string child(const std::string& pointer, std::size_t index);
// "at the top level" or "in POINTER".
std::string where(const std::string& pointer);
// A number as people write it: 0.001, 3600, 1e5.
std::string format_number(double x);
std::string join(const std::vector<std::string>& parts, const std::string& separator);
std::vector<std::string> split(const std::string& text, char separator);
// "unknown key "substepz" in /physics (did you mean "substeps"?); keys: ..."
std::string unknown_key(const std::string& key, const Json& object_format, const std::string& pointer);

// A closed or open interval with what it measures, for checks and messages.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
  bool lo_open = false;
  bool hi_open = false;
  std::string what;  // "a duration"
  std::string unit;  // "s"
  bool or_zero = false;  // 0 is allowed too (it means "off", "fixed", "rigid")

  bool contains(double x) const {
    if (or_zero && x == 0.0) return true;
    return std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  std::string expected() const {
    return (or_zero ? "0 or " : "") + what + " in " + (lo_open ? "(" : "[") + format_number(lo) + ", " +
           format_number(hi) + (hi_open ? ")" : "]") + (unit.empty() ? "" : " " + unit);
  }
};

Range closed(double lo, double hi, std::string what, std::string unit);
// Positive quantities take a physical lower bound, not just "> 0": a value
// that passes "> 0" but is no physical size (1e-300 kg) made the plant diverge
// in its first period or divided to infinity. Each use says why its bound.
Range at_least(double lo, double hi, std::string what, std::string unit);
// 0 (off, fixed, rigid) or within [lo, hi].
Range zero_or(double lo, double hi, std::string what, std::string unit);


// What the loader knows while it works: the file (for messages and relative
// paths) and what the overrides set (for messages, and the per-joint elements
// that can only be placed once the robot's joint count is known).
class Context {
 public:
  struct ElementOverride {
    std::size_t index = 0;
    Json value;
    std::string text;
  };

  explicit Context(fs::path file) : file_(std::move(file)) {}

  const fs::path& file() const { return file_; }

  [[noreturn]] void fail(const std::string& pointer, const std::string& problem) const {
    std::string why = problem;
    for (auto it = overridden_.rbegin(); it != overridden_.rend(); ++it) {
      if (pointer == it->first || pointer.starts_with(it->first + "/")) {
        why += " (set by --set " + it->second + ")";
        break;
      }
    }
    throw InputError(file_.string(), pointer, why);
  }

  [[noreturn]] void fail_override(const std::string& text, const std::string& problem) const {
    // A value of 100 kB is not echoed whole.
    constexpr std::size_t kShown = 120;
    throw InputError(file_.string(), "--set " + (text.size() > kShown ? text.substr(0, kShown) + "..." : text),
                     problem);
  }

  void note_override(const std::string& pointer, const std::string& text) {
    overridden_.emplace_back(pointer, text);
  }
  void defer_element(const std::string& pointer, ElementOverride element) {
    element_overrides_[pointer].push_back(std::move(element));
  }
  const std::vector<ElementOverride>& deferred_elements(const std::string& pointer) const {
    static const std::vector<ElementOverride> none;
    const auto it = element_overrides_.find(pointer);
    return it == element_overrides_.end() ? none : it->second;
  }

 private:
  fs::path file_;
  std::vector<std::pair<std::string, std::string>> overridden_;  // pointer, override
  std::map<std::string, std::vector<ElementOverride>> element_overrides_;
};

// A place in the document: a value (or the absence of one) and its pointer.
class Node {
 public:
  Node(const Context& context, const Json* value, std::string pointer, std::string key)
      : context_(&context), value_(value), pointer_(std::move(pointer)), key_(std::move(key)) {}

  bool present() const { return value_ != nullptr; }
  const Json& value() const {
    SEABED_CHECK(value_ != nullptr);
    return *value_;
  }
  const std::string& pointer() const { return pointer_; }
  const std::string& key() const { return key_; }
  const Context& context() const { return *context_; }

  Node operator[](const std::string& key) const {
    const Json* found = nullptr;
    if (value_ != nullptr && value_->is_object()) {
      const auto it = value_->find(key);
      if (it != value_->end()) found = &*it;
    }
    return Node(*context_, found, child(pointer_, key), key);
  }

  [[noreturn]] void fail(const std::string& problem) const { context_->fail(pointer_, problem); }
  [[noreturn]] void fail_expected(const std::string& expected) const {
    fail("expected " + expected + ", got " + describe_json(*value_));
  }
  void require(const std::string& expected) const {
    if (!present()) fail("missing required key \"" + key_ + "\" (" + expected + ")");
  }

  // Absent, or an object.
  void expect_object(const std::string& expected) const {
    if (present() && !value_->is_object()) fail_expected(expected);
  }

  std::vector<Node> elements(const std::string& expected) const {
    std::vector<Node> out;
    if (!present()) return out;
    if (!value_->is_array()) fail_expected(expected);
    for (std::size_t i = 0; i < value_->size(); ++i)
      out.emplace_back(*context_, &(*value_)[i], child(pointer_, i), std::to_string(i));
    return out;
  }

  double number(const Range& range) const {
    require(range.expected());
    if (!value_->is_number() || !range.contains(value_->get<double>()))
      fail_expected(range.expected());
    return value_->get<double>();
  }
  double number_or(double fallback, const Range& range) const {
    return present() ? number(range) : fallback;
  }
  // Type only; the range is checked elsewhere (SupervisorParams::validate).
  double any_number_or(double fallback, const std::string& expected) const {
    if (!present()) return fallback;
    if (!value_->is_number()) fail_expected(expected);
    return value_->get<double>();
  }

  // An integer (JSON Schema counts 8.0 as one too) within [lo, hi].
  double integer_or(double fallback, double lo, double hi, const std::string& expected) const {
    if (!present()) return fallback;
    if (!value_->is_number()) fail_expected(expected);
    const double x = value_->get<double>();
    if (value_->is_number_float() && x != std::floor(x)) fail_expected(expected);
    if (x < lo || x > hi) fail_expected(expected);
    return x;
  }

  bool boolean_or(bool fallback) const {
    if (!present()) return fallback;
    if (!value_->is_boolean()) fail_expected("true or false");
    return value_->get<bool>();
  }

  std::string string_or(const std::string& fallback, const std::string& expected) const {
    if (!present()) return fallback;
    if (!value_->is_string()) fail_expected(expected);
    return value_->get<std::string>();
  }
  std::string nonempty_string(const std::string& expected) const {
    require(expected);
    if (!value_->is_string() || value_->get_ref<const std::string&>().empty())
      fail_expected(expected);
    return value_->get<std::string>();
  }

  Eigen::Vector3d vector3(const Range& component) const {
    const std::string expected = "an array of 3 numbers, each " + component.expected();
    require(expected);
    if (!value_->is_array() || value_->size() != 3) fail_expected(expected);
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v(i) = element(static_cast<std::size_t>(i)).number(component);
    return v;
  }
  Eigen::Vector3d vector3_or(const Eigen::Vector3d& fallback, const Range& component) const {
    return present() ? vector3(component) : fallback;
  }

  // One number for all joints or an array of one per joint, each within
  // ranges[joint]; absent: `fallback`. `keep_single`: a single number stays a
  // vector of size 1 (the ModelErrors convention). Element overrides from
  // `--set ...k_q_Nm_per_rad.2=5` land here, where the joint count is known.
  JointVector per_joint(const JointVector& fallback, const std::vector<Range>& ranges,
                        bool keep_single = false) const {
    const int dof = static_cast<int>(ranges.size());
    const std::string expected =
        ranges[0].expected() + ", one number for all joints or an array of " + std::to_string(dof);
    JointVector v = fallback;
    if (present()) {
      if (value_->is_number()) {
        for (std::size_t i = 0; i < ranges.size(); ++i) {
          const bool same = ranges[i].lo == ranges[0].lo && ranges[i].hi == ranges[0].hi;
          if (!ranges[i].contains(value_->get<double>()))
            fail_expected(ranges[i].expected() +
                          (same ? "" : " for joint " + std::to_string(i + 1)));
        }
        v = JointVector::Constant(keep_single ? 1 : dof, value_->get<double>());
      } else if (value_->is_array()) {
        if (static_cast<int>(value_->size()) != dof)
          fail("expected one value per joint (" + std::to_string(dof) +
               ") or one number for all joints, got " + std::to_string(value_->size()) + " values");
        v.resize(dof);
        for (int i = 0; i < dof; ++i)
          v(i) = element(static_cast<std::size_t>(i)).number(ranges[static_cast<std::size_t>(i)]);
      } else {
        fail_expected(expected);
      }
    }
    for (const Context::ElementOverride& e : context_->deferred_elements(pointer_)) {
      if (static_cast<int>(e.index) >= dof)
        context_->fail_override(e.text, "index " + std::to_string(e.index) +
                                            " out of range: the robot has " + std::to_string(dof) +
                                            " joints");
      if (v.size() != dof) v = JointVector::Constant(dof, v.size() > 0 ? v(0) : 0.0);
      const Range& range = ranges[e.index];
      if (!e.value.is_number() || !range.contains(e.value.get<double>()))
        context_->fail(child(pointer_, e.index),
                       "expected " + range.expected() + ", got " + describe_json(e.value));
      v(static_cast<Eigen::Index>(e.index)) = e.value.get<double>();
    }
    return v;
  }
  JointVector per_joint(const JointVector& fallback, const Range& range, int dof,
                        bool keep_single = false) const {
    return per_joint(fallback, std::vector<Range>(static_cast<std::size_t>(dof), range),
                     keep_single);
  }

 private:
  Node element(std::size_t i) const {
    return Node(*context_, &(*value_)[i], child(pointer_, i), std::to_string(i));
  }

  const Context* context_;
  const Json* value_;
  std::string pointer_;
  std::string key_;
};

// Unknown keys anywhere, before any value is looked at (a typo is the
// likeliest mistake and the most confusing one to see reported as something else).
void check_keys(const Context& context, const Json& value, const Json& shape, const std::string& pointer);
// One `--set PATH=VALUE` applied to the document, checked against the format.
void apply_override(Context* context, Json* document, const std::string& text);
// The document, with depth and duplicate keys checked (description/json_input.h).
Json parse_document(const Context& context, const std::string& text);
// Relative paths: beside the scenario first, then the project root
// (resolve_user_path, description/user_file.h).
fs::path resolve_path(const Node& node, const std::string& path, const std::string& what);
// "a, b, c" or "none".
std::string list_or_none(const std::vector<std::string>& names);

}  // namespace seabed::scenario_reader
