#pragma once
// Checks of rendered images: the difference from a stored reference within a tolerance, and
// whether an image shows anything at all (a blank or black frame is a failed render).

#include <string>

#include "twin/png/png_writer.h"

namespace props {

struct ImageDiff {
  bool same_size = false;
  double mean_abs = 0.0;      // mean |a - b| over every channel, 0..255
  double fraction_off = 0.0;  // pixels with a channel off by more than `pixel_tolerance`
  int max_abs = 0;
};

ImageDiff compareImages(const RgbImage& a, const RgbImage& b, int pixel_tolerance = 32);

struct ImageTolerance {
  double mean_abs = 2.0;       // levels
  double fraction_off = 0.01;  // 1 % of the pixels may differ by more than pixel_tolerance
  int pixel_tolerance = 32;
};

// Why an image is no picture: "black" (nearly every pixel dark), "blank" (nearly every pixel
// one colour) or empty when it has content: at least `min_fraction` of its pixels differ from
// the most common colour.
std::string blankness(const RgbImage& image, double min_fraction = 0.01);

// The check of a render against its reference: empty when it passes, else why not.
std::string checkAgainstReference(const RgbImage& image, const RgbImage& reference,
                                  const ImageTolerance& tolerance = {});

}  // namespace props
