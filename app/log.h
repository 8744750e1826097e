#pragma once
// The process's diagnostic lines, through spdlog: "COMMAND: TEXT", one line
// each, flushed at once. Information (the addresses `seabed serve` listens on,
// its stop) goes to stdout, where scripts and tests read it; warnings and
// errors go to stderr. What a command reports as its result (the summaries of
// `seabed run` and `seabed sweep`) and the texts of bad input (exit 2,
// cli/main.cc) are not log lines: they are printed as they are.

#include <string>

namespace seabed {

enum class LogLevel { kInfo, kWarning, kError };

// Thread-safe; `command` names the line's source, e.g. "seabed serve".
void log_line(LogLevel level, const std::string& command, const std::string& text);

inline void log_info(const std::string& command, const std::string& text) {
  log_line(LogLevel::kInfo, command, text);
}
inline void log_warning(const std::string& command, const std::string& text) {
  log_line(LogLevel::kWarning, command, text);
}
inline void log_error(const std::string& command, const std::string& text) {
  log_line(LogLevel::kError, command, text);
}

}  // namespace seabed
