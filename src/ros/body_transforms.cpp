#include "ppos/ros/body_transforms.hpp"

namespace ppos::nodes {

std::string normalised_tf_prefix(const std::string& prefix) {
  const std::size_t first = prefix.find_first_not_of('/');
  if (first == std::string::npos) return "";
  std::string out = prefix.substr(first);
  if (out.back() != '/') out += '/';
  return out;
}

std::vector<std::string> body_frame_names(const mjModel* model, const std::string& prefix) {
  std::vector<std::string> frames(static_cast<std::size_t>(model->nbody));
  for (int b = 1; b < model->nbody; ++b) {
    const char* name = mj_id2name(model, mjOBJ_BODY, b);
    frames[static_cast<std::size_t>(b)] =
        prefix + (name && *name ? name : "body" + std::to_string(b));
  }
  return frames;
}

// `frames` has an entry per body of the model (body_frame_names()).
void append_body_transforms(const mjModel* /*model*/, const mjData* data,
                            const std::vector<std::string>& frames, const std::string& world_frame,
                            const ros::Time& stamp,
                            std::vector<geometry_msgs::TransformStamped>& out) {
  append_body_transforms(data->xpos, data->xquat, frames, world_frame, stamp, out);
}

void append_body_transforms(const double* xpos, const double* xquat,
                            const std::vector<std::string>& frames, const std::string& world_frame,
                            const ros::Time& stamp,
                            std::vector<geometry_msgs::TransformStamped>& out) {
  const int nbody = static_cast<int>(frames.size());
  for (int b = 1; b < nbody; ++b) {
    geometry_msgs::TransformStamped t;
    t.header.stamp = stamp;
    t.header.frame_id = world_frame;
    t.child_frame_id = frames[static_cast<std::size_t>(b)];
    t.transform.translation.x = xpos[3 * b];
    t.transform.translation.y = xpos[3 * b + 1];
    t.transform.translation.z = xpos[3 * b + 2];
    // MuJoCo stores quaternions as (w, x, y, z).
    t.transform.rotation.w = xquat[4 * b];
    t.transform.rotation.x = xquat[4 * b + 1];
    t.transform.rotation.y = xquat[4 * b + 2];
    t.transform.rotation.z = xquat[4 * b + 3];
    out.push_back(t);
  }
}

}  // namespace ppos::nodes
