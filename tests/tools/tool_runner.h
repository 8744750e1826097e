#pragma once
// Runs one of the built generators of tools/ through the shell for the tests
// of their command lines: its exit status and what it printed to stdout and
// stderr together. Only for arguments that are refused (or --help), which the
// generators check before they run a single scenario.

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

namespace seabed::testing {

struct ToolExit {
  int status = -1;  // -1: did not start, or ended by a signal
  std::string out;
};

inline ToolExit run_tool(const std::filesystem::path& binary, const std::string& args) {
  const std::string command = "'" + binary.string() + "' " + args + " 2>&1";
  ToolExit e;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return e;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) e.out += buffer;
  const int status = ::pclose(pipe);
  e.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return e;
}

}  // namespace seabed::testing
