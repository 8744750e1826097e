#pragma once
// `seabed serve [SCENARIO]` on the command line (docs/serve.md): the options
// of ServeOptions, registered on the seabed CLI11 app. run() serves until
// SIGINT or SIGTERM and returns the exit code: 0 after a clean shutdown, 2
// for bad input (the message names the option or the file and field).

#include <CLI/CLI.hpp>

#include "web/server.h"

namespace seabed::web {

class ServeCommand {
 public:
  explicit ServeCommand(CLI::App& app);
  bool selected() const { return static_cast<bool>(*command_); }
  // Throws InputError for bad input (main prints it and exits 2).
  int run();

 private:
  CLI::App* command_ = nullptr;
  ServeOptions options_;
  std::string scenario_, replay_, root_;
};

}  // namespace seabed::web
