#include "app/log.h"

#include <cstdio>
#include <map>
#include <memory>
#include <mutex>

#include <spdlog/logger.h>
#include <spdlog/sinks/base_sink.h>

namespace seabed {
namespace {

// Information to stdout, warnings and errors to stderr, through the C streams
// (so that a line keeps its place among the printf lines of the same stream).
class SplitSink final : public spdlog::sinks::base_sink<std::mutex> {
 protected:
  void sink_it_(const spdlog::details::log_msg& message) override {
    spdlog::memory_buf_t line;
    formatter_->format(message, line);
    std::FILE* stream = message.level >= spdlog::level::warn ? stderr : stdout;
    std::fwrite(line.data(), 1, line.size(), stream);
    std::fflush(stream);
  }
  void flush_() override {
    std::fflush(stdout);
    std::fflush(stderr);
  }
};

spdlog::logger& logger_for(const std::string& command) {
  static std::mutex mutex;
  static const auto sink = [] {
    auto s = std::make_shared<SplitSink>();
    s->set_pattern("%n: %v");  // the logger's name is the command
    return s;
  }();
  static std::map<std::string, std::shared_ptr<spdlog::logger>> loggers;
  const std::lock_guard<std::mutex> lock(mutex);
  std::shared_ptr<spdlog::logger>& logger = loggers[command];
  if (!logger) {
    logger = std::make_shared<spdlog::logger>(command, sink);
    logger->set_level(spdlog::level::info);
    logger->flush_on(spdlog::level::info);
  }
  return *logger;
}

spdlog::level::level_enum level_of(LogLevel level) {
  switch (level) {
    case LogLevel::kInfo:
      return spdlog::level::info;
    case LogLevel::kWarning:
      return spdlog::level::warn;
    case LogLevel::kError:
      break;
  }
  return spdlog::level::err;
}

}  // namespace

void log_line(LogLevel level, const std::string& command, const std::string& text) {
  logger_for(command).log(level_of(level), "{}", text);
}

}  // namespace seabed
