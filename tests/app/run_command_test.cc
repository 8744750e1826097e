// `seabed run`: runs the built CLI on a one-second fixture
// (tests/data/scenarios/pick_short.json) and reads its files back.

#include <gtest/gtest.h>
#include <tinyxml.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "app/scenario_reader.h"
#include "tests/app/cli_runner.h"
#include "tests/support/test_folder.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kRoot = SEABED_SOURCE_ROOT;
const fs::path kFixture = kRoot / "tests/data/scenarios/pick_short.json";
constexpr double kFixtureDuration_s = 1.0;
constexpr double kPeriod_s = 1e-3;
constexpr int kFixtureExpectations = 3;
constexpr int kDof = 4;
// t, 8 joint quantities, 4 vectors of 3, contact_mode, in_contact, time_rate,
// speed_allowed_m_per_s, supervisor_mode, disarm_reason, f_ext_valid (the
// fixture has no phantom and grasps nothing).
constexpr int kCsvColumns = 1 + 8 * kDof + 4 * 3 + 2 + 2 + 3;
// The verdict rules' testcases in junit.xml (app/metrics.h, apply_verdict_rules).
constexpr int kVerdictRules = 4;

std::string read(const fs::path& path) { return testing::read_file(path); }

// The CSV cells and lines are split as the loader splits a --set path.
using scenario_reader::split;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out = split(text, '\n');
  if (!out.empty() && out.back().empty()) out.pop_back();
  return out;
}

using testing::CliResult;

// Runs the built seabed with `args` in `cwd`; with `interrupt_after_output`,
// sends SIGINT once the child has printed it.
CliResult run_seabed(const std::vector<std::string>& args, const fs::path& cwd,
                     const std::string& interrupt_after_output = "") {
  testing::CliOptions options;
  options.cwd = cwd;
  options.interrupt_after_output = interrupt_after_output;
  return testing::run_seabed(args, options);
}

// A folder of its own for each test, removed afterwards.
class RunCommand : public testing::TestFolder {
 protected:
  RunCommand() : TestFolder("seabed_run_") {}

  // seabed run FIXTURE --out dir_/NAME ARGS...
  CliResult run_fixture(const std::string& name, std::vector<std::string> args = {}) {
    std::vector<std::string> all = {"run", kFixture.string(), "--out", (dir_ / name).string()};
    all.insert(all.end(), args.begin(), args.end());
    return run_seabed(all, dir_);
  }
};

TEST_F(RunCommand, WritesTheFourFilesAndASummaryAndExitsZeroWhenEveryExpectationHolds) {
  const CliResult r = run_fixture("pass");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* file : {"metrics.json", "timeseries.csv", "junit.xml", "report.html"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / "pass" / file)) << file;
  EXPECT_EQ(r.err, "");
  for (const char* line : {"seabed run: pick_short (extended controller)", "joint error [mrad]",
                           "Cartesian error", "planned 0.950 s", "stop point approach",
                           "contact mode", "max true", "supervisor          armed 1.000 s",
                           "limits              velocity up to",
                           "verdict             PASS (3 expectations, 4 verdict rules)"})
    EXPECT_NE(r.out.find(line), std::string::npos) << "missing \"" << line << "\" in\n" << r.out;
}

TEST_F(RunCommand, MetricsJsonHasEveryKeyOfTheDesignContract) {
  ASSERT_EQ(run_fixture("m").exit_code, 0);
  const json m = json::parse(read(dir_ / "m/metrics.json"));
  for (const char* key : {"scenario", "controller", "sim_time_s", "wall_time_s", "real_time_factor",
                          "cartesian_error_max_m", "cartesian_error_final_m", "planned_time_s",
                          "execution_time_s", "verdict"})
    EXPECT_TRUE(m.contains(key)) << key;
  for (const char* key : {"joint_error_rms_rad", "joint_error_max_rad", "joint_error_final_rad"}) {
    ASSERT_TRUE(m.contains(key)) << key;
    EXPECT_EQ(m[key].size(), static_cast<std::size_t>(kDof)) << key;
  }
  ASSERT_TRUE(m["stop_points"].is_array());
  ASSERT_EQ(m["stop_points"].size(), 1u);
  for (const char* key : {"name", "planned_s", "reached_s", "error_m"})
    EXPECT_TRUE(m["stop_points"][0].contains(key)) << key;
  for (const char* key : {"mode_entered_s", "time_in_contact_mode_s", "max_true_force_N",
                          "max_estimated_force_N", "control_torque_drift_Nm_per_s"})
    EXPECT_TRUE(m["contact"].contains(key)) << key;
  EXPECT_TRUE(m["safety"].is_array());
  EXPECT_TRUE(m["failed_expectations"].is_array());
  EXPECT_EQ(m["scenario"], "pick_short");
  EXPECT_EQ(m["controller"], "extended");
  EXPECT_EQ(m["robot"], "assets/robots/biorob_x5/biorob_x5.urdf");  // relative to the data folder
  EXPECT_EQ(m["verdict"], "pass");
  EXPECT_EQ(m["incomplete"], false);
  // The run's end is the last period's; ulps of 1000 sums of 1 ms.
  EXPECT_NEAR(m["sim_time_s"].get<double>(), kFixtureDuration_s, 1e-9);
}

TEST_F(RunCommand, APhantomRunReportsItsSafetyVerdictInMetricsAndReport) {
  const fs::path scenario = kRoot / "assets/scenarios/head_impact.json";
  const CliResult r = run_seabed({"run", scenario.string(), "--out", (dir_ / "h").string()}, dir_);
  // No expectation on it, yet the head over its limit fails the run.
  ASSERT_EQ(r.exit_code, 1) << r.out << r.err;
  const json m = json::parse(read(dir_ / "h/metrics.json"));
  ASSERT_EQ(m["safety"].size(), 1u);
  const json& s = m["safety"][0];
  for (const char* key : {"body_region", "peak_force_N", "limit_N", "kind", "energy_J", "pass",
                          "quasi_static_force_N", "impact_speed_m_per_s", "hic15"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["body_region"], "skull_forehead");
  EXPECT_EQ(s["kind"], "transient");
  EXPECT_EQ(s["pass"], false);
  for (const char* key : {"first_true_contact_s", "contact_mode_entered_s", "detection_delay_s",
                          "peak_force_before_detection_N", "false_triggers"})
    EXPECT_TRUE(m["detection"].contains(key)) << key;
  const std::string html = read(dir_ / "h/report.html");
  EXPECT_NE(html.find("skull_forehead"), std::string::npos);
  EXPECT_NE(html.find("Detection: first true contact"), std::string::npos);
}

// The phantom's force, speed and position in timeseries.csv, and the per-contact
// figures of the ISO/TS 15066 energy model in metrics.json, the summary and the report.
TEST_F(RunCommand, APhantomRunWritesThePhantomsTrackAndItsContactEvents) {
  const fs::path scenario = kRoot / "assets/scenarios/head_impact.json";
  const CliResult r = run_seabed({"run", scenario.string(), "--out", (dir_ / "p").string()}, dir_);
  ASSERT_EQ(r.exit_code, 1) << r.out << r.err;  // the head over its limit
  const json m = json::parse(read(dir_ / "p/metrics.json"));
  const json& s = m["safety"][0];
  for (const char* key : {"arm_effective_mass_kg", "reduced_mass_kg", "predicted_force_N",
                          "first_impact_peak_force_N", "prediction_error", "recontact_count",
                          "permissible_speed_m_per_s", "first_impact", "recontacts",
                          "transient_contact_permitted"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["transient_contact_permitted"], false);  // the skull: ISO/TS 15066 permits none
  EXPECT_NE(s["verdict"].get<std::string>().find("permits no transient contact"), std::string::npos);
  EXPECT_NE(r.out.find("phantom head"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("m_R"), std::string::npos) << r.out;

  const std::vector<std::string> rows = lines(read(dir_ / "p/timeseries.csv"));
  const std::vector<std::string> header = split(rows.at(0), ',');
  const std::vector<std::string> expected = {"phantom_head_force_N", "phantom_head_speed_m_per_s",
                                             "phantom_head_x_m", "phantom_head_y_m", "phantom_head_z_m"};
  ASSERT_GE(header.size(), static_cast<std::size_t>(kCsvColumns) + expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(header[kCsvColumns + i], expected[i]);
  // The largest force in the column is the metrics' peak; the head starts where the scenario puts it.
  double peak = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const std::vector<std::string> cells = split(rows[k], ',');
    ASSERT_EQ(cells.size(), header.size()) << "row " << k;
    peak = std::max(peak, std::stod(cells[kCsvColumns]));
  }
  EXPECT_EQ(peak, s["peak_force_N"].get<double>());
  const std::vector<std::string> first = split(rows.at(1), ',');
  EXPECT_NEAR(std::stod(first[kCsvColumns + 3]), 0.15, 1e-9);

  const std::string html = read(dir_ / "p/report.html");
  EXPECT_NE(html.find("Power and force limiting"), std::string::npos);
  EXPECT_NE(html.find("worst re-contact"), std::string::npos);
  EXPECT_NE(html.find("phantom-force"), std::string::npos);
}

// A grasped body's pose, and whether it is held, in timeseries.csv.
TEST_F(RunCommand, TimeseriesCsvCarriesThePoseOfAGraspedBody) {
  const fs::path scenario = kRoot / "assets/scenarios/payload_lift.json";
  const CliResult r = run_seabed({"run", scenario.string(), "--out", (dir_ / "g").string(), "--csv-every", "50"},
                                 dir_);
  ASSERT_LE(r.exit_code, 1) << r.out << r.err;
  const std::vector<std::string> rows = lines(read(dir_ / "g/timeseries.csv"));
  const std::vector<std::string> header = split(rows.at(0), ',');
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? std::size_t{0} : static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t held = column("object_object_grasped"), z = column("object_object_z_m"),
                    qw = column("object_object_qw");
  ASSERT_GT(held, 0u) << rows[0];
  ASSERT_GT(z, 0u);
  ASSERT_GT(qw, 0u);
  bool was_held = false, lifted = false;
  double z_start = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const std::vector<std::string> cells = split(rows[k], ',');
    ASSERT_EQ(cells.size(), header.size());
    if (k == 1) z_start = std::stod(cells[z]);
    if (cells[held] == "1") {
      was_held = true;
      lifted |= std::stod(cells[z]) > z_start + 0.1;  // the lift is 15 cm
    }
  }
  EXPECT_TRUE(was_held);
  EXPECT_TRUE(lifted);
}

TEST_F(RunCommand, TimeseriesCsvHasAHeaderWithUnitsAndOneRowPerControlPeriod) {
  ASSERT_EQ(run_fixture("csv").exit_code, 0);
  const std::vector<std::string> rows = lines(read(dir_ / "csv/timeseries.csv"));
  ASSERT_FALSE(rows.empty());
  const std::vector<std::string> header = split(rows[0], ',');
  ASSERT_EQ(header.size(), static_cast<std::size_t>(kCsvColumns));
  EXPECT_EQ(header[0], "t_s");
  EXPECT_EQ(header[1], "q1_rad");
  EXPECT_EQ(header[5], "q_d1_rad");
  EXPECT_EQ(header[13], "tau_m1_Nm");
  EXPECT_EQ(header[21], "tau_el_hat1_Nm");
  EXPECT_EQ(header[25], "tau_el_true1_Nm");
  EXPECT_EQ(header[29], "tau_ext_hat1_Nm");
  EXPECT_EQ(header[33], "f_ext_hat_x_N");
  EXPECT_EQ(header[36], "f_contact_x_N");
  EXPECT_EQ(header[39], "tool_x_m");
  EXPECT_EQ(header[42], "tool_d_x_m");
  EXPECT_EQ(header[45], "contact_mode");
  EXPECT_EQ(header[46], "in_contact");
  EXPECT_EQ(header[47], "time_rate");
  EXPECT_EQ(header[48], "speed_allowed_m_per_s");
  EXPECT_EQ(header[49], "supervisor_mode");
  EXPECT_EQ(header[50], "disarm_reason");
  EXPECT_EQ(header[51], "f_ext_valid");
  const auto periods = static_cast<std::size_t>(std::llround(kFixtureDuration_s / kPeriod_s));
  ASSERT_EQ(rows.size() - 1, periods);
  for (std::size_t k = 1; k < rows.size(); ++k)
    ASSERT_EQ(split(rows[k], ',').size(), static_cast<std::size_t>(kCsvColumns)) << "row " << k;
  // The first row is the end of the first period, the last the end of the run;
  // both are sums of 1 ms steps, within ulps.
  EXPECT_NEAR(std::stod(split(rows[1], ',')[0]), kPeriod_s, 1e-12);
  EXPECT_NEAR(std::stod(split(rows.back(), ',')[0]), kFixtureDuration_s, 1e-9);

  ASSERT_EQ(run_fixture("every10", {"--csv-every", "10"}).exit_code, 0);
  EXPECT_EQ(lines(read(dir_ / "every10/timeseries.csv")).size() - 1, periods / 10);
}

TEST_F(RunCommand, JunitXmlParsesWithOneTestcasePerExpectationAndOneForTheRun) {
  ASSERT_EQ(run_fixture("j").exit_code, 0);
  TiXmlDocument doc;
  ASSERT_TRUE(doc.Parse(read(dir_ / "j/junit.xml").c_str())) << doc.ErrorDesc();
  ASSERT_FALSE(doc.Error()) << doc.ErrorDesc();
  const TiXmlElement* suite = doc.RootElement()->FirstChildElement("testsuite");
  ASSERT_NE(suite, nullptr);
  EXPECT_STREQ(suite->Attribute("name"), "pick_short");
  int cases = 0, failures = 0;
  std::vector<std::string> names;
  for (const TiXmlElement* c = suite->FirstChildElement("testcase"); c != nullptr;
       c = c->NextSiblingElement("testcase")) {
    ++cases;
    names.push_back(c->Attribute("name"));
    EXPECT_STREQ(c->Attribute("classname"), "pick_short.extended");
    if (c->FirstChildElement("failure") != nullptr) ++failures;
  }
  EXPECT_EQ(cases, kFixtureExpectations + 1 + kVerdictRules);
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(names.front(), "run completes");
  EXPECT_EQ(names[1], "no phantom over its ISO/TS 15066 limit");
  // The expectation's text, with its '<' escaped in the file and read back.
  EXPECT_EQ(names[1 + kVerdictRules], "contact.max_true_force_N < 40");
  EXPECT_STREQ(suite->Attribute("tests"), std::to_string(kFixtureExpectations + 1 + kVerdictRules).c_str());
  EXPECT_STREQ(suite->Attribute("failures"), "0");
}

TEST_F(RunCommand, AFailingExpectationExitsOneWithMeasuredAndExpectedInTheJunitFailure) {
  const CliResult r = run_fixture("fail", {"--set", "expect.cartesian_error_max_m.lt=1e-6"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("FAIL"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("failed: cartesian_error_max_m < 1e-06"), std::string::npos) << r.out;
  TiXmlDocument doc;
  ASSERT_TRUE(doc.Parse(read(dir_ / "fail/junit.xml").c_str())) << doc.ErrorDesc();
  const TiXmlElement* suite = doc.RootElement()->FirstChildElement("testsuite");
  ASSERT_NE(suite, nullptr);
  EXPECT_STREQ(suite->Attribute("failures"), "1");
  int failures = 0;
  for (const TiXmlElement* c = suite->FirstChildElement("testcase"); c != nullptr;
       c = c->NextSiblingElement("testcase")) {
    const TiXmlElement* failure = c->FirstChildElement("failure");
    if (failure == nullptr) continue;
    ++failures;
    EXPECT_STREQ(c->Attribute("name"), "cartesian_error_max_m < 1e-06");
    const std::string message = failure->Attribute("message");
    EXPECT_TRUE(std::regex_match(message, std::regex(R"(measured [0-9.e-]+, expected < 1e-06)")))
        << message;
  }
  EXPECT_EQ(failures, 1);
  EXPECT_EQ(json::parse(read(dir_ / "fail/metrics.json"))["verdict"], "fail");
}

TEST_F(RunCommand, ADivergedRunExitsOneAndFailsTheRunCompletesTestcaseWithTheReason) {
  // A 10 ms period with one physics step diverges within a few tenths of a second.
  const CliResult r = run_fixture("diverged", {"--set", "physics.control_period_s=0.01", "--set",
                                               "physics.substeps=1"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const json m = json::parse(read(dir_ / "diverged/metrics.json"));
  const std::string reason = m["diverged"];
  ASSERT_NE(reason, "");
  EXPECT_EQ(m["incomplete"], true);
  TiXmlDocument doc;
  ASSERT_TRUE(doc.Parse(read(dir_ / "diverged/junit.xml").c_str())) << doc.ErrorDesc();
  const TiXmlElement* first = doc.RootElement()->FirstChildElement("testsuite")->FirstChildElement("testcase");
  EXPECT_STREQ(first->Attribute("name"), "run completes");
  ASSERT_NE(first->FirstChildElement("failure"), nullptr);
  EXPECT_EQ(first->FirstChildElement("failure")->Attribute("message"), reason);
  // What was recorded up to the divergence is a valid CSV.
  const std::vector<std::string> rows = lines(read(dir_ / "diverged/timeseries.csv"));
  EXPECT_EQ(rows.size() - 1,
            static_cast<std::size_t>(std::llround(m["sim_time_s"].get<double>() / 0.01)));
}

TEST_F(RunCommand, BadInputExitsTwoWithTheFileAndFieldAndWritesNothing) {
  const fs::path bad = dir_ / "bad.json";
  std::ofstream(bad) << R"({"name": "bad", "duration_s": -1,
    "trajectory": {"start_q_deg": [0, 30, 60, 90], "waypoints": [{"q_deg": [0, 40, 60, 80]}]}})";
  const fs::path out = dir_ / "never";
  CliResult r = run_seabed({"run", bad.string(), "--out", out.string()}, dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind(bad.string() + ": /duration_s: ", 0), 0u) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(out));

  r = run_fixture("never", {"--set", "control.treshold_N=5"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--set control.treshold_N=5: unknown key \"treshold_N\""), std::string::npos)
      << r.err;
  r = run_fixture("never", {"--controller", "clever"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--controller"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// What `seabed validate` rejects (tests/app/malformed/cases.tsv), `run` does
// too: a waypoint beyond a joint limit, an event bound to a waypoint that is
// no stop point.
TEST_F(RunCommand, AWaypointBeyondAJointLimitOrAnEventAtNoStopPointExitsTwoNamingTheField) {
  const fs::path malformed = kRoot / "tests/app/malformed";
  const fs::path out = dir_ / "never";
  CliResult r = run_seabed({"run", (malformed / "waypoint_beyond_joint_limit.json").string(), "--out", out.string()}, dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind((malformed / "waypoint_beyond_joint_limit.json").string() +
                            ": /trajectory/waypoints/0/position_m: waypoint 'high' needs joint 4 (joint4) at 123.2 deg, "
                            "beyond its upper limit 114.6 deg (URDF)",
                        0),
            0u)
      << r.err;
  r = run_seabed({"run", (malformed / "event_at_non_stop.json").string(), "--out", out.string()}, dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind((malformed / "event_at_non_stop.json").string() + ": /world/events/0/at_stop: ", 0), 0u)
      << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(RunCommand, ControllerOptionSelectsTheControllerAndNamesTheDefaultOutputFolder) {
  const CliResult r = run_seabed({"run", kFixture.string(), "--controller", "basic"}, dir_);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  const fs::path out = dir_ / "out/pick_short-basic";
  ASSERT_TRUE(fs::is_regular_file(out / "metrics.json")) << r.out;
  EXPECT_EQ(json::parse(read(out / "metrics.json"))["controller"], "basic");
  // The fixture leaves control.contact_mode out: the supervisor stays on.
  EXPECT_NE(read(out / "report.html").find("kept the scenario's supervisor"), std::string::npos);
}

TEST_F(RunCommand, TwoRunsOfTheSameScenarioWriteTheSameMetricsAndTheSameBytes) {
  ASSERT_EQ(run_fixture("a").exit_code, 0);
  ASSERT_EQ(run_fixture("b").exit_code, 0);
  EXPECT_TRUE(read(dir_ / "a/timeseries.csv") == read(dir_ / "b/timeseries.csv"));
  json a = json::parse(read(dir_ / "a/metrics.json"));
  json b = json::parse(read(dir_ / "b/metrics.json"));
  for (json* m : {&a, &b}) {
    m->erase("wall_time_s");
    m->erase("real_time_factor");
  }
  EXPECT_EQ(a, b) << a.dump(2) << "\n" << b.dump(2);
}

// The JSON in <script type="application/json" id="ID"> of the report.
json embedded_json(const std::string& html, const std::string& id) {
  const std::string open = "<script type=\"application/json\" id=\"" + id + "\">";
  const std::size_t begin = html.find(open);
  if (begin == std::string::npos) return json();
  const std::size_t from = begin + open.size();
  return json::parse(html.substr(from, html.find("</script>", from) - from));
}

TEST_F(RunCommand, ReportInlinesUplotAndLoadsNothingFromTheNetwork) {
  ASSERT_EQ(run_fixture("r").exit_code, 0);
  const std::string html = read(dir_ / "r/report.html");
  EXPECT_NE(html.find("var uPlot=function"), std::string::npos);  // uPlot.iife.min.js
  EXPECT_NE(html.find(".uplot"), std::string::npos);               // uPlot.min.css
  EXPECT_NE(html.find("uPlot.sync("), std::string::npos);          // app/report_assets/report.js
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(<script[^>]*\ssrc\s*=)", std::regex::icase)));
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(<link[^>]*\shref\s*=\s*["']?https?:)", std::regex::icase)));
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  const json series = embedded_json(html, "seabed-series");
  ASSERT_TRUE(series.is_object());
  EXPECT_EQ(series["t_s"].size(), 1000u);
  EXPECT_EQ(series["joint_error_mrad"].size(), static_cast<std::size_t>(kDof));
  EXPECT_EQ(embedded_json(html, "seabed-meta")["metrics"]["verdict"], "pass");
}

TEST_F(RunCommand, ReportKeepsAtMostFiveThousandPointsPerSeries) {
  // 6 s of the fixture: 6000 periods, plotted one in two.
  ASSERT_EQ(run_fixture("long", {"--set", "duration_s=6"}).exit_code, 0);
  const std::string html = read(dir_ / "long/report.html");
  const json series = embedded_json(html, "seabed-series");
  ASSERT_TRUE(series.is_object());
  EXPECT_EQ(series["t_s"].size(), 3000u);
  EXPECT_EQ(series["f_contact_N"].size(), 3000u);
  EXPECT_EQ(series["tau_m_Nm"][3].size(), 3000u);
  EXPECT_EQ(embedded_json(html, "seabed-meta")["stride"], 2);
}

TEST_F(RunCommand, SigintStopsTheRunAndLeavesAReadableIncompleteRecord) {
  // The signal comes once the run says it has started (its handler is in
  // place and the session steps), whatever the machine's speed; 120 s of
  // simulated time is minutes of work, so it lands in the middle.
  const CliResult r =
      run_seabed({"run", kFixture.string(), "--out", (dir_ / "int").string(), "--set", "duration_s=120"},
                 dir_, "seabed run: running pick_short");
  ASSERT_TRUE(r.interrupted) << "the run ended without saying it started:\n" << r.out << r.err;
  EXPECT_EQ(r.signal, 0) << "killed by signal " << r.signal << " instead of stopping on it";
  EXPECT_EQ(r.exit_code, 130) << r.out << r.err;
  const json m = json::parse(read(dir_ / "int/metrics.json"));
  EXPECT_EQ(m["incomplete"], true);
  const double t = m["sim_time_s"].get<double>();
  EXPECT_LT(t, 120.0);
  const std::vector<std::string> rows = lines(read(dir_ / "int/timeseries.csv"));
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.size() - 1, static_cast<std::size_t>(std::llround(t / kPeriod_s)));
  for (std::size_t k = 1; k < rows.size(); ++k)
    ASSERT_EQ(split(rows[k], ',').size(), static_cast<std::size_t>(kCsvColumns)) << "row " << k;
  TiXmlDocument doc;
  ASSERT_TRUE(doc.Parse(read(dir_ / "int/junit.xml").c_str())) << doc.ErrorDesc();
  EXPECT_NE(read(dir_ / "int/junit.xml").find("interrupted by SIGINT"), std::string::npos);
}

// --- the verdict rules (docs/safety.md, "The verdict") ------------------------

const fs::path kHandClamp = kRoot / "assets/scenarios/hand_clamp.json";
// The clamp without its expectations and before its lift: only the verdict rules judge it.
const std::vector<std::string> kClampOnly = {"--set", "duration_s=4", "--set", "expect={}"};

std::vector<std::string> hand_clamp_run(const fs::path& out, std::vector<std::string> more) {
  std::vector<std::string> args = {"run", kHandClamp.string(), "--out", out.string()};
  args.insert(args.end(), kClampOnly.begin(), kClampOnly.end());
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

const json* check_named(const json& metrics, const std::string& name) {
  for (const json& c : metrics["checks"])
    if (c["name"] == name) return &c;
  return nullptr;
}

bool any_starts_with(const json& texts, const std::string& prefix) {
  for (const json& t : texts)
    if (t.get<std::string>().rfind(prefix, 0) == 0) return true;
  return false;
}

// Issue 11, case 5: a push on link3 (150 N down for 0.5 s, as a viewer's drag; 100 N
// was marginal: 247 to 700 N on the hand as its start moves by 0.1 s)
// drives the gripper into the clamped hand far over its limit. No expectation
// is on the phantom, yet the run fails, exit 1, with the phantom named in
// metrics.json, junit.xml and the summary. Without the push the phantom passes.
TEST_F(RunCommand, APushThroughTheClampedHandFailsTheRunWithThePhantomAsTheReason) {
  const CliResult pushed = run_seabed(
      hand_clamp_run(dir_ / "push", {"--set", R"(disturbances=[{"body": "link3", "force_N": [0, 0, -150],
                                                              "start_s": 3.0, "end_s": 3.5}])"}),
      dir_);
  EXPECT_EQ(pushed.exit_code, 1) << pushed.out << pushed.err;
  const json m = json::parse(read(dir_ / "push/metrics.json"));
  EXPECT_EQ(m["verdict"], "fail");
  ASSERT_EQ(m["safety"].size(), 1u);
  EXPECT_EQ(m["safety"][0]["pass"], false);
  EXPECT_GT(m["safety"][0]["peak_force_N"].get<double>(), m["safety"][0]["transient_limit_N"].get<double>());
  EXPECT_TRUE(any_starts_with(m["failed_expectations"], "ISO/TS 15066 limit exceeded: phantom hand (hand)"))
      << m["failed_expectations"].dump();
  const json* iso = check_named(m, "no phantom over its ISO/TS 15066 limit");
  ASSERT_NE(iso, nullptr) << m["checks"].dump();
  EXPECT_EQ((*iso)["pass"], false);
  EXPECT_NE(pushed.out.find("failed: ISO/TS 15066 limit exceeded: phantom hand"), std::string::npos) << pushed.out;
  TiXmlDocument doc;
  ASSERT_TRUE(doc.Parse(read(dir_ / "push/junit.xml").c_str())) << doc.ErrorDesc();
  bool junit_names_it = false;
  for (const TiXmlElement* c = doc.RootElement()->FirstChildElement("testsuite")->FirstChildElement("testcase");
       c != nullptr; c = c->NextSiblingElement("testcase"))
    if (std::string(c->Attribute("name")) == "no phantom over its ISO/TS 15066 limit" &&
        c->FirstChildElement("failure") != nullptr)
      junit_names_it = std::string(c->FirstChildElement("failure")->Attribute("message")).find("phantom hand") !=
                       std::string::npos;
  EXPECT_TRUE(junit_names_it) << read(dir_ / "push/junit.xml");

  const CliResult calm = run_seabed(hand_clamp_run(dir_ / "calm", {}), dir_);
  ASSERT_LE(calm.exit_code, 1) << calm.out << calm.err;
  const json c = json::parse(read(dir_ / "calm/metrics.json"));
  EXPECT_EQ(c["safety"][0]["pass"], true);
  EXPECT_EQ((*check_named(c, "no phantom over its ISO/TS 15066 limit"))["pass"], true);
}

// A true contact while the supervisor is disarmed fails the run. With a 5
// deg motor-offset error the biased estimate is over the threshold at once:
// the re-arm policy calls that a start-up fault (started_in_contact) and
// tares it tare_settle_s later; here that is set to 60 s, past the run, so
// the clamp of the hand goes unsupervised. The run fails on that, naming the
// reason; the time of the first such contact is the first period of
// timeseries.csv that is disarmed and in contact (no grasped payload here,
// so in_contact is the obstacle contact the rule looks at).
TEST_F(RunCommand, ATrueContactWhileTheSupervisorIsDisarmedFailsTheRun) {
  const CliResult r =
      run_seabed(hand_clamp_run(dir_ / "bias", {"--set", "model_errors.motor_offset_deg=5", "--set",
                                                "control.detector.tare_settle_s=60"}),
                 dir_);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const json m = json::parse(read(dir_ / "bias/metrics.json"));
  EXPECT_EQ(m["verdict"], "fail");
  const json& v = m["supervisor"];
  ASSERT_EQ(v["true_contact_while_disarmed"], true) << v.dump();
  const std::string reason = v["disarm_reason_at_first_contact"];
  EXPECT_NE(reason, "switched_off");
  EXPECT_GT(v["time_contact_while_disarmed_s"][reason].get<double>(), 0.0);
  const json* rule = check_named(m, "no true contact while the supervisor was disarmed");
  ASSERT_NE(rule, nullptr);
  EXPECT_EQ((*rule)["pass"], false);
  EXPECT_NE((*rule)["reason"].get<std::string>().find("(" + reason + ")"), std::string::npos) << (*rule)["reason"];
  EXPECT_TRUE(any_starts_with(m["failed_expectations"], "true contact while the supervisor was disarmed"));
  EXPECT_NE(r.out.find("true contact while disarmed from"), std::string::npos) << r.out;

  // Independently, from the CSV.
  const std::vector<std::string> rows = lines(read(dir_ / "bias/timeseries.csv"));
  const std::vector<std::string> header = split(rows.at(0), ',');
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t mode = column("supervisor_mode"), why = column("disarm_reason"), touch = column("in_contact");
  ASSERT_LT(touch, header.size());
  double first = -1.0, disarmed_s = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const std::vector<std::string> cells = split(rows[k], ',');
    if (cells[mode] != "disarmed") continue;
    EXPECT_EQ(cells[why].empty(), false) << "row " << k << ": disarmed without a reason";
    disarmed_s += kPeriod_s;
    if (first < 0.0 && cells[touch] == "1") {
      first = std::stod(cells[0]);
      EXPECT_EQ(cells[why], reason);
    }
  }
  EXPECT_EQ(first, v["first_contact_while_disarmed_s"].get<double>());
  EXPECT_NEAR(disarmed_s, v["time_disarmed_s"].get<double>(), 1e-9);
}

// A supervisor the scenario switched off is the user's choice: the contact it
// did not watch is a warning, not a failure (the basic controller presses the
// hand with its bounded integral, under every limit).
TEST_F(RunCommand, AContactWithTheSupervisorSwitchedOffWarnsButDoesNotFail) {
  const CliResult r = run_seabed(
      hand_clamp_run(dir_ / "off", {"--set", "control.contact_mode=false", "--controller", "basic"}), dir_);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  const json m = json::parse(read(dir_ / "off/metrics.json"));
  EXPECT_EQ(m["supervisor"]["true_contact_while_disarmed"], true);
  EXPECT_EQ(m["supervisor"]["disarm_reason_at_first_contact"], "switched_off");
  EXPECT_EQ((*check_named(m, "no true contact while the supervisor was disarmed"))["pass"], true);
  EXPECT_TRUE(any_starts_with(m["warnings"], "the supervisor was switched off")) << m["warnings"].dump();
  EXPECT_NE(r.out.find("warning: the supervisor was switched off"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace seabed
