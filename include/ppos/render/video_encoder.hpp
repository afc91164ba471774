#pragma once
/// @file
/// Videos through Debian's FFmpeg, run as a subprocess: H.264 MP4 from raw frames, and a
/// palette-optimised GIF from the MP4.

#include <sys/types.h>

#include <string>
#include <vector>

#include "ppos/render/offscreen_renderer.hpp"

namespace ppos::render {

/// Runs `argv` (argv[0] looked up on PATH, no shell) and waits; returns its exit status (128 +
/// signal when killed). Throws std::runtime_error naming the program when it cannot start.
int run_program(const std::vector<std::string>& argv);

/// Streams RGB frames to `ffmpeg`, which encodes them as H.264 (libx264, yuv420p, so that every
/// player reads it) into an MP4 file.
class Mp4Encoder {
 public:
  /// Starts ffmpeg writing `path` (overwritten) at `fps` frames per second. Width and height
  /// must be even (yuv420p). Throws std::invalid_argument for bad sizes or fps, and
  /// std::runtime_error when ffmpeg cannot start (naming the Debian package).
  Mp4Encoder(const std::string& path, int width, int height, double fps);
  /// Ends ffmpeg if finish() was not called (the file is then incomplete).
  ~Mp4Encoder();
  Mp4Encoder(const Mp4Encoder&) = delete;
  Mp4Encoder& operator=(const Mp4Encoder&) = delete;

  /// Appends one frame of the constructor's size; throws std::invalid_argument for another size
  /// and std::runtime_error when ffmpeg has stopped reading.
  void write(const Image& frame);
  /// Closes the stream and waits for ffmpeg; throws std::runtime_error naming the file when it
  /// failed.
  void finish();
  int frames() const { return frames_; }

 private:
  std::string path_;
  int width_, height_;
  int fd_ = -1;  ///< ffmpeg's stdin
  pid_t pid_ = -1;
  int frames_ = 0;
};

/// GIF settings: the defaults give ~600 KB for 6 s of one HalfCheetah (a floor grid that scrolls
/// under the tracking camera is most of it).
struct GifOptions {
  int width = 640;         ///< pixels per panel (height keeps the aspect ratio)
  double fps = 8;          ///< frames per second (the playback speed stays real time)
  int colours = 32;        ///< palette size (2..256)
  double max_seconds = 6;  ///< length of the clip, from the start (0: the whole video)
};

/// Converts the video at `mp4_path` into a GIF at `gif_path` with one palette computed over the
/// whole clip (palettegen/paletteuse, changes-only frames). Throws std::runtime_error naming the
/// file when ffmpeg fails.
void make_gif(const std::string& mp4_path, const std::string& gif_path,
              const GifOptions& options = {});

}  // namespace ppos::render
