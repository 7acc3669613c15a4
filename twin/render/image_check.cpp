#include "twin/render/image_check.h"

#include <cstdio>
#include <cstdlib>
#include <map>

namespace props {

ImageDiff compareImages(const RgbImage& a, const RgbImage& b, int pixel_tolerance) {
  ImageDiff d;
  d.same_size = a.width == b.width && a.height == b.height && a.rgb.size() == b.rgb.size();
  if (!d.same_size || a.rgb.empty()) return d;
  long long sum = 0, off = 0;
  for (std::size_t p = 0; p < a.rgb.size(); p += 3) {
    int worst = 0;
    for (int k = 0; k < 3; ++k) {
      const int diff = std::abs(static_cast<int>(a.rgb[p + k]) - static_cast<int>(b.rgb[p + k]));
      sum += diff;
      worst = std::max(worst, diff);
    }
    d.max_abs = std::max(d.max_abs, worst);
    if (worst > pixel_tolerance) ++off;
  }
  d.mean_abs = static_cast<double>(sum) / static_cast<double>(a.rgb.size());
  d.fraction_off = static_cast<double>(off) / static_cast<double>(a.rgb.size() / 3);
  return d;
}

std::string blankness(const RgbImage& image, double min_fraction) {
  const std::size_t pixels = image.rgb.size() / 3;
  if (pixels == 0) return "empty";
  std::map<std::uint32_t, std::size_t> counts;
  std::size_t dark = 0;
  for (std::size_t p = 0; p < image.rgb.size(); p += 3) {
    const std::uint8_t r = image.rgb[p], g = image.rgb[p + 1], b = image.rgb[p + 2];
    ++counts[(static_cast<std::uint32_t>(r) << 16) | (g << 8) | b];
    if (r < 16 && g < 16 && b < 16) ++dark;
  }
  std::size_t most = 0;
  for (const auto& [color, n] : counts) most = std::max(most, n);
  const double limit = (1.0 - min_fraction) * static_cast<double>(pixels);
  if (static_cast<double>(dark) >= limit) return "black";
  if (static_cast<double>(most) >= limit) return "blank";
  return "";
}

std::string checkAgainstReference(const RgbImage& image, const RgbImage& reference,
                                  const ImageTolerance& t) {
  if (const std::string why = blankness(image); !why.empty()) return "the image is " + why;
  const ImageDiff d = compareImages(image, reference, t.pixel_tolerance);
  char buf[200];
  if (!d.same_size) {
    std::snprintf(buf, sizeof buf, "the image is %dx%d, the reference %dx%d", image.width,
                  image.height, reference.width, reference.height);
    return buf;
  }
  if (d.mean_abs > t.mean_abs || d.fraction_off > t.fraction_off) {
    std::snprintf(buf, sizeof buf,
                  "mean difference %.3f levels (tolerance %.3f), %.3f %% of pixels off by more "
                  "than %d (tolerance %.3f %%)",
                  d.mean_abs, t.mean_abs, 100.0 * d.fraction_off, t.pixel_tolerance,
                  100.0 * t.fraction_off);
    return buf;
  }
  return "";
}

}  // namespace props
