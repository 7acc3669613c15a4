#include "twin/png/chart.h"

#include "twin/png/bitmap_font.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>

namespace props {
namespace {

using Color = Rgb8;

void line(RgbImage& img, double x0, double y0, double x1, double y1, Color c, int thick) {
  const int n = static_cast<int>(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0)));
    const int y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
    for (int dy = -thick / 2; dy <= thick / 2; ++dy) {
      for (int dx = -thick / 2; dx <= thick / 2; ++dx) img.set(x + dx, y + dy, c[0], c[1], c[2]);
    }
  }
}

std::string tickLabel(double v, bool log) {
  char buf[32];
  if (log) {
    std::snprintf(buf, sizeof buf, "1E%d", static_cast<int>(std::lround(v)));
  } else {
    std::snprintf(buf, sizeof buf, "%.5g", v);
  }
  return buf;
}

constexpr Color kBlack = {0, 0, 0}, kGrid = {225, 225, 225};

// A value on an axis: its log10 on a log axis.
double axisValue(bool log, double v) {
  return log ? std::log10(v) : v;
}

// The ranges the axes show, in axis values (decades on a log axis).
struct AxisRanges {
  double x_lo, x_hi, y_lo, y_hi;
};

// Ranges that hold every point drawn: a log y axis in whole decades, a linear one from 0 (or
// below) with a tenth more above.
AxisRanges dataRanges(const ChartSpec& spec, const std::vector<ChartSeries>& series) {
  auto tx = [&](double v) { return axisValue(spec.log_x, v); };
  auto ty = [&](double v) { return axisValue(spec.log_y, v); };
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
  for (const auto& s : series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i]) || (spec.log_y && s.y[i] <= 0)) continue;
      x_lo = std::min(x_lo, tx(s.x[i]));
      x_hi = std::max(x_hi, tx(s.x[i]));
      y_lo = std::min(y_lo, ty(s.y[i]));
      y_hi = std::max(y_hi, ty(s.y[i]));
    }
  }
  if (x_lo > x_hi) x_lo = 0, x_hi = 1;
  if (y_lo > y_hi) y_lo = 0, y_hi = 1;
  if (spec.log_y) {
    y_lo = std::floor(y_lo);
    y_hi = std::ceil(y_hi);
  } else {
    y_lo = std::min(0.0, y_lo);
    y_hi = y_hi > 0 ? y_hi * 1.1 : 1.0;
  }
  if (y_hi - y_lo < 1e-12) y_hi = y_lo + 1;
  if (x_hi - x_lo < 1e-12) x_hi = x_lo + 1;
  return {x_lo, x_hi, y_lo, y_hi};
}

// The plot's place on the picture (its left and top edges, width and height) and its axes'
// ranges, so that every layer puts a data point at the same pixel.
struct Plot {
  const ChartSpec& spec;
  int left, top, pw, ph;
  AxisRanges r;
  // A data point's pixel column and row.
  double px(double v) const {
    return left + (axisValue(spec.log_x, v) - r.x_lo) / (r.x_hi - r.x_lo) * pw;
  }
  double py(double v) const {
    return top + ph - (axisValue(spec.log_y, v) - r.y_lo) / (r.y_hi - r.y_lo) * ph;
  }
};

// The grid with its tick labels, and the two axes.
void drawAxes(RgbImage& img, const Plot& p) {
  const ChartSpec& spec = p.spec;
  const int left = p.left, top = p.top, pw = p.pw, ph = p.ph;
  const double x_lo = p.r.x_lo, x_hi = p.r.x_hi, y_lo = p.r.y_lo, y_hi = p.r.y_hi;
  // Grid and ticks: decades on log axes, ten steps on linear ones.
  int x_steps = spec.log_x ? static_cast<int>(std::lround(x_hi - x_lo)) : 10;
  // Fewer ticks where their labels would run into each other.
  for (int widest = 0; !spec.log_x && x_steps > 2; x_steps /= 2, widest = 0) {
    for (int i = 0; i <= x_steps; ++i) {
      widest = std::max(widest, textWidth(tickLabel(x_lo + (x_hi - x_lo) * i / x_steps, false), 2));
    }
    if ((widest + 12) * x_steps <= pw) break;
  }
  for (int i = 0; i <= x_steps; ++i) {
    const double v = x_lo + (x_hi - x_lo) * i / x_steps;
    const double X = left + static_cast<double>(pw) * i / x_steps;
    line(img, X, top, X, top + ph, kGrid, 1);
    const std::string label = tickLabel(v, spec.log_x);
    drawText(img, static_cast<int>(X) - textWidth(label, 2) / 2, top + ph + 10, label, 2, kBlack);
  }
  int y_steps = spec.log_y ? static_cast<int>(std::lround(y_hi - y_lo)) : 10;
  while (!spec.log_y && y_steps > 2 && ph / y_steps < 24) y_steps /= 2;  // labels 14 px high
  for (int i = 0; i <= y_steps; ++i) {
    const double v = y_lo + (y_hi - y_lo) * i / y_steps;
    const double Y = top + ph - static_cast<double>(ph) * i / y_steps;
    line(img, left, Y, left + pw, Y, kGrid, 1);
    const std::string label = tickLabel(v, spec.log_y);
    drawText(img, left - 10 - textWidth(label, 2), static_cast<int>(Y) - 7, label, 2, kBlack);
  }
  line(img, left, top, left, top + ph, kBlack, 2);
  line(img, left, top + ph, left + pw, top + ph, kBlack, 2);
}

// Each series' line and markers; a point that cannot be drawn breaks its line.
void drawSeries(RgbImage& img, const Plot& p, const std::vector<ChartSeries>& series) {
  const ChartSpec& spec = p.spec;
  for (const auto& s : series) {
    bool have = false;
    double X0 = 0, Y0 = 0;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i]) || (spec.log_y && s.y[i] <= 0)) {
        have = false;
        continue;
      }
      const double X = p.px(s.x[i]), Y = p.py(s.y[i]);
      if (have) line(img, X0, Y0, X, Y, s.color, s.line_width);
      const int r = s.marker_radius;
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx)
          img.set(static_cast<int>(X) + dx, static_cast<int>(Y) + dy, s.color[0], s.color[1],
                  s.color[2]);
      }
      X0 = X;
      Y0 = Y;
      have = true;
    }
  }
}

// The title, the axes' labels and the legend of the named series.
void drawLabels(RgbImage& img, const Plot& p, const std::vector<ChartSeries>& series) {
  const ChartSpec& spec = p.spec;
  const int left = p.left, top = p.top, pw = p.pw, ph = p.ph;
  drawText(img, (spec.width - textWidth(spec.title, 3)) / 2, 15, spec.title, 3, kBlack);
  drawText(img, left + (pw - textWidth(spec.x_label, 2)) / 2, spec.height - 35, spec.x_label, 2,
           kBlack);
  drawText(img, 15, top + (ph + textWidth(spec.y_label, 2)) / 2, spec.y_label, 2, kBlack, true);
  // Legend, top right inside the plot.
  int ly = top + 12;
  for (const auto& s : series) {
    if (s.name.empty()) continue;
    const int lx = left + pw - 20 - textWidth(s.name, 2) - 40;
    line(img, lx, ly + 7, lx + 30, ly + 7, s.color, 3);
    drawText(img, lx + 40, ly, s.name, 2, kBlack);
    ly += 24;
  }
}

}  // namespace

RgbImage lineChart(const ChartSpec& spec, const std::vector<ChartSeries>& series) {
  RgbImage img(spec.width, spec.height, 255);
  const int left = 100, right = 30, top = 60, bottom = 80;
  const int pw = spec.width - left - right, ph = spec.height - top - bottom;
  const Plot p{spec, left, top, pw, ph, dataRanges(spec, series)};
  drawAxes(img, p);
  drawSeries(img, p, series);
  drawLabels(img, p, series);
  return img;
}

}  // namespace props
