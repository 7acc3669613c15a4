#pragma once
// How a tool path is coloured: by the kind of move, by the collision mark of each point (the
// paper's grid points marked 1), or by the contact force recorded along it, with a legend or a
// colour bar drawn on the image. The marks come from whichever stage made them; each is one
// value per point over all paths in order (path 0's points, then path 1's, ...).

#include <cstdint>
#include <string>
#include <vector>

#include "twin/core/tool_path.h"
#include "twin/png/bitmap_font.h"

namespace props {

enum class ColorBy { kKind, kCollision, kForce };
const char* toString(ColorBy by);
// "kind", "collision" or "force"; throws std::invalid_argument for another name.
ColorBy colorByFromString(const std::string& name);

struct PathColoring {
  ColorBy by = ColorBy::kKind;
  std::vector<std::uint8_t> collision;  // 1: in collision; empty: not checked (drawn grey)
  std::vector<double> force_n;          // recorded force; empty: not recorded; NaN: no contact
  double force_min_n = 0.0, force_max_n = 40.0;  // the colour bar's range
};

Rgb8 kindColor(MoveKind kind);
// A blue-to-red ramp over [min, max] (clamped); grey for NaN.
Rgb8 forceColor(double force_n, double min_n, double max_n);

// One colour a point, over all paths in order. Throws std::invalid_argument when the coloring's
// marks are neither empty nor one a point ("expected N collision marks, got M").
std::vector<Rgb8> pathPointColors(const std::vector<ToolPath>& paths, const PathColoring& coloring);

// The legend (kinds, collision marks) or the force colour bar, in the image's top-left corner.
void drawPathLegend(RgbImage& img, const PathColoring& coloring);

}  // namespace props
