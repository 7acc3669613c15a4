#pragma once
// Line charts for the figures PROPS writes (e.g. the paper's Fig. 8), drawn into an RGB image
// with a built-in 5x7 pixel font: no font or plotting library needed on a headless machine.

#include <array>
#include <string>
#include <vector>

#include "twin/png/png_writer.h"

namespace props {

struct ChartSeries {
  std::string name;          // empty: left out of the legend
  std::vector<double> x, y;  // a point with a non-finite y is skipped and breaks the line
  std::array<std::uint8_t, 3> color = {31, 119, 180};
  int marker_radius = 4;  // a square at each point (0: none), for a few points
  int line_width = 3;     // 1 for dense time series
};

struct ChartSpec {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  int width = 960, height = 640;
};

RgbImage lineChart(const ChartSpec& spec, const std::vector<ChartSeries>& series);

}  // namespace props
