// `seabed serve` as a process: bad input exits 2 naming the option, a signal
// shuts it down cleanly with exit 0.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <regex>

#include "tests/app/cli_runner.h"
#include "tests/web/web_test_support.h"

namespace seabed::testing {
namespace {

namespace fs = std::filesystem;

fs::path work_dir(const std::string& name) {
  const fs::path dir = fs::path(SEABED_BINARY_ROOT) / "tests/web" / name;
  fs::create_directories(dir);
  return dir;
}

TEST(ServeCommand, RefusesBadOptionsWithExit2NamingTheOption) {
  const CliOptions options{work_dir("serve_bad"), {}, {}};
  const CliResult bind = run_seabed({"serve", "--port", "0", "--bind", "0.0.0.0"}, options);
  EXPECT_EQ(bind.exit_code, 2);
  EXPECT_NE(bind.err.find("--bind"), std::string::npos) << bind.err;
  EXPECT_NE(bind.err.find("--token"), std::string::npos) << bind.err;
  const CliResult scale = run_seabed({"serve", "--port", "0", "--time-scale", "50"}, options);
  EXPECT_EQ(scale.exit_code, 2);
  EXPECT_NE(scale.err.find("--time-scale"), std::string::npos) << scale.err;
  const CliResult port = run_seabed({"serve", "--port", "70000"}, options);
  EXPECT_EQ(port.exit_code, 2);
  EXPECT_NE(port.err.find("--port"), std::string::npos) << port.err;
  const CliResult set = run_seabed({"serve", "--port", "0", "--set", "control.treshold_N=5"}, options);
  EXPECT_EQ(set.exit_code, 2);
  EXPECT_NE(set.err.find("treshold_N"), std::string::npos) << set.err;
  const CliResult missing = run_seabed({"serve", "no_such_scenario.json", "--port", "0"}, options);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no_such_scenario.json"), std::string::npos) << missing.err;
  const CliResult controller = run_seabed({"serve", "--port", "0", "--controller", "fancy"}, options);
  EXPECT_EQ(controller.exit_code, 2);
}

// The child process, stopped with SIGTERM (once) and reaped whatever the test does.
struct Child {
  pid_t pid = -1;
  int status = 0;
  bool reaped = false;
  int stop() {
    if (!reaped) {
      ::kill(pid, SIGTERM);
      ::waitpid(pid, &status, 0);
      reaped = true;
    }
    return status;
  }
  ~Child() { stop(); }
};

TEST(ServeCommand, PrintsItsAddressesServesAndStopsCleanlyOnSigterm) {
  const fs::path dir = work_dir("serve_run");
  const fs::path out = dir / "stdout.txt";
  fs::remove(out);  // no addresses of an earlier run
  const fs::path binary = fs::path(SEABED_BINARY_ROOT) / "app/seabed";
  Child child;
  child.pid = ::fork();
  if (child.pid == 0) {
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, STDOUT_FILENO);
    ::execl(binary.c_str(), binary.c_str(), "serve", "--port", "0", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::smatch match;
  std::string text;
  const std::regex line(R"(seabed serve: http://127\.0\.0\.1:(\d+)/ \(WebSocket ws://127\.0\.0\.1:(\d+)/\))");
  ASSERT_TRUE(eventually([&] {
    text = read_file(out);
    return std::regex_search(text, match, line);
  }, 60000)) << text;
  httplib::Client http("127.0.0.1", std::stoi(match[1]));
  http.set_read_timeout(20, 0);
  auto health = http.Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  web::WsClient client;
  EXPECT_TRUE(client.connect("ws://127.0.0.1:" + match[2].str() + "/", 10000));
  const int status = child.stop();
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NE(read_file(out).find("stopped by signal 15"), std::string::npos);
}

}  // namespace
}  // namespace seabed::testing
