#pragma once
// Writes 8-bit RGB images as PNG (libpng), whole or not at all.

#include <cstdint>
#include <string>
#include <vector>

namespace props {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, top row first, 3 bytes a pixel

  RgbImage() = default;
  RgbImage(int w, int h, std::uint8_t fill = 255) : width(w), height(h), rgb(3u * w * h, fill) {}
  void set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    std::uint8_t* p = &rgb[3u * (static_cast<std::size_t>(y) * width + x)];
    p[0] = r;
    p[1] = g;
    p[2] = b;
  }
};

// Throws InputError naming the path when it cannot be written.
void writePng(const std::string& path, const RgbImage& image);

}  // namespace props
