// report.html (app/report.cc) from short runs in this process: the figures it
// shows and when, the tables, the escaping of names, the data embedded as JSON
// (its thinning to kReportMaxPoints), and that it needs no network.

#include "app/report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <regex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/scenario_loader.h"
#include "app/session.h"

namespace seabed {
namespace {

using nlohmann::json;

Scenario shipped(const std::string& name, std::vector<std::string> overrides = {}) {
  overrides.push_back("duration_s=0.3");
  return load_scenario(std::string(SEABED_SOURCE_ROOT) + "/assets/scenarios/" + name + ".json", overrides);
}

// A run of `scenario` and its report.
struct Report {
  Scenario scenario;
  std::unique_ptr<Session> session;
  Metrics metrics;
  std::string html;
};

Report report_of(Scenario scenario, bool with_tracks = true) {
  Report r;
  r.scenario = std::move(scenario);
  r.session = std::make_unique<Session>(r.scenario);
  r.metrics = r.session->run();
  RunRecord record{&r.scenario, &r.metrics, &r.session->samples(), "", nullptr};
  if (with_tracks) record.tracks = &r.session->safety_record();
  r.html = report_html(record);
  return r;
}

// The JSON of <script type="application/json" id="ID">.
json embedded(const std::string& html, const std::string& id) {
  const std::string open = "<script type=\"application/json\" id=\"" + id + "\">";
  const std::size_t begin = html.find(open);
  if (begin == std::string::npos) return nullptr;
  const std::size_t from = begin + open.size();
  return json::parse(html.substr(from, html.find("</script>", from) - from));
}

bool has_plot(const std::string& html, const std::string& id) {
  return html.find("<div id=\"" + id + "\" class=\"plots\">") != std::string::npos;
}

TEST(ReportHtml, ShowsThePapersFiguresAndTheTablesOfARun) {
  const Report r = report_of(shipped("pick"));
  for (const char* plot : {"joint-errors", "cartesian-error", "torques", "contact-force"})
    EXPECT_TRUE(has_plot(r.html, plot)) << plot;
  // No phantoms and no speed limit in pick: not their figures.
  EXPECT_FALSE(has_plot(r.html, "phantom-force"));
  EXPECT_FALSE(has_plot(r.html, "time-rate"));
  for (const char* heading : {"<h2>Expectations</h2>", "<h2>Metrics</h2>", "<h2>Safety</h2>",
                              "<th>joint error [mrad]</th>", "<td>run completes</td>"})
    EXPECT_NE(r.html.find(heading), std::string::npos) << heading;
  EXPECT_NE(r.html.find(r.metrics.pass ? "<p class=\"verdict pass\">PASS" : "<p class=\"verdict fail\">FAIL"),
            std::string::npos);
  EXPECT_NE(r.html.find("<title>seabed: pick (extended)</title>"), std::string::npos);
}

TEST(ReportHtml, EmbedsEveryPeriodOfAShortRunWithTheMetricsAndThePlannedMarks) {
  const Report r = report_of(shipped("pick"));
  const std::size_t periods = r.session->samples().size();
  ASSERT_GT(periods, 0u);
  ASSERT_LE(periods, kReportMaxPoints);
  const json series = embedded(r.html, "seabed-series");
  ASSERT_TRUE(series.is_object());
  EXPECT_EQ(series["t_s"].size(), periods);
  EXPECT_EQ(series["joint_error_mrad"].size(), 4u);
  EXPECT_EQ(series["joint_error_mrad"][0].size(), periods);
  EXPECT_EQ(series["contact_mode"].size(), periods);
  const json meta = embedded(r.html, "seabed-meta");
  EXPECT_EQ(meta["scenario"], "pick");
  EXPECT_EQ(meta["stride"], 1);
  EXPECT_EQ(meta["dof"], 4);
  EXPECT_EQ(meta["threshold_N"], r.scenario.supervisor.contact_threshold_N);
  EXPECT_EQ(meta["metrics"]["verdict"], r.metrics.pass ? "pass" : "fail");
  EXPECT_EQ(meta["planned_marks"].size(), r.scenario.trajectory.waypoints.size());
}

TEST(ReportHtml, ThinsALongRunToAtMostTheMaximumOfPointsAndWritesNonFiniteValuesAsNull) {
  Report r = report_of(shipped("pick"));
  // Three times the maximum of hand-made periods, one of them not finite.
  std::vector<Sample> samples(3 * kReportMaxPoints + 1, r.session->samples().front());
  for (std::size_t k = 0; k < samples.size(); ++k) samples[k].t_s = 1e-3 * static_cast<double>(k);
  samples[4].tau_m_Nm(0) = std::numeric_limits<double>::quiet_NaN();
  const RunRecord record{&r.scenario, &r.metrics, &samples, "", nullptr};
  const std::string html = report_html(record);
  const json meta = embedded(html, "seabed-meta");
  EXPECT_EQ(meta["stride"], 4);  // the smallest k with ceil(15001 / k) <= 5000
  const json series = embedded(html, "seabed-series");
  EXPECT_LE(series["t_s"].size(), kReportMaxPoints);
  EXPECT_EQ(series["t_s"][1], 0.004);
  EXPECT_TRUE(series["tau_m_Nm"][0][1].is_null());
  EXPECT_NE(html.find("one period in 4"), std::string::npos);
}

TEST(ReportHtml, ShowsThePhantomsAndTheSpeedLimitWhenTheRunHasThem) {
  const Report r = report_of(shipped("chest_strike", {"safety.speed_limit.enabled=true"}));
  EXPECT_TRUE(has_plot(r.html, "phantom-force"));
  EXPECT_TRUE(has_plot(r.html, "time-rate"));
  EXPECT_NE(r.html.find("Power and force limiting"), std::string::npos);
  const json series = embedded(r.html, "seabed-series");
  ASSERT_EQ(series["phantoms"].size(), r.scenario.phantoms.size());
  EXPECT_EQ(series["phantoms"][0]["name"], r.scenario.phantoms[0].name);
  EXPECT_EQ(series["phantoms"][0]["force_N"].size(), series["t_s"].size());
  // Without the tracks (a live recording): no phantom figure.
  EXPECT_FALSE(has_plot(report_of(shipped("chest_strike"), false).html, "phantom-force"));
}

TEST(ReportHtml, EscapesTheNamesAndTextsOfTheScenario) {
  Scenario s = shipped("pick");
  s.name = "a<b & \"c\"";
  s.description = "</script><script>alert(1)</script>";
  const Report r = report_of(s);
  EXPECT_EQ(r.html.find("a<b"), std::string::npos);
  EXPECT_EQ(r.html.find("<script>alert(1)"), std::string::npos);
  EXPECT_NE(r.html.find("<title>seabed: a&lt;b &amp; &quot;c&quot; (extended)</title>"), std::string::npos);
  EXPECT_NE(r.html.find("&lt;/script&gt;&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  // In the embedded JSON the name reads back whole: '<' written as \u003c.
  EXPECT_EQ(embedded(r.html, "seabed-meta")["scenario"], s.name);
}

TEST(ReportHtml, InlinesItsScriptsAndStylesAndLoadsNothingFromTheNetwork) {
  const Report r = report_of(shipped("pick"));
  const std::string& html = r.html;
  EXPECT_NE(html.find("var uPlot=function"), std::string::npos);  // uPlot.iife.min.js
  EXPECT_NE(html.find(".uplot"), std::string::npos);               // uPlot.min.css
  EXPECT_NE(html.find("uPlot.sync("), std::string::npos);          // app/report_assets/report.js
  EXPECT_NE(html.find("The MIT License"), std::string::npos);      // uPlot's licence beside it
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(<script[^>]*\ssrc\s*=)", std::regex::icase)));
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(<link[^>]*\shref\s*=)", std::regex::icase)));
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(url\(\s*["']?(https?:)?//)", std::regex::icase)));
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_EQ(html.find("cdn"), std::string::npos);
  EXPECT_EQ(html.find("fetch("), std::string::npos);
}

TEST(JsonForScript, WritesEveryLessThanSignAsAnEscape) {
  EXPECT_EQ(json_for_script(R"({"a":"</script>"})"), R"({"a":"\u003c/script>"})");
  EXPECT_EQ(json_for_script("[1,2]"), "[1,2]");
}

}  // namespace
}  // namespace seabed
