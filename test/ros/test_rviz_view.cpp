// A real RViz under Xvfb, on the shipped configuration, with ppos_sim running: the screenshot
// shows the robot's colour where the robot is (the centre of the view, where the camera that
// follows env0/torso puts it), and not elsewhere. The view is found in the screenshot by its
// background colour, so that the docks RViz shows around it do not matter.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ros_test_support.hpp"

extern char** environ;
namespace fs = std::filesystem;

namespace {

/// A child process, ended (SIGTERM, then waited for) when this goes out of scope.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::vector<std::string>& extra_env) {
    std::vector<std::string> env_strings(extra_env);
    for (char** e = environ; *e; ++e) env_strings.emplace_back(*e);
    std::vector<char*> args, env;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    for (const auto& e : env_strings) env.push_back(const_cast<char*>(e.c_str()));
    env.push_back(nullptr);
    if (posix_spawnp(&pid_, args[0], nullptr, nullptr, args.data(), env.data()) != 0) pid_ = -1;
  }
  ~Child() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  bool started() const { return pid_ > 0; }
  bool running() const { return pid_ > 0 && waitpid(pid_, nullptr, WNOHANG) == 0; }

 private:
  pid_t pid_ = -1;
};

struct Screenshot {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
};

/// Reads a binary PPM (P6, maxval 255) as ImageMagick's `import` writes it.
bool read_ppm(const std::string& path, Screenshot& out) {
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  int maxval = 0;
  if (!(in >> magic >> out.width >> out.height >> maxval) || magic != "P6" || maxval != 255) {
    return false;
  }
  in.get();  // the single whitespace before the pixels
  out.rgb.resize(static_cast<std::size_t>(out.width) * out.height * 3);
  return static_cast<bool>(in.read(reinterpret_cast<char*>(out.rgb.data()),
                                   static_cast<std::streamsize>(out.rgb.size())));
}

/// The robots' rgba is 0.8 0.6 0.4: red over green over blue however it is lit. The floor (0.8
/// 0.9 0.8) is greener than red, RViz's background and grid are grey.
bool robot_colour(const Screenshot& s, std::size_t i) {
  const int r = s.rgb[3 * i], g = s.rgb[3 * i + 1], b = s.rgb[3 * i + 2];
  return r > g + 12 && g > b + 12;
}

TEST(RvizView, TheScreenshotShowsTheRobotWhereItIs) {
  ros::NodeHandle pnh("~");
  std::string config;
  ASSERT_TRUE(pnh.getParam("rviz_config", config));
  ASSERT_TRUE(fs::exists(config)) << config;
  int display = 70;
  while (display < 200 && (fs::exists("/tmp/.X" + std::to_string(display) + "-lock") ||
                           fs::exists("/tmp/.X11-unix/X" + std::to_string(display)))) {
    ++display;
  }
  const std::string name = ":" + std::to_string(display);
  Child xvfb({"Xvfb", name, "-screen", "0", "800x600x24", "-nolisten", "tcp"}, {});
  ASSERT_TRUE(xvfb.started()) << "Xvfb (Debian package xvfb) did not start";
  ASSERT_TRUE(ppos::test::spin_until(
      [&] { return fs::exists("/tmp/.X11-unix/X" + std::to_string(display)); }, 20.0))
      << "Xvfb " << name << " did not come up";
  Child rviz({"rviz", "-d", config}, {"DISPLAY=" + name});
  ASSERT_TRUE(rviz.started()) << "rviz (Debian package rviz) did not start";

  const std::string shot = "/tmp/ppos_rviz_view_" + std::to_string(getpid()) + ".ppm";
  Screenshot s;
  std::size_t centre = 0, outside = 0;
  double cx = 0, cy = 0;
  std::array<int, 4> view{};  ///< x0, y0, x1, y1 of the 3D view in the screenshot
  // RViz on a software renderer takes some seconds to come up and receive the markers and tf.
  const bool seen = ppos::test::spin_until(
      [&] {
        ros::WallDuration(1.0).sleep();
        if (!rviz.running()) return true;  // reported below
        const std::string command =
            "import -display " + name + " -window root -depth 8 " + shot + " 2>/dev/null";
        if (std::system(command.c_str()) != 0 || !read_ppm(shot, s)) return false;
        auto pixel = [&](int x, int y) {
          const unsigned char* p = &s.rgb[(static_cast<std::size_t>(y) * s.width + x) * 3];
          return std::array<unsigned char, 3>{p[0], p[1], p[2]};
        };
        const std::array<unsigned char, 3> background{48, 48, 48};  // rviz/ppos.rviz
        // The 3D view: its sky is the longest run of RViz's background colour in a row (icons
        // hold that grey too, in short runs); it extends up while the background lasts and down
        // (over the floor) until the window's own grey, that of the strip right of the view.
        int x0 = 0, x1 = -1, row = 0;
        for (int y = 0; y < s.height; ++y) {
          for (int x = 0, start = 0; x < s.width; ++x) {
            if (pixel(x, y) != background) {
              start = x + 1;
            } else if (x - start > x1 - x0) {
              x0 = start;
              x1 = x;
              row = y;
            }
          }
        }
        if (x1 - x0 < 100 || x1 + 4 >= s.width) return false;  // no 3D view yet
        int y0 = row;
        while (y0 > 0 && pixel((x0 + x1) / 2, y0 - 1) == background) --y0;
        const auto window_grey = pixel(x1 + 4, row);
        int y1 = row;
        while (y1 + 1 < s.height && pixel(x0 + 3, y1 + 1) != window_grey) ++y1;
        if (y1 - y0 < 100) return false;
        view = {x0, y0, x1, y1};
        centre = outside = 0;
        cx = cy = 0;
        const int w = x1 - x0, h = y1 - y0;
        for (int y = 0; y < s.height; ++y) {
          for (int x = 0; x < s.width; ++x) {
            if (!robot_colour(s, static_cast<std::size_t>(y) * s.width + x)) continue;
            // The view but a margin of 15% on each side.
            const bool in_centre =
                x > x0 + 0.15 * w && x < x1 - 0.15 * w && y > y0 + 0.15 * h && y < y1 - 0.15 * h;
            (in_centre ? centre : outside) += 1;
            cx += x;
            cy += y;
          }
        }
        return centre > 1500;  // the whole robot: about 3000 px at 800 x 600
      },
      90.0);
  ASSERT_TRUE(rviz.running()) << "rviz exited";
  ASSERT_TRUE(seen) << centre << " robot-coloured pixels in the centre of the screenshot " << shot;
  const double n = static_cast<double>(centre + outside);
  cx /= n;
  cy /= n;
  // The camera follows env0/torso: the robot is around the centre of the 3D view, and its
  // colour is (nearly) nowhere else.
  const double w = view[2] - view[0], h = view[3] - view[1];
  EXPECT_NEAR(cx, view[0] + w / 2, w / 6)
      << "robot's centre of colour, in a view of " << w << " px";
  EXPECT_NEAR(cy, view[1] + h / 2, h / 4)
      << "robot's centre of colour, in a view of " << h << " px";
  EXPECT_LT(outside, centre / 20) << "robot colour in the margins of the view";
  if (!HasFailure()) fs::remove(shot);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_rviz_view");
  ros::NodeHandle keep_alive;
  return RUN_ALL_TESTS();
}
