#pragma once
// Line charts for the figures PROPS writes (e.g. the paper's Fig. 8), drawn into an RGB image
// with a built-in 5x7 pixel font: no font or plotting library needed on a headless machine.

#include <array>
#include <string>
#include <vector>

#include "twin/png/png_writer.h"

namespace props {

struct ChartSeries {
  std::string name;
  std::vector<double> x, y;  // points with non-finite y are skipped
  std::array<std::uint8_t, 3> color = {31, 119, 180};
};

struct ChartSpec {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  int width = 960, height = 640;
};

RgbImage lineChart(const ChartSpec& spec, const std::vector<ChartSeries>& series);

}  // namespace props
