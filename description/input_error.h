#pragma once
// Errors caused by bad user input (scenario, robot description, CLI argument,
// API request). Tier 1 of the project's error policy: the message names the
// file, the field and what was expected; the CLI prints it and exits 2.

#include <stdexcept>
#include <string>

namespace seabed {

class InputError : public std::runtime_error {
 public:
  // `file` is the path of the offending file (may be empty for CLI or API
  // input), `field` the element, attribute or JSON pointer, `problem` what was
  // wrong and what was expected.
  InputError(std::string file, std::string field, std::string problem);

  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  std::string field_;
  std::string problem_;
};

}  // namespace seabed
