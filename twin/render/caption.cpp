#include "twin/render/caption.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "twin/png/bitmap_font.h"

namespace props {

std::string captionText(const Caption& c) {
  char buf[160];
  std::string s;
  std::snprintf(buf, sizeof buf, "t %.2f s", c.t_s);
  s += buf;
  if (c.point_index >= 0 && c.point_count > 0) {
    std::snprintf(buf, sizeof buf, "   point %d/%d", c.point_index + 1, c.point_count);
    s += buf;
  } else if (c.point_index >= 0) {
    std::snprintf(buf, sizeof buf, "   point %d", c.point_index + 1);
    s += buf;
  }
  if (std::isfinite(c.force_n)) {
    std::snprintf(buf, sizeof buf, "   force %.1f N", c.force_n);
    s += buf;
  } else {
    s += "   force -";
  }
  if (!c.note.empty()) s += "   " + c.note;
  return s;
}

void drawCaption(RgbImage& image, const Caption& caption) {
  const int scale = std::max(1, image.height / 360);
  const int pad = 4 * scale, band = textHeight(scale) + 2 * pad;
  for (int y = std::max(0, image.height - band); y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) image.set(x, y, 28, 30, 34);
  }
  drawText(image, 2 * pad, image.height - band + pad, captionText(caption), scale,
           Rgb8{240, 240, 240});
}

}  // namespace props
