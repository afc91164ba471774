#include "ppos/render/offscreen_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace ppos::render {

namespace {

/// Room in the scene for the model's geoms and the floor grid.
constexpr int kMaxSceneGeoms = 2000;
/// Floor grid: line spacing, half-extent around the robot, line half-width (metres).
constexpr double kGridSpacing = 1.0;
constexpr int kGridHalfLines = 8;
constexpr double kGridHalfWidth = 0.012;

/// A distance that frames the robot: 3 x the radius of its geoms around the root body in the
/// model's reference pose (the world's geoms, e.g. the floor, excluded), at least 0.6 m.
double default_distance(const mjModel* model) {
  mjData* data = mj_makeData(model);
  mj_forward(model, data);
  double radius = 0;
  const int root = model->nbody > 1 ? 1 : 0;
  for (int g = 0; g < model->ngeom; ++g) {
    if (model->geom_bodyid[g] == 0) continue;
    double d = 0;
    for (int i = 0; i < 3; ++i) {
      const double x = data->geom_xpos[3 * g + i] - data->xpos[3 * root + i];
      d += x * x;
    }
    radius = std::max(radius, std::sqrt(d) + model->geom_rbound[g]);
  }
  mj_deleteData(data);
  return std::max(0.6, 3.0 * radius);
}

}  // namespace

OffscreenRenderer::OffscreenRenderer(const mjModel* model, int width, int height,
                                     const CameraOptions& camera)
    : width_(width), height_(height) {
  if (width < 16 || width > 4096 || height < 16 || height > 4096) {
    throw std::invalid_argument("OffscreenRenderer: image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is outside 16..4096");
  }
  model_ = mj_copyModel(nullptr, model);
  if (!model_) throw std::runtime_error("OffscreenRenderer: mj_copyModel failed");
  model_->vis.global.offwidth = width;
  model_->vis.global.offheight = height;
  // The models light the robots from straight above; a brighter headlight shows their sides.
  for (int i = 0; i < 3; ++i) {
    model_->vis.headlight.ambient[i] = 0.3f;
    model_->vis.headlight.diffuse[i] = 0.5f;
  }
  for (int g = 0; g < model_->ngeom; ++g) {
    if (model_->geom_bodyid[g] == 0 && model_->geom_type[g] == mjGEOM_PLANE) {
      if (!has_floor_) floor_z_ = model_->geom_pos[3 * g + 2];
      has_floor_ = true;
      // Drawn to the horizon (size 0: an infinite plane for MuJoCo's renderer): a runner goes
      // past the floor's 40 m within an episode. Only this copy, used for drawing, changes.
      model_->geom_size[3 * g] = model_->geom_size[3 * g + 1] = 0;
    }
  }

  mjv_defaultCamera(&camera_);
  // A free camera whose point of interest is set to the root body's centre of mass at every
  // frame: MuJoCo's own tracking camera low-pass filters the motion, and a running cheetah
  // leaves the picture.
  camera_.type = mjCAMERA_FREE;
  root_body_ = model_->nbody > 1 ? 1 : 0;
  camera_.distance = camera.distance > 0 ? camera.distance : default_distance(model_);
  camera_.azimuth = camera.azimuth;
  camera_.elevation = camera.elevation;
  mjv_defaultOption(&option_);
  mjv_defaultScene(&scene_);
  mjv_makeScene(model_, &scene_, kMaxSceneGeoms);
  mjr_defaultContext(&context_);
  // Labels of about 7% of the picture's height at every size (MuJoCo's big font is ~30 px at
  // scale 100, the normal one ~15): two lines stay legible in the video and the GIF alike.
  font_ = height >= 240 ? mjFONT_BIG : mjFONT_NORMAL;
  const int scale =
      height >= 700 ? mjFONTSCALE_200 : (height >= 500 ? mjFONTSCALE_150 : mjFONTSCALE_100);
  mjr_makeContext(model_, &context_, scale);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  if (context_.currentBuffer != mjFB_OFFSCREEN) {
    throw std::runtime_error("OffscreenRenderer: MuJoCo's offscreen framebuffer is not available");
  }
  flipped_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3);
}

OffscreenRenderer::~OffscreenRenderer() {
  try {
    egl_.make_current();  // MuJoCo frees its GL objects in the current context
  } catch (const std::exception&) {
    // Nothing to free them in; the context goes with egl_ anyway.
  }
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
  mj_deleteModel(model_);
}

void OffscreenRenderer::add_floor_grid() {
  if (!has_floor_) return;
  // Lines at whole metres around the camera's point of interest, just above the floor.
  const double cx = std::round(camera_.lookat[0] / kGridSpacing) * kGridSpacing;
  const double cy = std::round(camera_.lookat[1] / kGridSpacing) * kGridSpacing;
  const double half_span = kGridHalfLines * kGridSpacing;
  const float colour[4] = {0.45f, 0.5f, 0.45f, 1.0f};
  for (int axis = 0; axis < 2; ++axis) {
    for (int i = -kGridHalfLines; i <= kGridHalfLines; ++i) {
      if (scene_.ngeom >= scene_.maxgeom) return;
      mjtNum size[3], pos[3];
      if (axis == 0) {  // lines of constant x
        size[0] = kGridHalfWidth;
        size[1] = half_span;
        pos[0] = cx + i * kGridSpacing;
        pos[1] = cy;
      } else {
        size[0] = half_span;
        size[1] = kGridHalfWidth;
        pos[0] = cx;
        pos[1] = cy + i * kGridSpacing;
      }
      size[2] = 0.001;
      pos[2] = floor_z_ + 0.002;
      mjvGeom* g = scene_.geoms + scene_.ngeom++;
      mjv_initGeom(g, mjGEOM_BOX, size, pos, nullptr, colour);
      g->category = mjCAT_DECOR;
    }
  }
}

void OffscreenRenderer::render(const mjData* data, const std::string& label, Image& out) {
  // mjv_updateScene only reads the data (the pointer is not const in MuJoCo's API).
  mjData* d = const_cast<mjData*>(data);
  egl_.make_current();  // another renderer's context may be current on this thread
  for (int i = 0; i < 3; ++i) camera_.lookat[i] = data->subtree_com[3 * root_body_ + i];
  mjv_updateScene(model_, d, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  add_floor_grid();
  const mjrRect viewport = {0, 0, width_, height_};
  mjr_render(viewport, &scene_, &context_);
  if (!label.empty()) {
    mjr_overlay(font_, mjGRID_TOPLEFT, viewport, label.c_str(), nullptr, &context_);
  }
  mjr_readPixels(flipped_.data(), nullptr, viewport, &context_);
  out.width = width_;
  out.height = height_;
  out.rgb.resize(flipped_.size());
  const std::size_t row = static_cast<std::size_t>(width_) * 3;
  for (int y = 0; y < height_; ++y) {
    std::memcpy(out.rgb.data() + static_cast<std::size_t>(y) * row,
                flipped_.data() + static_cast<std::size_t>(height_ - 1 - y) * row, row);
  }
}

}  // namespace ppos::render
