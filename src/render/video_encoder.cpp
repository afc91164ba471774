#include "ppos/render/video_encoder.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>

extern char** environ;

namespace ppos::render {

namespace {

/// Starts argv with its stdin on `stdin_fd` (-1: inherited); returns the child's pid.
pid_t spawn(const std::vector<std::string>& argv, int stdin_fd) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (stdin_fd >= 0) {
    posix_spawn_file_actions_adddup2(&actions, stdin_fd, STDIN_FILENO);
    posix_spawn_file_actions_addclose(&actions, stdin_fd);
  }
  pid_t pid = -1;
  const int err = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (err != 0) {
    throw std::runtime_error("cannot run '" + argv[0] + "': " + std::strerror(err) +
                             (argv[0] == "ffmpeg" || argv[0] == "ffprobe"
                                  ? " (Debian package ffmpeg; scripts/install_deps.sh installs it)"
                                  : ""));
  }
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

std::string number(double x) {
  char out[32];
  std::snprintf(out, sizeof(out), "%.6g", x);
  return out;
}

}  // namespace

int run_program(const std::vector<std::string>& argv) {
  return wait_for(spawn(argv, -1));
}

Mp4Encoder::Mp4Encoder(const std::string& path, int width, int height, double fps)
    : path_(path), width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width % 2 || height % 2) {
    throw std::invalid_argument("Mp4Encoder: " + path + ": size " + std::to_string(width) + "x" +
                                std::to_string(height) + " must be positive and even");
  }
  if (!(fps > 0 && fps <= 1000)) {
    throw std::invalid_argument("Mp4Encoder: " + path + ": fps " + number(fps) +
                                " is outside (0, 1000]");
  }
  // A write to an ffmpeg that has exited must fail with EPIPE, not kill this process.
  std::signal(SIGPIPE, SIG_IGN);
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    throw std::runtime_error("Mp4Encoder: pipe: " + std::string(std::strerror(errno)));
  }
  const std::vector<std::string> argv = {"ffmpeg",
                                         "-nostdin",
                                         "-y",
                                         "-loglevel",
                                         "error",
                                         "-f",
                                         "rawvideo",
                                         "-pix_fmt",
                                         "rgb24",
                                         "-s",
                                         std::to_string(width) + "x" + std::to_string(height),
                                         "-r",
                                         number(fps),
                                         "-i",
                                         "pipe:0",
                                         "-an",
                                         "-c:v",
                                         "libx264",
                                         "-preset",
                                         "medium",
                                         "-crf",
                                         "20",
                                         "-pix_fmt",
                                         "yuv420p",
                                         "-movflags",
                                         "+faststart",
                                         path};
  try {
    pid_ = spawn(argv, fds[0]);
  } catch (...) {
    close(fds[0]);
    close(fds[1]);
    throw;
  }
  close(fds[0]);
  fd_ = fds[1];
}

Mp4Encoder::~Mp4Encoder() {
  if (fd_ >= 0) close(fd_);
  if (pid_ > 0) wait_for(pid_);
}

void Mp4Encoder::write(const Image& frame) {
  if (frame.width != width_ || frame.height != height_ ||
      frame.rgb.size() != static_cast<std::size_t>(width_) * height_ * 3) {
    throw std::invalid_argument("Mp4Encoder: " + path_ + ": frame of " +
                                std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                ", expected " + std::to_string(width_) + "x" +
                                std::to_string(height_));
  }
  if (fd_ < 0) throw std::runtime_error("Mp4Encoder: " + path_ + ": already finished");
  const unsigned char* p = frame.rgb.data();
  std::size_t left = frame.rgb.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      throw std::runtime_error("Mp4Encoder: " + path_ + ": ffmpeg stopped reading frames (" +
                               std::strerror(errno) + ")");
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  ++frames_;
}

void Mp4Encoder::finish() {
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
  const int status = pid_ > 0 ? wait_for(pid_) : -1;
  pid_ = -1;
  if (status != 0) {
    throw std::runtime_error("Mp4Encoder: ffmpeg failed writing " + path_ + " (exit status " +
                             std::to_string(status) + ")");
  }
}

void make_gif(const std::string& mp4_path, const std::string& gif_path, const GifOptions& options) {
  if (options.width < 16 || !(options.fps > 0) || options.colours < 2 || options.colours > 256) {
    throw std::invalid_argument("make_gif: " + gif_path + ": width " +
                                std::to_string(options.width) + ", fps " + number(options.fps) +
                                ", colours " + std::to_string(options.colours) + " out of range");
  }
  // One palette for the clip (stats of the changing parts), then frames that store only the
  // rectangle that changed: small files for a robot on a plain floor.
  const std::string filter =
      "fps=" + number(options.fps) + ",scale=" + std::to_string(options.width) +
      ":-2:flags=lanczos,split[a][b];[a]palettegen=max_colors=" + std::to_string(options.colours) +
      ":stats_mode=diff[p];[b][p]paletteuse=dither=bayer:bayer_scale=4:"
      "diff_mode=rectangle";
  std::vector<std::string> argv = {"ffmpeg", "-nostdin", "-y", "-loglevel", "error"};
  if (options.max_seconds > 0) {
    argv.push_back("-t");
    argv.push_back(number(options.max_seconds));
  }
  argv.insert(argv.end(), {"-i", mp4_path, "-filter_complex", filter, "-loop", "0", gif_path});
  const int status = run_program(argv);
  if (status != 0) {
    throw std::runtime_error("make_gif: ffmpeg failed converting " + mp4_path + " to " + gif_path +
                             " (exit status " + std::to_string(status) + ")");
  }
}

}  // namespace ppos::render
