#include "description/json_input.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>
#include <vector>

namespace seabed {
namespace {

// A pointer 64 levels deep under long keys would fill the screen.
std::string shorten(std::string pointer) {
  constexpr std::size_t kMax = 240;
  if (pointer.size() > kMax) pointer = pointer.substr(0, kMax) + "...";
  return pointer;
}

// nlohmann's message without its "[json.exception...] parse error at ...:"
// prefix, whose position is computed here (its column is off with comments).
std::string parse_problem(const std::string& what) {
  const auto at = what.find("parse error");
  if (at == std::string::npos) return what;
  const auto colon = what.find(": ", at);
  return colon == std::string::npos ? what : what.substr(colon + 2);
}

// The 1-based byte offset of the opening bracket that goes one level past
// the limit, skipping strings (and comments): only run to name the place.
std::size_t too_deep_at(const std::string& text, bool comments) {
  int depth = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      for (++i; i < text.size() && text[i] != '"'; ++i)
        if (text[i] == '\\') ++i;
    } else if (comments && c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
      i = text.find('\n', i);
      if (i == std::string::npos) return 0;
    } else if (comments && c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      i = text.find("*/", i + 2);
      if (i == std::string::npos) return 0;
      ++i;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) return i + 1;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return 0;
}

// Raised inside the parse by the callback; turned into JsonInputError.
struct Stop {
  JsonInputError::Kind kind;
  std::string pointer;
  std::string key;
  double value = 0.0;  // kSubnormal: the number
};

// Tracks where the parser is (a JSON pointer) to name a repeated key or the
// place the nesting passed the limit.
template <class Json>
class Checks {
 public:
  bool operator()(int /*depth*/, typename Json::parse_event_t event, Json& parsed) {
    using Event = typename Json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        if (frames_.size() >= static_cast<std::size_t>(kMaxJsonDepth))
          throw Stop{JsonInputError::Kind::kTooDeep, pointer(), {}};
        frames_.push_back({event == Event::object_start, {}, {}, 0});
        break;
      case Event::key: {
        Frame& frame = frames_.back();
        frame.key = parsed.template get<std::string>();
        if (!frame.keys.insert(frame.key).second)
          throw Stop{JsonInputError::Kind::kDuplicateKey, pointer(), frame.key};
        break;
      }
      case Event::object_end:
      case Event::array_end:
        frames_.pop_back();
        element_done();
        break;
      case Event::value:
        // A subnormal double (below 2.2e-308 in magnitude, not 0) is no
        // physical quantity; as a mass, a scale or an area it passed "> 0"
        // checks and then diverged or divided to infinity.
        if (parsed.is_number_float() && std::fpclassify(parsed.template get<double>()) == FP_SUBNORMAL)
          throw Stop{JsonInputError::Kind::kSubnormal, pointer(), {}, parsed.template get<double>()};
        element_done();
        break;
    }
    return true;
  }

 private:
  struct Frame {
    bool object;
    std::set<std::string> keys;
    std::string key;    // object: the current key
    std::size_t index;  // array: the current element
  };

  void element_done() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
  }
  std::string pointer() const {
    std::string p;
    for (const Frame& frame : frames_)
      p += "/" + (frame.object ? json_pointer_token(frame.key) : std::to_string(frame.index));
    return p;
  }

  std::vector<Frame> frames_;
};

}  // namespace

JsonInputError::JsonInputError(Kind kind, std::string field, std::string problem)
    : std::runtime_error(field.empty() ? problem : field + ": " + problem),
      kind_(kind),
      field_(std::move(field)),
      problem_(std::move(problem)) {}

std::string JsonInputError::message() const { return what(); }

std::string json_line_and_column(const std::string& text, std::size_t byte) {
  const std::size_t index = std::min(byte > 0 ? byte - 1 : 0, text.size());
  const std::size_t line = 1 + static_cast<std::size_t>(std::count(
                                   text.begin(), text.begin() + static_cast<long>(index), '\n'));
  const std::size_t line_start = index == 0 ? 0 : text.rfind('\n', index - 1);
  const std::size_t column =
      line_start == std::string::npos || index == 0 ? index + 1 : index - line_start;
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

template <class Json>
Json parse_json_input(const std::string& text, bool comments) {
  using Kind = JsonInputError::Kind;
  try {
    return Json::parse(text, Checks<Json>(), /*allow_exceptions=*/true, comments);
  } catch (const Stop& stop) {
    if (stop.kind == Kind::kSubnormal) {
      char number[32];
      std::snprintf(number, sizeof number, "%g", stop.value);
      throw JsonInputError(stop.kind, shorten(stop.pointer),
                           std::string("expected 0 or a number of magnitude at least 2.2e-308, got the subnormal ") +
                               number + " (no physical quantity is that small: a typo for 0, or a wrong unit?)");
    }
    if (stop.kind == Kind::kDuplicateKey)
      throw JsonInputError(stop.kind, shorten(stop.pointer),
                           "duplicate key \"" + stop.key.substr(0, 80) + "\" (each key may appear once)");
    const std::size_t at = too_deep_at(text, comments);
    throw JsonInputError(stop.kind, shorten(stop.pointer.empty() ? "/" : stop.pointer),
                         "nested deeper than " + std::to_string(kMaxJsonDepth) +
                             " objects and arrays" +
                             (at > 0 ? " (at " + json_line_and_column(text, at) + ")" : "") +
                             ": expected at most " + std::to_string(kMaxJsonDepth) + " levels");
  } catch (const typename Json::parse_error& error) {
    throw JsonInputError(Kind::kSyntax, json_line_and_column(text, error.byte),
                         parse_problem(error.what()));
  } catch (const typename Json::out_of_range& error) {
    // A number too large for a double: "number overflow parsing '1e400'".
    std::string problem = error.what();
    const auto bracket = problem.find(']');
    if (bracket != std::string::npos && bracket + 2 <= problem.size()) problem = problem.substr(bracket + 2);
    std::string field;
    const auto open = problem.find('\'');
    const auto close = problem.rfind('\'');
    if (open != std::string::npos && close > open) {
      const auto at = text.find(problem.substr(open + 1, close - open - 1));
      if (at != std::string::npos) field = json_line_and_column(text, at + 1);
    }
    throw JsonInputError(Kind::kNumberOverflow, field, problem);
  }
}

template nlohmann::json parse_json_input<nlohmann::json>(const std::string&, bool);
template nlohmann::ordered_json parse_json_input<nlohmann::ordered_json>(const std::string&, bool);

template <class Json>
std::string describe_json(const Json& value) {
  std::string text = value.dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  switch (value.type()) {
    case Json::value_t::string:
      return "the string " + text;
    case Json::value_t::array:
      return "an array " + text;
    case Json::value_t::object:
      return "an object " + text;
    default:
      return text;  // numbers, true/false, null: as written
  }
}

template std::string describe_json<nlohmann::json>(const nlohmann::json&);
template std::string describe_json<nlohmann::ordered_json>(const nlohmann::ordered_json&);

std::string json_pointer_token(const std::string& key) {
  std::string escaped;
  for (const char c : key) {
    if (c == '~')
      escaped += "~0";
    else if (c == '/')
      escaped += "~1";
    else
      escaped += c;
  }
  return escaped;
}

}  // namespace seabed
