// The SVG line plot of the generated docs (tools/svg_plot.h): points land
// inside the plot area in the right order, text is escaped, and non-finite or
// missing samples leave a gap instead of "nan" or a read past the data.
#include "tools/svg_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <regex>
#include <string>
#include <vector>

namespace seabed {
namespace {

// The (x, y) pairs of every polyline, in order.
std::vector<std::vector<std::pair<double, double>>> polylines(const std::string& svg) {
  std::vector<std::vector<std::pair<double, double>>> out;
  const std::regex line("<polyline[^>]*points=\"([^\"]*)\"");
  const std::regex point("(-?[0-9.e+-]+),(-?[0-9.e+-]+)");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), line); it != std::sregex_iterator(); ++it) {
    const std::string points = (*it)[1];
    out.emplace_back();
    for (auto p = std::sregex_iterator(points.begin(), points.end(), point); p != std::sregex_iterator(); ++p)
      out.back().emplace_back(std::stod((*p)[1]), std::stod((*p)[2]));
  }
  return out;
}

TEST(SvgPlot, PointsLandInsideThePlotAreaWithXToTheRightAndYUp) {
  Plot plot;
  plot.series.push_back({"rising", "#000", {0.0, 1.0, 2.0}, {10.0, 20.0, 30.0}});
  const std::string svg = plot.svg();
  const auto lines = polylines(svg);
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0].size(), 3u);
  // The plot area: 70 px from the left, 150 from the right, 30 from the top, 45 from the bottom.
  for (const auto& [x, y] : lines[0]) {
    EXPECT_GE(x, 70.0 - 1e-9);
    EXPECT_LE(x, plot.width - 150.0 + 1e-9);
    EXPECT_GE(y, 30.0 - 1e-9);
    EXPECT_LE(y, plot.height - 45.0 + 1e-9);
  }
  EXPECT_NEAR(lines[0][0].first, 70.0, 1e-9);
  EXPECT_NEAR(lines[0][2].first, plot.width - 150.0, 1e-9);
  EXPECT_GT(lines[0][0].second, lines[0][2].second) << "larger y is higher up (smaller SVG y)";
  // Equal steps in x and y are equal steps on the page (coordinates are
  // written with 6 significant digits: within 0.01 px).
  EXPECT_NEAR(lines[0][1].first - lines[0][0].first, lines[0][2].first - lines[0][1].first, 0.01);
  EXPECT_NEAR(lines[0][1].second - lines[0][0].second, lines[0][2].second - lines[0][1].second, 0.01);
}

TEST(SvgPlot, TextIsEscaped) {
  Plot plot;
  plot.title = "F <= 10 N & more";
  plot.x_label = "t > 0";
  plot.series.push_back({"a \"b\"", "#000", {0.0, 1.0}, {0.0, 1.0}});
  const std::string svg = plot.svg();
  EXPECT_NE(svg.find("F &lt;= 10 N &amp; more"), std::string::npos);
  EXPECT_NE(svg.find("t &gt; 0"), std::string::npos);
  EXPECT_NE(svg.find("a &quot;b&quot;"), std::string::npos);
  EXPECT_EQ(svg.find("F <="), std::string::npos);
}

TEST(SvgPlot, NonFiniteSamplesLeaveAGapAndShorterYEndsTheSeries) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Plot plot;
  plot.series.push_back({"gappy", "#000", {0, 1, 2, 3, 4, 5}, {1, 2, nan, 4, inf, 6}});
  plot.series.push_back({"short y", "#f00", {0, 1, 2, 3}, {1, 2}});
  const std::string svg = plot.svg();
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
  const auto lines = polylines(svg);
  // gappy: (0,1)(1,2) | (3,4) | (5,6); short y: (0,1)(1,2).
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].size(), 2u);
  EXPECT_EQ(lines[1].size(), 1u);
  EXPECT_EQ(lines[2].size(), 1u);
  EXPECT_EQ(lines[3].size(), 2u);
  // The axes span the finite samples only: the largest x (5) is at the right edge.
  EXPECT_NEAR(lines[2][0].first, plot.width - 150.0, 1e-9);
}

TEST(SvgPlot, AnEmptyOrFlatPlotStillHasFiniteAxes) {
  Plot empty;
  EXPECT_EQ(empty.svg().find("nan"), std::string::npos);
  Plot flat;
  flat.series.push_back({"flat", "#000", {0.0, 1.0}, {2.0, 2.0}});
  const auto lines = polylines(flat.svg());
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NEAR(lines[0][0].second, lines[0][1].second, 1e-9);
  EXPECT_TRUE(std::isfinite(lines[0][0].second));
}

}  // namespace
}  // namespace seabed
