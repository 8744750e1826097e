#pragma once
// The one parser of JSON that comes from a user: scenario and sweep files,
// `--set` values, the drive-data and body-region files, and the server's
// WebSocket messages and HTTP bodies. On top of nlohmann's parser it refuses
//  - nesting deeper than kMaxJsonDepth objects and arrays (a text of 60,000
//    opening brackets used to crash the process: stack overflow in the
//    recursive copies and walks of the parsed tree), and stops at once, so a
//    10-million-level text costs no more than a 64-level one;
//  - a key that appears twice in one object (nlohmann keeps the last one
//    without a word, so the first would be silently ignored);
//  - a subnormal number (1e-320: not 0, yet below the smallest normal
//    double), which no physical quantity is and which passed "> 0" checks.
// Both are found during the parse (nlohmann's callback), which keeps a JSON
// pointer of where it is to name the place.

#include <cstddef>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace seabed {

// Objects and arrays inside one another, the outermost counting as 1.
// Scenario files nest 5 deep; 64 leaves room for any hand-written input.
inline constexpr int kMaxJsonDepth = 64;

// What was wrong and where: `field` is a JSON pointer (depth, duplicate key,
// subnormal number)
// or "line L, column C" (syntax, number overflow); `problem` says what.
class JsonInputError : public std::runtime_error {
 public:
  enum class Kind { kSyntax, kTooDeep, kDuplicateKey, kNumberOverflow, kSubnormal };
  JsonInputError(Kind kind, std::string field, std::string problem);

  Kind kind() const { return kind_; }
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }
  // "field: problem", or the problem alone without a field.
  std::string message() const;

 private:
  Kind kind_;
  std::string field_;
  std::string problem_;
};

// Parses `text` (comments allowed when `comments`). Throws JsonInputError.
// Json is nlohmann::json or nlohmann::ordered_json.
template <class Json>
Json parse_json_input(const std::string& text, bool comments = true);

extern template nlohmann::json parse_json_input<nlohmann::json>(const std::string&, bool);
extern template nlohmann::ordered_json parse_json_input<nlohmann::ordered_json>(const std::string&, bool);

// A JSON pointer token (RFC 6901): "~" as "~0", "/" as "~1".
std::string json_pointer_token(const std::string& key);

// A value as a message about bad input quotes it: "the string \"x\"", "an
// array [...]", "an object {...}"; a number, true, false or null as written.
// Cut at 60 characters. Json is nlohmann::json or nlohmann::ordered_json.
template <class Json>
std::string describe_json(const Json& value);

extern template std::string describe_json<nlohmann::json>(const nlohmann::json&);
extern template std::string describe_json<nlohmann::ordered_json>(const nlohmann::ordered_json&);

// "line L, column C" of the 1-based byte offset `byte` of `text`.
std::string json_line_and_column(const std::string& text, std::size_t byte);

}  // namespace seabed
