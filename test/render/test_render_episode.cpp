// ppos_render on the episode bag of a real (short) training: the bag replays exactly, frames
// are drawn offscreen (EGL, no display), show the robot and its motion, and encode into an MP4
// with the right frame count and a GIF; bad inputs are refused with clear messages.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <unistd.h>
#include <visualization_msgs/MarkerArray.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "../ros/ros_test_support.hpp"
#include "ppos/EnvObservation.h"
#include "ppos/envs/task_registry.hpp"
#include "ppos/render/checkpoint_rollout.hpp"
#include "ppos/render/episode_video.hpp"
#include "ppos/ros/episode_bag.hpp"

namespace fs = std::filesystem;
using ppos::render::Image;
using ppos::test::spin_until;

namespace {

std::string g_episode_bag, g_checkpoint, g_out;

/// The episode bag once the trainer has closed it (an open bag has no index yet).
std::vector<ppos::render::RecordedEpisode> wait_for_episodes() {
  std::vector<ppos::render::RecordedEpisode> episodes;
  spin_until(
      [&] {
        if (!fs::exists(g_checkpoint)) return false;  // written at the end, before the bag closes
        try {
          episodes = ppos::nodes::read_episode_bag(g_episode_bag, "test");
        } catch (const std::exception&) {
          return false;
        }
        return true;
      },
      180.0);
  return episodes;
}

/// Whether pixel i has the robot's colour (the models' rgba 0.8 0.6 0.4, lit): red over green
/// over blue. The floor (0.8 0.9 0.8) is greener than red, the background grey or black.
bool robot_colour(const Image& im, std::size_t i) {
  const int r = im.rgb[3 * i], g = im.rgb[3 * i + 1], b = im.rgb[3 * i + 2];
  return r > g + 12 && g > b + 12;
}

/// Runs `command` (a shell line), returns its exit status and its output (stdout and stderr).
int run(const std::string& command, std::string* output) {
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return -1;
  std::array<char, 512> buffer;
  output->clear();
  while (std::fgets(buffer.data(), buffer.size(), p)) *output += buffer.data();
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string render_binary() {
  return fs::read_symlink("/proc/self/exe").parent_path() / "ppos_render";
}

TEST(RenderEpisode, FramesShowTheRobotMovingAndTheVideoHasEveryFrame) {
  const auto episodes = wait_for_episodes();
  ASSERT_EQ(episodes.size(), 1u) << "one recorded evaluation, one episode";
  const auto& episode = episodes[0];
  EXPECT_EQ(episode.task, "Hopper");
  ASSERT_GE(episode.steps(), 5);
  // Exact replay: the recorded states give back the recorded observations.
  {
    rosbag::Bag bag(g_episode_bag, rosbag::bagmode::Read);
    auto task = ppos::envs::make_task("Hopper");
    int t = 0;
    for (const rosbag::MessageInstance& m :
         rosbag::View(bag, rosbag::TopicQuery("/ppos_eval/observations"))) {
      const auto o = m.instantiate<ppos::EnvObservation>();
      if (!o || t >= episode.steps()) break;
      task->set_state(episode.qpos[static_cast<std::size_t>(t)].data(),
                      episode.qvel[static_cast<std::size_t>(t)].data());
      std::vector<double> obs(static_cast<std::size_t>(task->obs_dim()));
      task->observation(obs.data());
      for (std::size_t i = 0; i < obs.size(); ++i) {
        ASSERT_DOUBLE_EQ(obs[i], o->observations[i]) << "step " << t << ", observation " << i;
      }
      ++t;
    }
    EXPECT_EQ(t, episode.steps());
    // The robot's markers, once, latched on replay, in the recorded frames eval/<body>.
    rosbag::View markers(bag, rosbag::TopicQuery("/ppos_eval/robot_markers"));
    ASSERT_EQ(markers.size(), 1u);
    for (const rosbag::MessageInstance& m : markers) {
      const auto array = m.instantiate<visualization_msgs::MarkerArray>();
      ASSERT_TRUE(array);
      EXPECT_EQ(array->markers.size(), static_cast<std::size_t>(task->model()->ngeom));
      EXPECT_EQ(array->markers.at(1).header.frame_id, "eval/torso");
      EXPECT_EQ(m.getConnectionHeader()->at("latching"), "1");
      // rosbag play advertises with these (it refuses an empty md5sum).
      EXPECT_EQ(m.getMD5Sum(), ros::message_traits::md5sum<visualization_msgs::MarkerArray>());
      EXPECT_EQ(m.getDataType(), "visualization_msgs/MarkerArray");
    }
  }

  ppos::render::VideoOptions options;
  options.width = 160;
  options.height = 120;
  ppos::render::EpisodeVideo video({episode}, options);
  // Hopper steps at 125 Hz: one frame every 3 steps (41.7 fps), the episode's duration.
  ASSERT_NEAR(video.fps(), 125.0 / 3, 1e-9);
  ASSERT_EQ(video.frames(), (episode.steps() + 2) / 3);
  Image previous, frame;
  int frames_with_motion = 0;
  for (int k = 0; k < video.frames(); ++k) {
    video.render(k, frame);
    ASSERT_EQ(frame.width, 160);
    ASSERT_EQ(frame.height, 120);
    // Not blank: many distinct colours, and the robot in the picture.
    std::size_t robot = 0, distinct = 0;
    for (std::size_t i = 0; i < frame.rgb.size() / 3; ++i) {
      robot += robot_colour(frame, i);
      distinct += i > 0 && std::equal(&frame.rgb[3 * i], &frame.rgb[3 * i + 3],
                                      &frame.rgb[3 * (i - 1)]) == false;
    }
    EXPECT_GT(robot, 100u) << "frame " << k << ": the robot is not visible";
    EXPECT_GT(distinct, 200u) << "frame " << k << " is (nearly) uniform";
    if (k > 0) {
      // The robot moves: pixels of its region (in either frame) change between frames.
      std::size_t changed = 0;
      for (std::size_t i = 0; i < frame.rgb.size() / 3; ++i) {
        if (!robot_colour(frame, i) && !robot_colour(previous, i)) continue;
        changed += std::abs(frame.rgb[3 * i] - previous.rgb[3 * i]) > 8 ||
                   std::abs(frame.rgb[3 * i + 2] - previous.rgb[3 * i + 2]) > 8;
      }
      frames_with_motion += changed > 5;
    }
    previous = frame;
  }
  EXPECT_GT(frames_with_motion, (video.frames() - 1) / 2) << "of " << video.frames() << " frames";

  // Encoded: the MP4 decodes to exactly that many frames; the GIF is a GIF.
  fs::create_directories(g_out);
  const std::string stem = g_out + "/episode";
  EXPECT_EQ(video.write(stem), video.frames());
  std::string probe;
  ASSERT_EQ(run("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                "stream=nb_read_frames,codec_name,width,height -of csv=p=0 " +
                    stem + ".mp4",
                &probe),
            0)
      << probe;
  EXPECT_EQ(probe, "h264,160,120," + std::to_string(video.frames()) + "\n");
  std::ifstream gif(stem + ".gif", std::ios::binary);
  std::string magic(6, '\0');
  gif.read(magic.data(), 6);
  EXPECT_EQ(magic, "GIF89a");
}

TEST(RenderEpisode, TheCommandRendersABagAndACheckpoint) {
  ASSERT_FALSE(wait_for_episodes().empty());
  std::string output;
  const std::string bin = render_binary();
  ASSERT_EQ(
      run(bin + " " + g_episode_bag + " --out " + g_out + "/cli --width 96 --height 64 --no-gif",
          &output),
      0)
      << output;
  EXPECT_TRUE(
      fs::exists(g_out + "/cli/" + fs::path(g_episode_bag).stem().string() + "_episode0.mp4"))
      << output;
  // Headless rollout of the checkpoint: no ROS involved.
  ASSERT_EQ(run("env -u ROS_MASTER_URI " + bin + " --checkpoint " + g_checkpoint +
                    " --task Hopper --episodes 1 --out " + g_out +
                    "/rollout --width 96 --height 64 --gif-width 96",
                &output),
            0)
      << output;
  const std::string rollout =
      g_out + "/rollout/Hopper_" + fs::path(g_checkpoint).stem().string() + "_episode0";
  EXPECT_TRUE(fs::exists(rollout + ".mp4")) << output;
  EXPECT_TRUE(fs::exists(rollout + ".gif")) << output;
  // Side by side: twice the width.
  ASSERT_EQ(run(bin + " --side-by-side " + g_episode_bag + " " + g_episode_bag +
                    " --labels A,B --name sbs --out " + g_out + " --width 96 --height 64 --no-gif",
                &output),
            0)
      << output;
  ASSERT_EQ(
      run("ffprobe -v error -show_entries stream=width -of csv=p=0 " + g_out + "/sbs.mp4", &output),
      0);
  EXPECT_EQ(output, "192\n");
  // Two checkpoints side by side, played from one seed, labelled from the checkpoints.
  ASSERT_EQ(run("env -u ROS_MASTER_URI " + bin + " --side-by-side " + g_checkpoint + " " +
                    g_checkpoint + " --name policies --out " + g_out +
                    " --width 96 --height 64 --no-gif --max-seconds 0.2",
                &output),
            0)
      << output;
  EXPECT_TRUE(fs::exists(g_out + "/policies.mp4")) << output;
}

TEST(RenderEpisode, LabelsAreTwoLinesLargeEnoughToReadAtTheDefaultSize) {
  // A 640 x 360 panel: the label (method, seed and training; time and return so far) is drawn
  // in MuJoCo's big font, light text on the overlay's dark box in the top-left corner. Its
  // text rows must span two lines of at least 18 pixels each.
  ASSERT_FALSE(wait_for_episodes().empty());  // the checkpoint is written
  ppos::render::RecordedEpisode episode =
      ppos::render::roll_out_checkpoint(g_checkpoint, "Hopper", 1, 1000)[0];
  EXPECT_EQ(episode.label, "PPOS");
  EXPECT_NE(episode.detail.find("seed "), std::string::npos) << episode.detail;
  EXPECT_NE(episode.detail.find("training steps"), std::string::npos) << episode.detail;
  ASSERT_EQ(episode.rewards.size(), static_cast<std::size_t>(episode.steps()));
  ppos::render::VideoOptions options;  // the defaults
  ASSERT_EQ(options.width, 640);
  ASSERT_EQ(options.height, 360);
  ppos::render::EpisodeVideo video({episode}, options);
  Image frame;
  video.render(video.frames() / 2, frame);
  int text_rows = 0;
  for (int y = 0; y < frame.height / 3; ++y) {
    int light = 0;
    for (int x = 0; x < frame.width / 2; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * frame.width + x) * 3;
      light += frame.rgb[i] > 200 && frame.rgb[i + 1] > 200 && frame.rgb[i + 2] > 200;
    }
    text_rows += light >= 3;
  }
  EXPECT_GE(text_rows, 2 * 18) << "rows of label text in the top third";
}

TEST(RenderEpisode, BadInputGetsAClearError) {
  ASSERT_FALSE(wait_for_episodes().empty());
  const std::string bin = render_binary();
  std::string output;
  // A bag without episodes.
  const std::string empty_bag = g_out + "/no_episodes.bag";
  fs::create_directories(g_out);
  {
    rosbag::Bag bag(empty_bag, rosbag::bagmode::Write);
    ppos::EnvObservation o;
    bag.write("/observations", ros::Time(1.0), o);
  }
  EXPECT_EQ(run(bin + " " + empty_bag + " --out " + g_out, &output), 1);
  EXPECT_NE(output.find("holds no recorded test episode"), std::string::npos) << output;
  EXPECT_NE(output.find(empty_bag), std::string::npos) << output;
  // Not a bag at all.
  EXPECT_EQ(run(bin + " " + g_checkpoint + " --out " + g_out, &output), 1);
  EXPECT_NE(output.find("episode bag '" + g_checkpoint + "'"), std::string::npos) << output;
  // An episode that is not there.
  EXPECT_EQ(run(bin + " " + g_episode_bag + " --episode 5 --out " + g_out, &output), 1);
  EXPECT_NE(output.find("has 1 recorded episodes"), std::string::npos) << output;
  // An unknown task.
  EXPECT_EQ(run(bin + " --checkpoint " + g_checkpoint + " --task Cheetah --out " + g_out, &output),
            1);
  EXPECT_NE(output.find("Cheetah"), std::string::npos) << output;
  EXPECT_NE(output.find("HalfCheetah"), std::string::npos) << "lists the known tasks: " << output;
  // A checkpoint of another task.
  EXPECT_EQ(
      run(bin + " --checkpoint " + g_checkpoint + " --task HalfCheetah --out " + g_out, &output),
      1);
  EXPECT_NE(output.find("was trained on Hopper, not HalfCheetah"), std::string::npos) << output;
  // A missing checkpoint, and a missing argument.
  EXPECT_EQ(run(bin + " --checkpoint /nonexistent.ckpt --task Hopper --out " + g_out, &output), 1);
  EXPECT_NE(output.find("/nonexistent.ckpt"), std::string::npos) << output;
  EXPECT_EQ(run(bin + " " + g_episode_bag, &output), 1);
  EXPECT_NE(output.find("--out DIR is required"), std::string::npos) << output;
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_render_episode");
  ros::NodeHandle keep_alive, pnh("~");
  pnh.getParam("episode_bag", g_episode_bag);
  pnh.getParam("checkpoint", g_checkpoint);
  pnh.getParam("out", g_out);
  return RUN_ALL_TESTS();
}
