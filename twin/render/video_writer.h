#pragma once
// MP4/H.264 video through the ffmpeg program: raw RGB frames are piped to
//   ffmpeg -f rawvideo -pix_fmt rgb24 -s WxH -r FPS -i - -c:v libx264 -pix_fmt yuv420p FILE
// The file is written beside its name and renamed into place by finish(): a reader sees no file
// or the whole video.

#include <string>

#include "twin/png/png_writer.h"

namespace props {

class VideoWriter {
 public:
  // Starts ffmpeg. Width and height must be even (yuv420p). Throws InputError when ffmpeg
  // cannot be started or the folder cannot be written.
  VideoWriter(const std::string& path, int width, int height, double fps);
  ~VideoWriter();  // without finish(): stops ffmpeg and removes the partial file
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Throws InputError when the frame has another size or ffmpeg has gone.
  void write(const RgbImage& frame);
  // Closes the pipe, waits for ffmpeg and renames the file into place; throws InputError when
  // ffmpeg failed (its last message is in the error).
  void finish();
  int frames() const { return frames_; }

 private:
  void stop();

  std::string path_, partial_;
  int width_, height_;
  int fd_ = -1;
  int pid_ = -1;
  int frames_ = 0;
};

}  // namespace props
