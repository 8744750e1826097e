// The process's log lines (app/log.cc): "COMMAND: TEXT", information on
// stdout, warnings and errors on stderr, the text taken as it is.

#include "app/log.h"

#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

namespace seabed {
namespace {

using ::testing::internal::CaptureStderr;
using ::testing::internal::CaptureStdout;
using ::testing::internal::GetCapturedStderr;
using ::testing::internal::GetCapturedStdout;

TEST(Log, InformationGoesToStdoutAndWarningsAndErrorsToStderrAsCommandColonText) {
  CaptureStdout();
  CaptureStderr();
  log_info("seabed serve", "http://127.0.0.1:8080/ (WebSocket ws://127.0.0.1:8081/)");
  log_warning("seabed sweep merge", "--partial: 2 of 4 runs missing (runs 1, 3)");
  log_error("seabed sweep", "stopped: disk full");
  const std::string out = GetCapturedStdout(), err = GetCapturedStderr();
  EXPECT_EQ(out, "seabed serve: http://127.0.0.1:8080/ (WebSocket ws://127.0.0.1:8081/)\n");
  EXPECT_EQ(err, "seabed sweep merge: --partial: 2 of 4 runs missing (runs 1, 3)\n"
                 "seabed sweep: stopped: disk full\n");
}

TEST(Log, TakesTheTextAsItIsWithNoFormatting) {
  CaptureStdout();
  log_info("seabed", "{} {0} %s %n {:>10}");
  EXPECT_EQ(GetCapturedStdout(), "seabed: {} {0} %s %n {:>10}\n");
}

TEST(Log, LinesFromSeveralThreadsStayWhole) {
  CaptureStderr();
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([t] {
      for (int k = 0; k < 50; ++k) log_warning("thread " + std::to_string(t), std::string(40, 'a' + static_cast<char>(t)));
    });
  for (std::thread& t : threads) t.join();
  const std::string err = GetCapturedStderr();
  std::size_t lines = 0, start = 0;
  for (std::size_t end = err.find('\n'); end != std::string::npos; end = err.find('\n', start)) {
    const std::string line = err.substr(start, end - start);
    ASSERT_EQ(line.size(), std::string("thread 0: ").size() + 40) << line;
    const char c = line[7];
    EXPECT_EQ(line.substr(10), std::string(40, static_cast<char>('a' + (c - '0')))) << line;
    ++lines;
    start = end + 1;
  }
  EXPECT_EQ(lines, 200u);
}

}  // namespace
}  // namespace seabed
