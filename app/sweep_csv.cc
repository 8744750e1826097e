#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "app/sweep_internal.h"
#include "app/text_format.h"
#include "description/user_file.h"

namespace seabed::sweep_detail {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"')
      out += "\"\"";
    else
      out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

// A row's run index; one past a long's range makes the row malformed (it
// threw std::out_of_range before).
bool parse_index(const std::string& text, long* index) {
  const std::optional<std::uint64_t> value =
      parse_unsigned(text, static_cast<std::uint64_t>(std::numeric_limits<long>::max()));
  if (value) *index = static_cast<long>(*value);
  return value.has_value();
}

std::string shortest(double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
  return json(value).dump();
}

}  // namespace

std::vector<std::string> csv_header(const SweepSpec& spec) {
  std::vector<std::string> h = {"run"};
  h.insert(h.end(), spec.parameters.begin(), spec.parameters.end());
  h.insert(h.end(), std::begin(kMetricColumns), std::end(kMetricColumns));
  return h;
}

std::string csv_line(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) line += ',';
    line += csv_field(fields[i]);
  }
  return line + "\n";
}

std::vector<std::string> parse_csv_line(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

CsvTable read_csv(const fs::path& file) {
  CsvTable table;
  const std::string text = read_user_text_file(file, "", kMaxSweepFileBytes);
  std::istringstream lines(text);
  std::string line;
  bool first = true;
  std::size_t consumed = 0;
  while (std::getline(lines, line)) {
    consumed += line.size() + 1;
    const bool complete = consumed <= text.size();  // the last line had its newline
    if (first) {
      // A header cut short (a write that never finished) makes an empty table,
      // as a 0-byte file does: nothing of it was a row.
      if (!complete) {
        table.clean = false;
        break;
      }
      table.header = parse_csv_line(line);
      first = false;
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> fields = parse_csv_line(line);
    long index = 0;
    if (!complete || fields.size() != table.header.size() || !parse_index(fields[0], &index)) {
      table.clean = false;
      continue;
    }
    table.rows[index] = std::move(fields);
  }
  return table;
}

std::string table_text(const CsvTable& table) {
  std::string text = csv_line(table.header);
  for (const auto& [index, fields] : table.rows) text += csv_line(fields);
  return text;
}

std::string value_text(const json& value) { return value.is_string() ? value.get<std::string>() : value.dump(); }

std::vector<std::string> row_of(const SweepSpec& spec, std::size_t run, const Metrics* m,
                                const std::string& error) {
  std::vector<std::string> r = {std::to_string(run)};
  for (const json& v : spec.values[run]) r.push_back(value_text(v));
  const std::size_t first = r.size();
  r.resize(first + std::size(kMetricColumns));
  const auto set = [&](std::size_t column, std::string value) { r[first + column] = std::move(value); };
  if (m == nullptr) {
    set(metric_column("verdict"), "error");
    set(metric_column("failed_expectations"), error);
    return r;
  }
  set(metric_column("joint_error_rms_norm_rad"), shortest(joint_norm(m->joint_error_rms_rad)));
  set(metric_column("joint_error_max_norm_rad"), shortest(joint_norm(m->joint_error_max_rad)));
  set(metric_column("joint_error_final_norm_rad"), shortest(joint_norm(m->joint_error_final_rad)));
  set(metric_column("cartesian_error_max_m"), shortest(m->cartesian_error_max_m));
  set(metric_column("cartesian_error_final_m"), shortest(m->cartesian_error_final_m));
  const std::vector<double>& pp = m->steady_state.joint_error_pp_rad;
  set(metric_column("steady_state.joint_error_pp_max_rad"),
      shortest(pp.empty() ? 0.0 : *std::max_element(pp.begin(), pp.end())));
  set(metric_column("steady_state.cartesian_error_pp_m"), shortest(m->steady_state.cartesian_error_pp_m));
  set(metric_column("execution_time_s"), shortest(m->execution_time_s));
  set(metric_column("contact.max_true_force_N"), shortest(m->contact.max_true_force_N));
  set(metric_column("contact.max_estimated_force_N"), shortest(m->contact.max_estimated_force_N));
  set(metric_column("contact.mode_entered_s"), shortest(m->contact.mode_entered_s));
  set(metric_column("detection.detection_delay_s"), shortest(m->detection.detection_delay_s));
  set(metric_column("detection.peak_force_before_detection_N"), shortest(m->detection.peak_force_before_detection_N));
  set(metric_column("detection.false_triggers"), std::to_string(m->detection.false_triggers));
  // Over the phantoms: the largest forces, and whether every verdict passed.
  double peak = 0.0, held = 0.0;
  bool safe = true;
  for (const PhantomContact& c : m->safety) {
    peak = std::max(peak, c.peak_force_N);
    held = std::max(held, c.quasi_static_force_N);
    safe = safe && c.pass;
  }
  set(metric_column("safety.peak_force_N"), shortest(peak));
  set(metric_column("safety.quasi_static_force_N"), shortest(held));
  set(metric_column("safety.pass"), m->safety.empty() ? "" : (safe ? "1" : "0"));
  set(metric_column("sim_time_s"), shortest(m->sim_time_s));
  set(metric_column("iso_verdict"), m->safety.empty() ? "none" : (safe ? "pass" : "fail"));
  set(metric_column("verdict"), m->pass ? "pass" : "fail");
  std::string failed;
  for (const std::string& f : m->failed_expectations) failed += (failed.empty() ? "" : "; ") + f;
  set(metric_column("failed_expectations"), failed);
  set(metric_column("wall_time_s"), printf_string("%.3f", m->wall_time_s));
  return r;
}

std::vector<std::string> foreign_rows(const CsvTable& table, const SweepSpec& spec, const Shard* shard) {
  std::vector<std::string> problems;
  for (const auto& [index, fields] : table.rows) {
    if (index < 0 || static_cast<std::size_t>(index) >= spec.values.size()) {
      problems.push_back("run " + std::to_string(index) + " is not a run of this sweep (" +
                         std::to_string(spec.values.size()) + " runs)");
      continue;
    }
    if (shard != nullptr && index % shard->count != shard->index) {
      problems.push_back("run " + std::to_string(index) + " is not of shard " + std::to_string(shard->index + 1) +
                         "/" + std::to_string(shard->count));
      continue;
    }
    for (std::size_t p = 0; p < spec.parameters.size(); ++p) {
      const std::string expected = value_text(spec.values[static_cast<std::size_t>(index)][p]);
      if (fields[1 + p] != expected) {
        problems.push_back("run " + std::to_string(index) + " has " + spec.parameters[p] + " = " +
                           fields[1 + p].substr(0, 40) + ", the sweep " + expected.substr(0, 40));
        break;
      }
    }
  }
  return problems;
}

}  // namespace seabed::sweep_detail
