#pragma once
// Reads PNG files (libpng) into 8-bit RGB: stored reference images for tests and regression.

#include <string>

#include "twin/png/png_writer.h"

namespace props {

// Any PNG colour type, converted to 8-bit RGB (alpha composited on black). Throws InputError
// naming the file when it cannot be read or is not a PNG.
RgbImage readPng(const std::string& path);

}  // namespace props
