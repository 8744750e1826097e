#pragma once
// A small SVG line plot for the generated docs (no dependencies): series of
// (x, y) points on shared axes, with ticks, labels, a legend and optional
// shaded x-bands (e.g. contact mode).

#include <string>
#include <vector>

namespace seabed {

struct PlotSeries {
  std::string label;
  std::string color;  // CSS colour
  std::vector<double> x, y;
};

struct PlotBand {
  double x0 = 0.0, x1 = 0.0;
  std::string color = "rgba(255,160,0,0.2)";
};

struct Plot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotBand> bands;
  int width = 720, height = 300;

  std::string svg() const;
};

}  // namespace seabed
