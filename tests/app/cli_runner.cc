#include "tests/app/cli_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

namespace seabed::testing {

namespace fs = std::filesystem;

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

namespace {

// Waits for `pid` to end, or (with a marker) for the marker in `out_file`,
// then SIGINT, then for the end. Polling the file is a condition wait: it
// asserts nothing about how long the child takes.
int wait_for(pid_t pid, const fs::path& out_file, const std::string& marker, bool* interrupted) {
  int status = 0;
  if (!marker.empty()) {
    while (true) {
      const pid_t done = ::waitpid(pid, &status, WNOHANG);
      if (done == pid) return status;  // ended before the marker: no signal
      if (read_file(out_file).find(marker) != std::string::npos) {
        ::kill(pid, SIGINT);
        *interrupted = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ::waitpid(pid, &status, 0);
  return status;
}

}  // namespace

CliResult run_seabed(const std::vector<std::string>& args, const CliOptions& options) {
  const fs::path binary = fs::path(SEABED_BINARY_ROOT) / "app/seabed";
  const fs::path out_file = options.cwd / "stdout.txt", err_file = options.cwd / "stderr.txt";
  std::vector<std::string> argv_text = {binary.string()};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  // Created before the child starts, so that the marker poll reads this run's output.
  std::ofstream(out_file, std::ios::trunc).close();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(options.cwd.c_str()) != 0) ::_exit(127);
    const int out = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, STDOUT_FILENO);
    ::dup2(err, STDERR_FILENO);
    for (const auto& [name, value] : options.env) ::setenv(name.c_str(), value.c_str(), 1);
    if (options.file_size_limit_bytes > 0) {
      const rlimit limit{options.file_size_limit_bytes, options.file_size_limit_bytes};
      ::signal(SIGXFSZ, SIG_IGN);  // ignored stays ignored across execv
      if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(126);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  CliResult r;
  const int status = wait_for(pid, out_file, options.interrupt_after_output, &r.interrupted);
  if (WIFSIGNALED(status)) {
    r.signal = WTERMSIG(status);
    r.exit_code = 128 + r.signal;
  } else {
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  r.out = read_file(out_file);
  r.err = read_file(err_file);
  return r;
}

}  // namespace seabed::testing
