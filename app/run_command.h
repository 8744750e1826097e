#pragma once
// `seabed run SCENARIO`: loads the scenario with its overrides, runs one
// session headless, prints a summary table and writes metrics.json,
// timeseries.csv, junit.xml and report.html (app/recorder.h) into the output
// folder. Exit codes in main.cc's header and docs/scenarios.md.

#include <filesystem>
#include <string>
#include <vector>

#include "app/recorder.h"

namespace seabed {

struct RunOptions {
  std::filesystem::path scenario;
  std::string controller;               // "basic", "extended" or empty: the file's
  std::filesystem::path out_dir;        // empty: out/<scenario name>-<controller>
  std::vector<std::string> overrides;   // --set path=value, in order
  int csv_every = 1;                    // timeseries.csv holds every n-th control period
};

// The --set list the scenario is loaded with: the overrides, then
// control.controller=<controller> when one is given (so --controller wins).
// It sets nothing else: control.contact_mode stays as the file has it.
std::vector<std::string> run_overrides(const RunOptions& options);

// Steps the session to its end or until SIGINT/SIGTERM (checked between
// control periods, with an InterruptGuard alive in the caller). Returns the
// signal that stopped the run, 0 if none; session->finish() gives the metrics.
int run_until_done_or_signal(Session* session);

// Why a run stopped early: the divergence or the signal, with the time; empty
// when it ran to its duration.
std::string stop_reason(const Metrics& metrics, int signal_number);

// `text` as one folder name: characters other than letters, digits, '-', '_'
// and '.' become '_'.
std::string folder_name(const std::string& text);

// The table `seabed run` prints.
std::string run_summary(const RunRecord& record, const std::filesystem::path& out_dir);

// The whole command; returns the exit code (0 every expectation and verdict
// rule holds, 1 one failed or the run diverged, 130 stopped by a signal). Throws InputError for
// bad input before anything is written.
int run_command(const RunOptions& options);

}  // namespace seabed
