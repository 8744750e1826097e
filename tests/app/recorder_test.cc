// The writers of a run's files on hand-made metrics: markup escaping, the JSON
// embedded in report.html, the JUnit file of awkward names and the CSV header.

#include "app/recorder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string_view>
#include <tinyxml.h>

#include <algorithm>
#include <sstream>
#include <string>

#include "app/report.h"
#include "app/scenario_loader.h"
#include "description/resources.h"

namespace seabed {
namespace {

TEST(EscapeMarkup, EscapesTheFiveMarkupCharactersAndDropsControlCharacters) {
  EXPECT_EQ(escape_markup(R"(a<b & "c" > 'd')"), "a&lt;b &amp; &quot;c&quot; &gt; &apos;d&apos;");
  EXPECT_EQ(escape_markup(std::string("x\x01y\tz\n")), "x?y\tz\n");
  EXPECT_EQ(escape_markup("grün"), "grün");  // UTF-8 passes through
}

TEST(JsonForScript, CannotCloseTheScriptElementAndReadsBackTheSame) {
  const nlohmann::json j = {{"name", "</script><script>alert(1)</script>"}, {"x", 1.5}};
  const std::string text = json_for_script(j.dump());
  EXPECT_EQ(text.find('<'), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(text), j);
}

// A run record of a scenario with the given name and expectations.
struct Fixture {
  Scenario scenario;
  Metrics metrics;
  std::vector<Sample> samples;
  RunRecord record() const { return {&scenario, &metrics, &samples, ""}; }
};

Fixture make(const std::string& name) {
  Fixture f;
  f.scenario.name = name;
  f.metrics.scenario = name;
  f.metrics.controller = "extended";
  f.metrics.cartesian_error_max_m = 0.02;
  f.scenario.expect = {{"cartesian_error_max_m", "lt", 0.01, "cartesian_error_max_m < 0.01"},
                       {"no.such_metric", "ge", 1.0, "no.such_metric >= 1"},
                       {"cartesian_error_max_m", "gt", 0.0, "cartesian_error_max_m > 0"}};
  check_expectations(f.scenario.expect, &f.metrics);
  return f;
}

TEST(JunitXml, KeepsAwkwardNamesAndStatesMeasuredAndExpectedValues) {
  const Fixture f = make(R"(a<b & "c")");
  TiXmlDocument doc;
  ASSERT_TRUE(doc.Parse(junit_xml(f.record()).c_str())) << doc.ErrorDesc();
  const TiXmlElement* suite = doc.RootElement()->FirstChildElement("testsuite");
  ASSERT_NE(suite, nullptr);
  EXPECT_STREQ(suite->Attribute("name"), R"(a<b & "c")");
  EXPECT_STREQ(suite->Attribute("tests"), "4");
  EXPECT_STREQ(suite->Attribute("failures"), "2");
  std::vector<std::string> messages;
  for (const TiXmlElement* c = suite->FirstChildElement("testcase"); c != nullptr;
       c = c->NextSiblingElement("testcase")) {
    EXPECT_STREQ(c->Attribute("classname"), R"(a<b & "c".extended)");
    const TiXmlElement* failure = c->FirstChildElement("failure");
    messages.push_back(failure == nullptr ? "" : failure->Attribute("message"));
  }
  ASSERT_EQ(messages.size(), 4u);
  EXPECT_EQ(messages[0], "");  // run completes
  EXPECT_EQ(messages[1], "measured 0.02, expected < 0.01");
  EXPECT_EQ(messages[2], "no numeric metric 'no.such_metric' in metrics.json, expected >= 1");
  EXPECT_EQ(messages[3], "");
}

TEST(JunitXml, FailsRunCompletesWithTheStopReason) {
  Fixture f = make("x");
  RunRecord r = f.record();
  r.stop_reason = "diverged at t = 0.120 s in joint 4";
  TiXmlDocument doc;
  ASSERT_TRUE(doc.Parse(junit_xml(r).c_str())) << doc.ErrorDesc();
  const TiXmlElement* first = doc.RootElement()->FirstChildElement("testsuite")->FirstChildElement("testcase");
  ASSERT_NE(first->FirstChildElement("failure"), nullptr);
  EXPECT_STREQ(first->FirstChildElement("failure")->Attribute("message"), "diverged at t = 0.120 s in joint 4");
}

TEST(EvaluateExpectations, AgreesWithCheckExpectations) {
  const Fixture f = make("x");
  const std::vector<ExpectationResult> results = evaluate_expectations(f.scenario.expect, f.metrics.to_json());
  ASSERT_EQ(results.size(), 3u);
  EXPECT_FALSE(results[0].pass);
  EXPECT_EQ(results[0].measured, 0.02);
  EXPECT_FALSE(results[1].found);
  EXPECT_TRUE(results[2].pass);
  EXPECT_FALSE(f.metrics.pass);
  EXPECT_EQ(f.metrics.failed_expectations,
            (std::vector<std::string>{"cartesian_error_max_m < 0.01: measured 0.02",
                                      "no.such_metric >= 1: no numeric metric 'no.such_metric'"}));
}

TEST(TimeseriesCsv, HasTheHeaderForTheJointCountEvenWithNoSamples) {
  std::ostringstream csv;
  write_timeseries_csv({}, 2, 1, &csv);
  EXPECT_EQ(csv.str(),
            "t_s,q1_rad,q2_rad,q_d1_rad,q_d2_rad,theta_j1_rad,theta_j2_rad,tau_m1_Nm,tau_m2_Nm,"
            "tau_c1_Nm,tau_c2_Nm,tau_el_hat1_Nm,tau_el_hat2_Nm,tau_el_true1_Nm,tau_el_true2_Nm,"
            "tau_ext_hat1_Nm,tau_ext_hat2_Nm,f_ext_hat_x_N,f_ext_hat_y_N,f_ext_hat_z_N,f_contact_x_N,"
            "f_contact_y_N,f_contact_z_N,tool_x_m,tool_y_m,tool_z_m,tool_d_x_m,tool_d_y_m,tool_d_z_m,"
            "contact_mode,in_contact,time_rate,speed_allowed_m_per_s,supervisor_mode,disarm_reason,f_ext_valid\n");
}

TEST(TimeseriesCsv, WritesNumbersThatReadBackExactly) {
  Sample s;
  s.t_s = 0.1 + 0.2;  // 0.30000000000000004
  for (JointVector* v : {&s.q_rad, &s.q_d_rad, &s.theta_j_rad, &s.tau_m_Nm, &s.tau_c_Nm, &s.tau_el_true_Nm,
                         &s.tau_el_hat_Nm, &s.tau_ext_hat_Nm})
    *v = JointVector::Constant(1, 1.0 / 3.0);
  s.contact_mode = true;
  s.supervisor_mode = SupervisorMode::kContact;
  std::ostringstream csv;
  write_timeseries_csv({s}, 1, 1, &csv);
  const std::string row = csv.str().substr(csv.str().find('\n') + 1);
  EXPECT_EQ(std::stod(row.substr(0, row.find(','))), s.t_s);
  EXPECT_EQ(row.substr(0, row.find(',')), "0.30000000000000004");
  EXPECT_NE(row.find(",0.3333333333333333,"), std::string::npos) << row;
  // contact_mode, in_contact, time_rate, speed_allowed, supervisor_mode, disarm_reason (none), f_ext_valid
  EXPECT_EQ(row.substr(row.size() - 21), ",1,0,1,-1,contact,,1\n");
}

// A phantom whose name holds a comma and a quote: its columns are quoted as
// CSV quotes (RFC 4180), so the header still splits into the right cells.
TEST(TimeseriesCsv, QuotesAPhantomNameThatNeedsIt) {
  const std::string text = R"({"name": "q", "duration_s": 0.01,
    "world": {"phantoms": [{"name": "a,\"b", "region": "hand", "mode": "free", "radius_m": 0.05,
                             "position_m": [0.5, 0.5, 0.5], "contact_area_cm2": 1}]},
    "trajectory": {"start_q_deg": [0, 17.19, 91.67, 71.05],
                   "waypoints": [{"duration_s": 0.01, "q_deg": [0, 17.19, 91.67, 71.05]}]}})";
  Session session(parse_scenario(text, "q.json", {}));
  session.run();
  std::ostringstream csv;
  write_timeseries_csv(session.samples(), 4, 1, &csv, &session.safety_record());
  const std::string header = csv.str().substr(0, csv.str().find('\n'));
  EXPECT_NE(header.find(R"(,"phantom_a,""b_force_N",)"), std::string::npos) << header;
  EXPECT_NE(header.find(R"(,"phantom_a,""b_z_m")"), std::string::npos) << header;
  // Ten rows of the 10 ms run, each with the phantom's five cells.
  const std::string rows = csv.str().substr(header.size() + 1);
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 10);
}

// Streamed in pieces of about 64 KiB: the same text as rows written one by
// one, every piece ends with a whole row, and `every` keeps every n-th row.
TEST(TimeseriesCsv, StreamsWholeRowsInPiecesThatJoinToTheSameText) {
  std::vector<Sample> samples(3000);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    Sample& s = samples[k];
    s.t_s = 1e-3 * static_cast<double>(k + 1);
    for (JointVector* v : {&s.q_rad, &s.q_dot_rad_per_s, &s.q_d_rad, &s.theta_j_rad, &s.tau_m_Nm, &s.tau_c_Nm,
                           &s.tau_el_true_Nm, &s.tau_el_hat_Nm, &s.tau_ext_hat_Nm})
      *v = JointVector::Constant(4, std::sin(static_cast<double>(k)) / 3.0);
  }
  std::vector<std::string> pieces;
  stream_timeseries_csv(samples, 4, 1, nullptr, [&](std::string_view piece) { pieces.emplace_back(piece); });
  ASSERT_GT(pieces.size(), 2u);
  std::string joined;
  for (const std::string& piece : pieces) {
    EXPECT_EQ(piece.back(), '\n');
    EXPECT_LT(piece.size(), 96u * 1024u);
    joined += piece;
  }
  std::ostringstream csv;
  write_timeseries_csv(samples, 4, 1, &csv);
  EXPECT_EQ(joined, csv.str());
  EXPECT_EQ(timeseries_csv(samples, 4, 1), joined);
  // The header, then one row per sample.
  EXPECT_EQ(static_cast<std::size_t>(std::count(joined.begin(), joined.end(), '\n')), samples.size() + 1);
  const std::string every_7 = timeseries_csv(samples, 4, 7);
  EXPECT_EQ(static_cast<std::size_t>(std::count(every_7.begin(), every_7.end(), '\n')),
            (samples.size() + 6) / 7 + 1);
}

}  // namespace
}  // namespace seabed

namespace seabed {
namespace {

// metrics.json's "robot": relative to the data folder when inside it, else
// the path as the scenario resolved it.
TEST(RecordedRobot, RelativeToTheDataFolderElseAsGiven) {
  EXPECT_EQ(recorded_robot(resource_root() / "assets/robots/biorob_x5/biorob_x5.urdf"),
            "assets/robots/biorob_x5/biorob_x5.urdf");
  EXPECT_EQ(recorded_robot(resource_root() / "tests/data/two_link/../two_link/two_link.urdf"),
            "tests/data/two_link/two_link.urdf");
  EXPECT_EQ(recorded_robot("/elsewhere/robot.urdf"), "/elsewhere/robot.urdf");
}

}  // namespace
}  // namespace seabed
