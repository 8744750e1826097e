#include "svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace seabed {
namespace {

// A "nice" tick step for a range, 1-2-5 times a power of ten.
double tick_step(double span) {
  const double raw = span / 5.0;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * power) return m * power;
  return 10.0 * power;
}

std::string format(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return text;
}

}  // namespace

std::string Plot::svg() const {
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
  double y_min = x_min, y_max = -x_min;
  for (const PlotSeries& s : series) {
    for (double v : s.x) x_min = std::min(x_min, v), x_max = std::max(x_max, v);
    for (double v : s.y) y_min = std::min(y_min, v), y_max = std::max(y_max, v);
  }
  if (!(x_max > x_min)) x_min = 0.0, x_max = 1.0;
  if (!(y_max > y_min)) y_min -= 1.0, y_max += 1.0;
  const double pad = 0.05 * (y_max - y_min);
  y_min -= pad;
  y_max += pad;
  const double left = 70, right = 150, top = 30, bottom = 45;
  const double w = width - left - right, h = height - top - bottom;
  const auto px = [&](double x) { return left + (x - x_min) / (x_max - x_min) * w; };
  const auto py = [&](double y) { return top + (y_max - y) / (y_max - y_min) * h; };

  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << left << "\" y=\"18\" font-size=\"13\">" << title << "</text>\n";
  for (const PlotBand& b : bands)
    out << "<rect x=\"" << px(b.x0) << "\" y=\"" << top << "\" width=\"" << px(b.x1) - px(b.x0)
        << "\" height=\"" << h << "\" fill=\"" << b.color << "\"/>\n";
  const double xs = tick_step(x_max - x_min), ys = tick_step(y_max - y_min);
  for (double x = std::ceil(x_min / xs) * xs; x <= x_max + 1e-12; x += xs)
    out << "<line x1=\"" << px(x) << "\" y1=\"" << top << "\" x2=\"" << px(x) << "\" y2=\""
        << top + h << "\" stroke=\"#eee\"/><text x=\"" << px(x) << "\" y=\"" << top + h + 14
        << "\" text-anchor=\"middle\">" << format(x) << "</text>\n";
  for (double y = std::ceil(y_min / ys) * ys; y <= y_max + 1e-12; y += ys)
    out << "<line x1=\"" << left << "\" y1=\"" << py(y) << "\" x2=\"" << left + w << "\" y2=\""
        << py(y) << "\" stroke=\"#eee\"/><text x=\"" << left - 6 << "\" y=\"" << py(y) + 4
        << "\" text-anchor=\"end\">" << format(y) << "</text>\n";
  out << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << w << "\" height=\"" << h
      << "\" fill=\"none\" stroke=\"#888\"/>\n"
      << "<text x=\"" << left + w / 2 << "\" y=\"" << height - 8 << "\" text-anchor=\"middle\">"
      << x_label << "</text>\n"
      << "<text transform=\"translate(14," << top + h / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
      << y_label << "</text>\n";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const PlotSeries& s = series[k];
    out << "<polyline fill=\"none\" stroke-width=\"1.3\" stroke=\"" << s.color << "\" points=\"";
    // At most ~2000 points per series: every n-th sample.
    const std::size_t stride = std::max<std::size_t>(1, s.x.size() / 2000);
    for (std::size_t i = 0; i < s.x.size(); i += stride) out << px(s.x[i]) << ',' << py(s.y[i]) << ' ';
    out << "\"/>\n";
    const double ly = top + 12 + 16 * static_cast<double>(k);
    out << "<line x1=\"" << left + w + 10 << "\" y1=\"" << ly << "\" x2=\"" << left + w + 28
        << "\" y2=\"" << ly << "\" stroke=\"" << s.color << "\" stroke-width=\"2\"/><text x=\""
        << left + w + 32 << "\" y=\"" << ly + 4 << "\">" << s.label << "</text>\n";
  }
  out << "</svg>\n";
  return out.str();
}

}  // namespace seabed
