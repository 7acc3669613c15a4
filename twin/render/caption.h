#pragma once
// The caption strip of a video frame: time, path point and contact force, in the 5x7 font on a
// dark band along the bottom of the image.

#include <limits>
#include <string>

#include "twin/png/png_writer.h"

namespace props {

struct Caption {
  double t_s = 0.0;
  int point_index = -1;  // -1: no path
  int point_count = 0;
  double force_n = std::numeric_limits<double>::quiet_NaN();  // NaN: not known
  std::string note;                                           // e.g. "ik failed"
};

// "t 12.37 s   point 123/4567   force 19.8 N   note", over the bottom rows of the image.
std::string captionText(const Caption& caption);
void drawCaption(RgbImage& image, const Caption& caption);

}  // namespace props
