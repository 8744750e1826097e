// sweep.html (app/sweep_report.cc): the table of runs with the verdict cells
// marked, names escaped, the data embedded as JSON, and nothing loaded from
// the network.

#include <gtest/gtest.h>

#include <regex>

#include "app/sweep.h"
#include "app/sweep_internal.h"

namespace seabed {
namespace {

using namespace sweep_detail;
using nlohmann::json;

CsvTable table_of_two_runs() {
  SweepSpec spec;
  spec.parameters = {"control.contact_threshold_N"};
  spec.values = {{json(5)}, {json(10)}};
  CsvTable t;
  t.header = csv_header(spec);
  Metrics passing;
  passing.pass = true;
  t.rows[0] = row_of(spec, 0, &passing, "");
  t.rows[1] = row_of(spec, 1, nullptr, "a <b> error");
  return t;
}

json embedded(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"seabed-sweep\">";
  const std::size_t from = html.find(open) + open.size();
  return json::parse(html.substr(from, html.find("</script>", from) - from));
}

TEST(SweepHtml, ListsEveryRunWithItsVerdictMarked) {
  const std::string html = sweep_html(table_of_two_runs(), "threshold");
  EXPECT_NE(html.find("<title>seabed sweep: threshold</title>"), std::string::npos);
  EXPECT_NE(html.find("sweep of 2 runs"), std::string::npos);
  EXPECT_NE(html.find("<h2>Metrics against control.contact_threshold_N</h2>"), std::string::npos);
  EXPECT_NE(html.find("<div id=\"sweep-plots\" class=\"plots\">"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"pass\">pass</td>"), std::string::npos);   // run 0's verdict
  EXPECT_NE(html.find("<td class=\"fail\">error</td>"), std::string::npos);  // run 1's
  EXPECT_EQ(html.find("<td class=\"pass\">none</td>"), std::string::npos);   // iso_verdict none: no mark
  EXPECT_NE(html.find("<td>a &lt;b&gt; error</td>"), std::string::npos);
}

TEST(SweepHtml, EmbedsTheTableAndTheNumberOfParameters) {
  const CsvTable t = table_of_two_runs();
  const json data = embedded(sweep_html(t, "</script>x"));
  EXPECT_EQ(data["title"], "</script>x");
  EXPECT_EQ(data["parameters"], 1);
  EXPECT_EQ(data["columns"], json(t.header));
  ASSERT_EQ(data["rows"].size(), 2u);
  EXPECT_EQ(data["rows"][1][0], "1");
}

TEST(SweepHtml, EscapesTheTitleAndLoadsNothingFromTheNetwork) {
  const std::string html = sweep_html(table_of_two_runs(), "<b>&");
  EXPECT_NE(html.find("<h1>&lt;b&gt;&amp; <small>"), std::string::npos);
  EXPECT_EQ(html.find("<b>&"), std::string::npos);
  EXPECT_NE(html.find("var uPlot=function"), std::string::npos);  // inlined
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(<script[^>]*\ssrc\s*=)", std::regex::icase)));
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(<link[^>]*\shref\s*=)", std::regex::icase)));
  EXPECT_EQ(html.find("@import"), std::string::npos);
}

}  // namespace
}  // namespace seabed
