#pragma once
// Runs the built seabed binary (SEABED_BINARY_ROOT/app/seabed) as a child
// process for the CLI tests: arguments without a shell, a working folder,
// extra environment variables, and optionally a SIGINT after a delay.

#include <chrono>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace seabed::testing {

struct CliResult {
  int exit_code = -1;  // -1: ended by a signal
  std::string out, err;
};

struct CliOptions {
  std::filesystem::path cwd;                      // also where stdout.txt / stderr.txt go
  std::map<std::string, std::string> env;         // set in the child
  std::chrono::milliseconds interrupt_after{0};   // > 0: send SIGINT then
};

CliResult run_seabed(const std::vector<std::string>& args, const CliOptions& options);

std::string read_file(const std::filesystem::path& path);

}  // namespace seabed::testing
