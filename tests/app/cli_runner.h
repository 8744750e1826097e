#pragma once
// Runs the built seabed binary (SEABED_BINARY_ROOT/app/seabed) as a child
// process for the CLI tests: arguments without a shell, a working folder,
// extra environment variables, and optionally a SIGINT once the child has
// printed a marker (never after a fixed delay: a loaded machine or a
// sanitizer build may take any time to get there).

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace seabed::testing {

struct CliResult {
  // The exit status; a death by signal N is 128 + N, as a shell reports it
  // (with `signal` saying so).
  int exit_code = -1;
  int signal = 0;            // the signal that ended the child; 0: it exited
  bool interrupted = false;  // the SIGINT of CliOptions::interrupt_after_output was sent
  std::string out, err;
};

struct CliOptions {
  std::filesystem::path cwd;                      // also where stdout.txt / stderr.txt go
  std::map<std::string, std::string> env;         // set in the child
  // Not empty: send SIGINT once this text is in the child's stdout. If the
  // child ends without printing it, no signal is sent (interrupted stays false).
  std::string interrupt_after_output;
  // Not 0: the child's RLIMIT_FSIZE, with SIGXFSZ ignored, so that a write past
  // this many bytes into any one file fails with EFBIG, as on a full disk.
  unsigned long file_size_limit_bytes = 0;
};

CliResult run_seabed(const std::vector<std::string>& args, const CliOptions& options);

std::string read_file(const std::filesystem::path& path);

}  // namespace seabed::testing
