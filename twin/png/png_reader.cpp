#include "twin/png/png_reader.h"

#include <cstring>

#include <png.h>

#include "twin/core/error.h"

namespace props {

RgbImage readPng(const std::string& path) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    throw InputError(path + ": not a readable PNG file (" + image.message + ")");
  }
  image.format = PNG_FORMAT_RGB;
  RgbImage out(static_cast<int>(image.width), static_cast<int>(image.height), 0);
  if (!png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr)) {
    const std::string message = image.message;
    png_image_free(&image);
    throw InputError(path + ": the PNG file is damaged (" + message + ")");
  }
  return out;
}

}  // namespace props
