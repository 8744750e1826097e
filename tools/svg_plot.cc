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

// Text as SVG character data: a label may hold <, > or & ("F <= 10 N").
std::string escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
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
  // A point is drawn when both its coordinates are finite (a gap otherwise),
  // and only up to the shorter of x and y.
  const auto points = [](const PlotSeries& s) { return std::min(s.x.size(), s.y.size()); };
  const auto drawn = [](const PlotSeries& s, std::size_t i) { return std::isfinite(s.x[i]) && std::isfinite(s.y[i]); };
  for (const PlotSeries& s : series)
    for (std::size_t i = 0; i < points(s); ++i) {
      if (!drawn(s, i)) continue;
      x_min = std::min(x_min, s.x[i]), x_max = std::max(x_max, s.x[i]);
      y_min = std::min(y_min, s.y[i]), y_max = std::max(y_max, s.y[i]);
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
      << "<text x=\"" << left << "\" y=\"18\" font-size=\"13\">" << escaped(title) << "</text>\n";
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
      << escaped(x_label) << "</text>\n"
      << "<text transform=\"translate(14," << top + h / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
      << escaped(y_label) << "</text>\n";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const PlotSeries& s = series[k];
    // At most ~2000 points per series: every n-th sample; a non-finite one
    // ends a polyline and the next finite one starts another.
    const std::size_t stride = std::max<std::size_t>(1, points(s) / 2000);
    bool open = false;
    for (std::size_t i = 0; i < points(s); i += stride) {
      if (!drawn(s, i)) {
        if (open) out << "\"/>\n";
        open = false;
        continue;
      }
      if (!open)
        out << "<polyline fill=\"none\" stroke-width=\"1.3\" stroke=\"" << escaped(s.color) << "\" points=\"";
      open = true;
      out << px(s.x[i]) << ',' << py(s.y[i]) << ' ';
    }
    if (open) out << "\"/>\n";
    const double ly = top + 12 + 16 * static_cast<double>(k);
    out << "<line x1=\"" << left + w + 10 << "\" y1=\"" << ly << "\" x2=\"" << left + w + 28
        << "\" y2=\"" << ly << "\" stroke=\"" << s.color << "\" stroke-width=\"2\"/><text x=\""
        << left + w + 32 << "\" y=\"" << ly + 4 << "\">" << escaped(s.label) << "</text>\n";
  }
  out << "</svg>\n";
  return out.str();
}

}  // namespace seabed
