#pragma once
/// @file
/// MuJoCo's own renderer (mjv/mjr), offscreen and headless, with a camera that tracks the
/// robot.

#include <mujoco/mujoco.h>

#include <memory>
#include <string>
#include <vector>

#include "ppos/render/egl_context.hpp"

namespace ppos::render {

/// An RGB image, 8 bits per channel, rows from the top: pixel (x, y) at 3 * (y * width + x).
struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  ///< [height x width x 3]
};

/// Camera placement around the tracked body; the defaults suit the locomotion tasks.
struct CameraOptions {
  double distance = 0;     ///< metres; 0: 1.2 x the model's extent (stat.extent), at least 2
  double azimuth = 90;     ///< degrees; 90 looks at the robot from its side (along +y)
  double elevation = -20;  ///< degrees; negative looks down
};

/// Renders states of one model into images of a fixed size, on an EGL context of its own.
///
/// The camera looks at the centre of mass of the task's root body and its subtree (body 1, the
/// first child of the world: `torso` in the locomotion tasks) at every frame, from a fixed
/// distance and angle, so the robot stays in the middle of the picture as it runs. The floor is
/// drawn to the horizon. A
/// grid of 1 m lines is drawn on the floor around the robot, so that the motion shows under a
/// tracking camera on an otherwise uniform floor. One renderer per thread (the context is current
/// on the constructing thread).
class OffscreenRenderer {
 public:
  /// Copies `model` (its offscreen buffer is resized to width x height). Throws
  /// std::invalid_argument for a size outside 16..4096, std::runtime_error if EGL or MuJoCo's
  /// context cannot be created.
  OffscreenRenderer(const mjModel* model, int width, int height, const CameraOptions& camera = {});
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  /// Id of the body the camera follows.
  int tracked_body() const { return root_body_; }

  /// Renders `data` (its kinematics must be current: mj_forward, or Task::set_state) with `label`
  /// drawn in the top-left corner (MuJoCo's font; "" for none) into `out` (resized).
  void render(const mjData* data, const std::string& label, Image& out);

 private:
  void add_floor_grid();

  EglContext egl_;  ///< first: current before MuJoCo's context is made, released after
  mjModel* model_ = nullptr;
  int width_ = 0, height_ = 0;
  double floor_z_ = 0;  ///< height of the floor plane (the world's first plane geom), metres
  bool has_floor_ = false;
  int font_ = mjFONT_NORMAL;  ///< of the label (mjtFont)
  int root_body_ = 0;         ///< the body whose centre of mass (subtree) the camera looks at
  mjvCamera camera_;
  mjvOption option_;
  mjvScene scene_;
  mjrContext context_;
  std::vector<unsigned char> flipped_;  ///< mjr_readPixels' rows, bottom first
};

}  // namespace ppos::render
