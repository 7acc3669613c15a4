#pragma once
// A 5x7 pixel font for text on images (chart labels, video captions): no font library needed on
// a headless machine. Letters are drawn upper-case; space and unknown characters leave a gap.

#include <array>
#include <cstdint>
#include <string>

#include "twin/png/png_writer.h"

namespace props {

using Rgb8 = std::array<std::uint8_t, 3>;

// Draws `text` with its top-left corner at (x, y), each font pixel a scale x scale square; with
// `vertical` the text runs upwards from (x, y) (a y-axis label). Pixels off the image are skipped.
void drawText(RgbImage& image, int x, int y, const std::string& text, int scale, Rgb8 color,
              bool vertical = false);

// Width in pixels of `text` at `scale` (6 font pixels a character, the last column blank).
int textWidth(const std::string& text, int scale);

// Height in pixels of a line of text at `scale`.
inline int textHeight(int scale) {
  return 7 * scale;
}

}  // namespace props
