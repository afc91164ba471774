#include "ppos/ros/robot_markers.hpp"

#include <cmath>
#include <stdexcept>

namespace ppos::nodes {

namespace {

/// Segments around the axis and rings per hemisphere of the capsule mesh: smooth enough at the
/// robots' scale, ~500 points per capsule.
constexpr int kCapsuleSegments = 16;
constexpr int kCapsuleRings = 4;

geometry_msgs::Point point(double x, double y, double z) {
  geometry_msgs::Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

/// Triangles of a capsule along z: radius r, cylinder half-length h (MuJoCo's size[0], size[1]).
std::vector<geometry_msgs::Point> capsule_triangles(double r, double h) {
  // Rings from the bottom pole to the top pole: (z, ring radius).
  std::vector<std::pair<double, double>> rings;
  for (int i = 0; i <= kCapsuleRings; ++i) {  // bottom hemisphere, pole to equator
    const double a = -M_PI / 2 + (M_PI / 2) * i / kCapsuleRings;
    rings.emplace_back(-h + r * std::sin(a), r * std::cos(a));
  }
  for (int i = 0; i <= kCapsuleRings; ++i) {  // top hemisphere, equator to pole
    const double a = (M_PI / 2) * i / kCapsuleRings;
    rings.emplace_back(h + r * std::sin(a), r * std::cos(a));
  }
  std::vector<geometry_msgs::Point> points;
  for (std::size_t k = 0; k + 1 < rings.size(); ++k) {
    const auto [z0, r0] = rings[k];
    const auto [z1, r1] = rings[k + 1];
    for (int s = 0; s < kCapsuleSegments; ++s) {
      const double a0 = 2 * M_PI * s / kCapsuleSegments;
      const double a1 = 2 * M_PI * (s + 1) / kCapsuleSegments;
      const auto p00 = point(r0 * std::cos(a0), r0 * std::sin(a0), z0);
      const auto p01 = point(r0 * std::cos(a1), r0 * std::sin(a1), z0);
      const auto p10 = point(r1 * std::cos(a0), r1 * std::sin(a0), z1);
      const auto p11 = point(r1 * std::cos(a1), r1 * std::sin(a1), z1);
      // Counter-clockwise seen from outside; degenerate triangles at the poles are harmless.
      points.insert(points.end(), {p00, p01, p11, p00, p11, p10});
    }
  }
  return points;
}

}  // namespace

visualization_msgs::MarkerArray robot_markers(const mjModel* model,
                                              const std::vector<std::string>& body_frames,
                                              const std::string& world_frame,
                                              const std::string& ns) {
  visualization_msgs::MarkerArray out;
  for (int g = 0; g < model->ngeom; ++g) {
    const double* size = model->geom_size + 3 * g;
    const double* pos = model->geom_pos + 3 * g;
    const double* quat = model->geom_quat + 4 * g;  // MuJoCo order: w, x, y, z
    const int body = model->geom_bodyid[g];
    visualization_msgs::Marker m;
    m.header.frame_id = body == 0 ? world_frame : body_frames.at(static_cast<std::size_t>(body));
    m.ns = ns;
    m.id = g;
    m.action = visualization_msgs::Marker::ADD;
    m.frame_locked = true;
    m.pose.position = point(pos[0], pos[1], pos[2]);
    m.pose.orientation.w = quat[0];
    m.pose.orientation.x = quat[1];
    m.pose.orientation.y = quat[2];
    m.pose.orientation.z = quat[3];
    switch (model->geom_type[g]) {
      case mjGEOM_BOX:
        m.type = visualization_msgs::Marker::CUBE;
        m.scale.x = 2 * size[0];
        m.scale.y = 2 * size[1];
        m.scale.z = 2 * size[2];
        break;
      case mjGEOM_SPHERE:
        m.type = visualization_msgs::Marker::SPHERE;
        m.scale.x = m.scale.y = m.scale.z = 2 * size[0];
        break;
      case mjGEOM_ELLIPSOID:
        m.type = visualization_msgs::Marker::SPHERE;
        m.scale.x = 2 * size[0];
        m.scale.y = 2 * size[1];
        m.scale.z = 2 * size[2];
        break;
      case mjGEOM_CYLINDER:
        m.type = visualization_msgs::Marker::CYLINDER;
        m.scale.x = m.scale.y = 2 * size[0];
        m.scale.z = 2 * size[1];
        break;
      case mjGEOM_CAPSULE:
        // RViz has no capsule shape; a mesh keeps one marker per geom.
        m.type = visualization_msgs::Marker::TRIANGLE_LIST;
        m.scale.x = m.scale.y = m.scale.z = 1.0;
        m.points = capsule_triangles(size[0], size[1]);
        break;
      case mjGEOM_PLANE: {
        m.type = visualization_msgs::Marker::CUBE;
        m.scale.x = 2 * (size[0] > 0 ? size[0] : kInfinitePlaneHalfSize);
        m.scale.y = 2 * (size[1] > 0 ? size[1] : kInfinitePlaneHalfSize);
        m.scale.z = kPlaneThickness;
        // Lower the cube by half its thickness along the plane's normal (the geom's z axis),
        // so that its top face is the plane.
        mjtNum z_axis[3];
        const mjtNum local_z[3] = {0, 0, -kPlaneThickness / 2};
        mju_rotVecQuat(z_axis, local_z, quat);
        m.pose.position = point(pos[0] + z_axis[0], pos[1] + z_axis[1], pos[2] + z_axis[2]);
        break;
      }
      default: {
        const char* name = mj_id2name(model, mjOBJ_GEOM, g);
        throw std::invalid_argument("robot_markers: geom " + std::to_string(g) + " ('" +
                                    (name ? name : "") + "') has type " +
                                    std::to_string(model->geom_type[g]) +
                                    ", which has no marker (mesh and height field are not drawn)");
      }
    }
    const float* rgba = model->geom_rgba + 4 * g;
    const int mat = model->geom_matid[g];
    const bool default_grey =
        rgba[0] == 0.5f && rgba[1] == 0.5f && rgba[2] == 0.5f && rgba[3] == 1.0f;
    if (mat >= 0 && default_grey) rgba = model->mat_rgba + 4 * mat;
    m.color.r = rgba[0];
    m.color.g = rgba[1];
    m.color.b = rgba[2];
    m.color.a = rgba[3];
    out.markers.push_back(m);
  }
  return out;
}

}  // namespace ppos::nodes
