#pragma once
// The files of a headless run (docs/scenarios.md), written after the run
// from the session's preallocated samples, so the control loop never touches
// a file: metrics.json, timeseries.csv, junit.xml and report.html.
// docs/scenarios.md ("seabed run") describes each file.

#include <filesystem>
#include <ostream>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/metrics.h"
#include "app/safety_recorder.h"
#include "app/scenario.h"
#include "app/session.h"

namespace seabed {

// What a run leaves behind, for the writers.
struct RunRecord {
  const Scenario* scenario = nullptr;
  const Metrics* metrics = nullptr;
  const std::vector<Sample>* samples = nullptr;
  // Why the run stopped before its duration ("diverged at t = ...",
  // "interrupted by SIGINT at t = ..."); empty when it ran to the end.
  std::string stop_reason;
  // The phantoms' and grasped bodies' tracks, in step with the samples (null:
  // none recorded, e.g. a live recording).
  const SafetyRecorder* tracks = nullptr;
};

// Metrics::to_json() plus "incomplete": true when the run was cut short
// (diverged or interrupted), false otherwise.
nlohmann::json metrics_document(const Metrics& metrics);

// metrics.json as seabed run writes it (and the Python Session returns it):
// metrics_document() plus "robot" (recorded_robot of the scenario's URDF).
nlohmann::json metrics_file_document(const Metrics& metrics, const Scenario& scenario);

// metrics.json's "robot": the run's URDF relative to the data folder
// (resource_root(), e.g. "assets/robots/biorob_x5/biorob_x5.urdf") when it
// lies inside it, else its path as the scenario resolved it. `seabed serve
// --replay` draws that robot.
std::string recorded_robot(const std::filesystem::path& urdf);

// timeseries.csv: the header (names with units, 1-based joint numbers), then
// every `every`-th control period (the first, the (every+1)-th, ...). Numbers
// in the shortest text that reads back to the same double; the supervisor's
// mode and disarm reason as to_string() names (the reason empty when armed or
// in contact mode). With `tracks`,
// after the samples' columns: per phantom its force, speed and position
// (phantom_<name>_force_N, _speed_m_per_s, _x_m, _y_m, _z_m) and per grasped
// body its pose and whether it is held (object_<name>_x_m ... _qw, _grasped);
// a name that needs it is quoted as CSV quotes (RFC 4180).
std::string timeseries_csv_header(int dof, const SafetyRecorder* tracks = nullptr);

// The same time series value by value, for readers that want numbers rather
// than text (the Python module): timeseries_column_names() are the header's
// names unquoted, and visit_timeseries_row() hands period k's values to the
// sink in that order, the CSV's one definition of its columns. Flags come as
// numbers 0 and 1; timeseries_column_is_text() names the columns that come as
// text (supervisor_mode, disarm_reason).
class TimeseriesSink {
 public:
  virtual ~TimeseriesSink() = default;
  virtual void number(double value) = 0;
  virtual void text(const std::string& value) = 0;
};
std::vector<std::string> timeseries_column_names(int dof, const SafetyRecorder* tracks = nullptr);
bool timeseries_column_is_text(const std::string& name);
void visit_timeseries_row(const std::vector<Sample>& samples, std::size_t k, const SafetyRecorder* tracks,
                          TimeseriesSink* sink);
// The same text handed to `out` in pieces of about 64 KiB (write_run_files
// streams it into the file), or as one string.
void stream_timeseries_csv(const std::vector<Sample>& samples, int dof, int every, const SafetyRecorder* tracks,
                           const std::function<void(std::string_view)>& out);
std::string timeseries_csv(const std::vector<Sample>& samples, int dof, int every,
                           const SafetyRecorder* tracks = nullptr);
void write_timeseries_csv(const std::vector<Sample>& samples, int dof, int every, std::ostream* out,
                          const SafetyRecorder* tracks = nullptr);

// junit.xml: one testsuite named after the scenario; a testcase "run completes"
// (failing with the stop reason when the run was cut short), one per verdict
// rule (Metrics::checks, failing with its reason), then one per expectation,
// failing with "measured X, expected OP Y".
std::string junit_xml(const RunRecord& record);

// Writes the four files into `dir` (created if needed), each with
// write_file_durably (app/output_file.h). All four or none: when one cannot be
// written, the ones this call already wrote are removed (and `dir`, if this
// call created it and it is empty), and OutputError names the file and the
// reason (the CLI exits 2).
void write_run_files(const RunRecord& record, const std::filesystem::path& dir, int csv_every);

// Text for XML and HTML: & < > " ' escaped, and characters XML 1.0 cannot
// hold (control characters other than tab, LF and CR) replaced by '?'.
std::string escape_markup(const std::string& text);

}  // namespace seabed
