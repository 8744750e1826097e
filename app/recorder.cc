#include "app/recorder.h"

#include <charconv>
#include <exception>
#include <functional>
#include <future>
#include <string_view>
#include <sstream>

#include "app/output_file.h"
#include "app/report.h"
#include "description/resources.h"

namespace seabed {
namespace fs = std::filesystem;
namespace {

void append_number(std::string* out, double value) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out->append(buffer, error == std::errc() ? end : buffer);
}

std::string shortest(double value) {
  std::string text;
  append_number(&text, value);
  return text;
}

void add_joint_names(std::vector<std::string>* names, const char* stem, const char* unit, int dof) {
  for (int i = 1; i <= dof; ++i) names->push_back(std::string(stem) + std::to_string(i) + "_" + unit);
}

void add_axis_names(std::vector<std::string>* names, const char* stem, const char* unit) {
  for (const char* axis : {"x", "y", "z"}) names->push_back(std::string(stem) + axis + "_" + unit);
}

template <typename Vector>
void visit_values(TimeseriesSink* sink, const Vector& values) {
  for (Eigen::Index i = 0; i < values.size(); ++i) sink->number(values(i));
}

// One header cell, quoted when the name holds a comma, a quote or a line break.
void append_cell_name(std::string* out, const std::string& name) {
  if (name.find_first_of(",\"\r\n") == std::string::npos) {
    *out += name;
    return;
  }
  *out += '"';
  for (const char c : name) {
    if (c == '"') *out += '"';
    *out += c;
  }
  *out += '"';
}

// A row of timeseries.csv, value by value.
class CsvRowSink : public TimeseriesSink {
 public:
  explicit CsvRowSink(std::string* row) : row_(row) {}
  void start_row() { first_ = true; }
  void number(double value) override {
    separate();
    append_number(row_, value);
  }
  void text(const std::string& value) override {
    separate();
    *row_ += value;
  }

 private:
  void separate() {
    if (!first_) *row_ += ',';
    first_ = false;
  }
  std::string* row_;
  bool first_ = true;
};

}  // namespace

nlohmann::json metrics_document(const Metrics& metrics) {
  nlohmann::json j = metrics.to_json();
  j["incomplete"] = !metrics.complete;
  return j;
}

nlohmann::json metrics_file_document(const Metrics& metrics, const Scenario& scenario) {
  nlohmann::json j = metrics_document(metrics);
  j["robot"] = recorded_robot(scenario.robot);
  return j;
}

std::string recorded_robot(const fs::path& urdf) {
  std::error_code data_error, file_error;
  const fs::path data = fs::weakly_canonical(resource_root(), data_error);
  const fs::path file = fs::weakly_canonical(urdf, file_error);
  const fs::path relative = file.lexically_relative(data);
  if (!data_error && !file_error && !relative.empty() && *relative.begin() != "..") return relative.generic_string();
  return urdf.generic_string();
}

std::vector<std::string> timeseries_column_names(int dof, const SafetyRecorder* tracks) {
  std::vector<std::string> n = {"t_s"};
  add_joint_names(&n, "q", "rad", dof);
  add_joint_names(&n, "q_d", "rad", dof);
  add_joint_names(&n, "theta_j", "rad", dof);
  add_joint_names(&n, "tau_m", "Nm", dof);
  add_joint_names(&n, "tau_c", "Nm", dof);
  add_joint_names(&n, "tau_el_hat", "Nm", dof);
  add_joint_names(&n, "tau_el_true", "Nm", dof);
  add_joint_names(&n, "tau_ext_hat", "Nm", dof);
  add_axis_names(&n, "f_ext_hat_", "N");
  add_axis_names(&n, "f_contact_", "N");
  add_axis_names(&n, "tool_", "m");
  add_axis_names(&n, "tool_d_", "m");
  for (const char* flag : {"contact_mode", "in_contact", "time_rate", "speed_allowed_m_per_s", "supervisor_mode",
                           "disarm_reason", "f_ext_valid"})
    n.push_back(flag);
  if (tracks != nullptr) {
    for (const PhantomTrack& p : tracks->phantoms())
      for (const char* column : {"force_N", "speed_m_per_s", "x_m", "y_m", "z_m"})
        n.push_back("phantom_" + p.name + "_" + column);
    for (const ObjectTrack& o : tracks->objects())
      for (const char* column : {"x_m", "y_m", "z_m", "qx", "qy", "qz", "qw", "grasped"})
        n.push_back("object_" + o.name + "_" + column);
  }
  return n;
}

bool timeseries_column_is_text(const std::string& name) {
  return name == "supervisor_mode" || name == "disarm_reason";
}

void visit_timeseries_row(const std::vector<Sample>& samples, std::size_t k, const SafetyRecorder* tracks,
                          TimeseriesSink* sink) {
  const Sample& s = samples[k];
  sink->number(s.t_s);
  visit_values(sink, s.q_rad);
  visit_values(sink, s.q_d_rad);
  visit_values(sink, s.theta_j_rad);
  visit_values(sink, s.tau_m_Nm);
  visit_values(sink, s.tau_c_Nm);
  visit_values(sink, s.tau_el_hat_Nm);
  visit_values(sink, s.tau_el_true_Nm);
  visit_values(sink, s.tau_ext_hat_Nm);
  visit_values(sink, s.f_ext_hat_N);
  visit_values(sink, s.f_contact_true_N);
  visit_values(sink, s.tool_m);
  visit_values(sink, s.tool_d_m);
  sink->number(s.contact_mode ? 1.0 : 0.0);
  sink->number(s.in_contact ? 1.0 : 0.0);
  sink->number(s.time_rate);
  sink->number(s.speed_allowed_m_per_s);
  sink->text(to_string(s.supervisor_mode));
  sink->text(to_string(s.disarm_reason));
  sink->number(s.f_ext_valid ? 1.0 : 0.0);
  if (tracks == nullptr) return;
  // The tracks' values of period k (zeros past their end: a run stopped early).
  for (const PhantomTrack& p : tracks->phantoms()) {
    const bool have = k < p.force_N.size();
    sink->number(have ? p.force_N[k] : 0.0);
    sink->number(have ? p.velocity_m_per_s[k].norm() : 0.0);
    visit_values(sink, have ? p.position_m[k] : Eigen::Vector3d::Zero());
  }
  for (const ObjectTrack& o : tracks->objects()) {
    const bool have = k < o.pose.size();
    const Eigen::Isometry3d pose = have ? o.pose[k] : Eigen::Isometry3d::Identity();
    const Eigen::Quaterniond q(pose.rotation());
    visit_values(sink, pose.translation());
    visit_values(sink, Eigen::Vector4d(q.x(), q.y(), q.z(), q.w()));
    sink->number(have && o.grasped[k] ? 1.0 : 0.0);
  }
}

std::string timeseries_csv_header(int dof, const SafetyRecorder* tracks) {
  std::string h;
  for (const std::string& name : timeseries_column_names(dof, tracks)) {
    if (!h.empty()) h += ',';
    append_cell_name(&h, name);
  }
  h += '\n';
  return h;
}

void stream_timeseries_csv(const std::vector<Sample>& samples, int dof, int every, const SafetyRecorder* tracks,
                           const std::function<void(std::string_view)>& out) {
  // One buffer of about 64 KiB, handed on and reused: the file is never held
  // whole (a long run's CSV is megabytes, and fresh memory costs a page fault
  // per 4 KiB).
  constexpr std::size_t kChunk = 64 * 1024;
  std::string buffer = timeseries_csv_header(dof, tracks);
  buffer.reserve(kChunk + 16 * 1024);
  CsvRowSink sink(&buffer);
  for (std::size_t k = 0; k < samples.size(); k += static_cast<std::size_t>(every)) {
    sink.start_row();
    visit_timeseries_row(samples, k, tracks, &sink);
    buffer += '\n';
    if (buffer.size() >= kChunk) {
      out(buffer);
      buffer.clear();
    }
  }
  if (!buffer.empty()) out(buffer);
}

std::string timeseries_csv(const std::vector<Sample>& samples, int dof, int every, const SafetyRecorder* tracks) {
  std::string csv;
  stream_timeseries_csv(samples, dof, every, tracks, [&](std::string_view piece) { csv += piece; });
  return csv;
}

void write_timeseries_csv(const std::vector<Sample>& samples, int dof, int every, std::ostream* out,
                          const SafetyRecorder* tracks) {
  stream_timeseries_csv(samples, dof, every, tracks,
                        [&](std::string_view piece) { out->write(piece.data(), static_cast<std::streamsize>(piece.size())); });
}

std::string escape_markup(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: {
        const auto byte = static_cast<unsigned char>(c);
        out += (byte < 0x20 && c != '\t' && c != '\n' && c != '\r') ? '?' : c;
      }
    }
  }
  return out;
}

std::string junit_xml(const RunRecord& record) {
  const Scenario& scenario = *record.scenario;
  const Metrics& metrics = *record.metrics;
  const std::vector<ExpectationResult> results =
      evaluate_expectations(scenario.expect, metrics.to_json());
  const std::string classname = escape_markup(metrics.scenario + "." + metrics.controller);
  int failures = record.stop_reason.empty() ? 0 : 1;
  for (const ExpectationResult& r : results) failures += r.pass ? 0 : 1;
  for (const VerdictCheck& c : metrics.checks) failures += c.pass ? 0 : 1;
  const std::size_t tests = results.size() + 1 + metrics.checks.size();

  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x << "<testsuites tests=\"" << tests << "\" failures=\"" << failures << "\">\n";
  x << "  <testsuite name=\"" << escape_markup(metrics.scenario) << "\" tests=\""
    << tests << "\" failures=\"" << failures << "\" errors=\"0\" skipped=\"0\" time=\""
    << metrics.wall_time_s << "\">\n";
  x << "    <testcase name=\"run completes\" classname=\"" << classname << "\" time=\""
    << metrics.wall_time_s << "\"";
  if (record.stop_reason.empty()) {
    x << "/>\n";
  } else {
    x << ">\n      <failure message=\"" << escape_markup(record.stop_reason) << "\">"
      << escape_markup(record.stop_reason) << "</failure>\n    </testcase>\n";
  }
  // The verdict rules (docs/safety.md), then the scenario's expectations.
  for (const VerdictCheck& c : metrics.checks) {
    x << "    <testcase name=\"" << escape_markup(c.name) << "\" classname=\"" << classname << "\" time=\"0\"";
    if (c.pass) {
      x << "/>\n";
      continue;
    }
    x << ">\n      <failure message=\"" << escape_markup(c.reason) << "\">" << escape_markup(c.reason)
      << "</failure>\n    </testcase>\n";
  }
  for (const ExpectationResult& r : results) {
    const Expectation& e = r.expectation;
    x << "    <testcase name=\"" << escape_markup(e.text) << "\" classname=\"" << classname
      << "\" time=\"0\"";
    if (r.pass) {
      x << "/>\n";
      continue;
    }
    const std::string expected = "expected " + comparison_symbol(e.op) + " " + shortest(e.value);
    const std::string why = r.found ? "measured " + shortest(r.measured) + ", " + expected
                                    : "no numeric metric '" + e.metric + "' in metrics.json, " + expected;
    x << ">\n      <failure message=\"" << escape_markup(why) << "\">"
      << escape_markup(e.text + ": " + why) << "</failure>\n    </testcase>\n";
  }
  x << "  </testsuite>\n</testsuites>\n";
  return x.str();
}

void write_run_files(const RunRecord& record, const fs::path& dir, int csv_every) {
  std::error_code error;
  const bool folder_existed = fs::exists(dir, error) || error;  // unsure: never remove it
  error.clear();
  fs::create_directories(dir, error);
  if (error) throw OutputError(dir, "cannot create the folder: " + error.message());
  if (!fs::is_directory(dir, error)) throw OutputError(dir, "not a folder");
  // What this call wrote, to remove again if a later file fails: a run's
  // files are all there or none of them (write_file_durably leaves no
  // temporary behind itself).
  std::vector<fs::path> written;
  const auto write = [&](const char* name, const std::string& text) {
    write_file_durably(dir / name, text);
    written.push_back(dir / name);
  };
  try {
    write("metrics.json", metrics_file_document(*record.metrics, *record.scenario).dump(2) + "\n");
    // The joint count from the scenario, so that a run stopped before its first
    // period still gets the full header.
    const int dof = static_cast<int>(record.scenario->trajectory.start_q_rad.size());
    // timeseries.csv, the largest file, is formatted and written on a second
    // thread while this one writes junit.xml and report.html: both only read
    // the record. Each side's failure is kept until both are done, so that
    // the clean-up below sees every file written; when both failed (a full
    // disk), the time series' is the one reported, as when the files were
    // written one after the other.
    // Where no thread can be started, libstdc++ runs the deferred task in
    // get() instead (launch::deferred in the policy).
    const auto write_csv = [&record, &dir, dof, csv_every] {
      DurableWriter csv(dir / "timeseries.csv");
      stream_timeseries_csv(*record.samples, dof, csv_every, record.tracks,
                            [&](std::string_view piece) { csv.write(piece); });
      csv.commit();
    };
    std::future<void> csv_done = std::async(std::launch::async | std::launch::deferred, write_csv);
    std::exception_ptr later_failure;
    try {
      write("junit.xml", junit_xml(record));
      write("report.html", report_html(record));
    } catch (...) {
      later_failure = std::current_exception();
    }
    csv_done.get();  // rethrows the time series' failure, before a later file's
    written.push_back(dir / "timeseries.csv");
    if (later_failure) std::rethrow_exception(later_failure);
  } catch (const OutputError&) {
    std::error_code ignored;
    for (const fs::path& file : written) fs::remove(file, ignored);
    if (!folder_existed) fs::remove(dir, ignored);  // only when empty: nothing of anyone else's
    throw;
  }
}

}  // namespace seabed
