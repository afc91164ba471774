// ppos_sim's ~robot_markers for every task: one marker per geom with the model's sizes, local
// poses and colours, in frames that the simulator's tf resolves.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <tf2/buffer_core.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "ppos/envs/task_registry.hpp"
#include "ppos/ros/body_transforms.hpp"
#include "ppos/ros/robot_markers.hpp"
#include "ros_test_support.hpp"

using ppos::test::spin_until;
using visualization_msgs::Marker;

namespace {

/// What one task's simulator published: its markers and its tf.
struct Received {
  visualization_msgs::MarkerArray markers;
  bool have_markers = false;
  tf2::BufferCore tf{ros::Duration(30.0)};
};

void expect_marker_matches_geom(const mjModel* m, int g, const Marker& marker,
                                const std::string& env_prefix) {
  SCOPED_TRACE("geom " + std::to_string(g) + " (" + (mj_id2name(m, mjOBJ_GEOM, g) ?: "") + ")");
  const double* size = m->geom_size + 3 * g;
  const int body = m->geom_bodyid[g];
  // The simulator's tf frames: <tf prefix>env<k>/<body name>, "body<i>" for unnamed bodies
  // (Ant's legs).
  const std::string frame = ppos::nodes::body_frame_names(m, env_prefix + "/")[body];
  EXPECT_EQ(marker.header.frame_id, body == 0 ? std::string("world") : frame);
  EXPECT_TRUE(marker.frame_locked);
  // Colour: the model's rgba (these models use no materials).
  EXPECT_FLOAT_EQ(marker.color.r, m->geom_rgba[4 * g]);
  EXPECT_FLOAT_EQ(marker.color.g, m->geom_rgba[4 * g + 1]);
  EXPECT_FLOAT_EQ(marker.color.b, m->geom_rgba[4 * g + 2]);
  EXPECT_FLOAT_EQ(marker.color.a, m->geom_rgba[4 * g + 3]);
  // Orientation: the geom's local frame (w, x, y, z in MuJoCo).
  EXPECT_DOUBLE_EQ(marker.pose.orientation.w, m->geom_quat[4 * g]);
  EXPECT_DOUBLE_EQ(marker.pose.orientation.x, m->geom_quat[4 * g + 1]);
  EXPECT_DOUBLE_EQ(marker.pose.orientation.y, m->geom_quat[4 * g + 2]);
  EXPECT_DOUBLE_EQ(marker.pose.orientation.z, m->geom_quat[4 * g + 3]);
  const bool plane = m->geom_type[g] == mjGEOM_PLANE;
  if (!plane) {
    EXPECT_DOUBLE_EQ(marker.pose.position.x, m->geom_pos[3 * g]);
    EXPECT_DOUBLE_EQ(marker.pose.position.y, m->geom_pos[3 * g + 1]);
    EXPECT_DOUBLE_EQ(marker.pose.position.z, m->geom_pos[3 * g + 2]);
  }
  switch (m->geom_type[g]) {
    case mjGEOM_BOX:
      EXPECT_EQ(marker.type, Marker::CUBE);
      EXPECT_DOUBLE_EQ(marker.scale.x, 2 * size[0]);
      EXPECT_DOUBLE_EQ(marker.scale.y, 2 * size[1]);
      EXPECT_DOUBLE_EQ(marker.scale.z, 2 * size[2]);
      break;
    case mjGEOM_SPHERE:
      EXPECT_EQ(marker.type, Marker::SPHERE);
      EXPECT_DOUBLE_EQ(marker.scale.x, 2 * size[0]);
      EXPECT_DOUBLE_EQ(marker.scale.y, 2 * size[0]);
      EXPECT_DOUBLE_EQ(marker.scale.z, 2 * size[0]);
      break;
    case mjGEOM_ELLIPSOID:
      EXPECT_EQ(marker.type, Marker::SPHERE);
      EXPECT_DOUBLE_EQ(marker.scale.x, 2 * size[0]);
      EXPECT_DOUBLE_EQ(marker.scale.y, 2 * size[1]);
      EXPECT_DOUBLE_EQ(marker.scale.z, 2 * size[2]);
      break;
    case mjGEOM_CYLINDER:
      EXPECT_EQ(marker.type, Marker::CYLINDER);
      EXPECT_DOUBLE_EQ(marker.scale.x, 2 * size[0]);
      EXPECT_DOUBLE_EQ(marker.scale.z, 2 * size[1]);
      break;
    case mjGEOM_CAPSULE: {
      // A mesh in the geom frame: its extent is the capsule's (radius, radius, half-length +
      // radius), every point on the surface.
      ASSERT_EQ(marker.type, Marker::TRIANGLE_LIST);
      ASSERT_EQ(marker.points.size() % 3, 0u);
      ASSERT_GT(marker.points.size(), 0u);
      double max_x = 0, max_y = 0, max_z = 0;
      for (const auto& p : marker.points) {
        max_x = std::max(max_x, std::abs(p.x));
        max_y = std::max(max_y, std::abs(p.y));
        max_z = std::max(max_z, std::abs(p.z));
        const double dz = std::max(0.0, std::abs(p.z) - size[1]);  // distance past the cylinder
        EXPECT_NEAR(std::hypot(std::hypot(p.x, p.y), dz), size[0], 1e-9);
      }
      EXPECT_NEAR(max_x, size[0], 1e-9);
      EXPECT_NEAR(max_y, size[0], 1e-9);
      EXPECT_NEAR(max_z, size[1] + size[0], 1e-9);
      EXPECT_DOUBLE_EQ(marker.scale.x, 1.0);
      break;
    }
    case mjGEOM_PLANE:
      EXPECT_EQ(marker.type, Marker::CUBE);
      EXPECT_DOUBLE_EQ(marker.scale.x, 2 * (size[0] > 0 ? size[0] : 20.0));
      EXPECT_DOUBLE_EQ(marker.scale.y, 2 * (size[1] > 0 ? size[1] : 20.0));
      EXPECT_DOUBLE_EQ(marker.scale.z, ppos::nodes::kPlaneThickness);
      // Top face in the plane (these floors are horizontal).
      EXPECT_NEAR(marker.pose.position.z + marker.scale.z / 2, m->geom_pos[3 * g + 2], 1e-12);
      break;
    default:
      ADD_FAILURE() << "geom type " << m->geom_type[g] << " in a shipped model";
  }
}

class RobotMarkersTest : public ::testing::TestWithParam<std::string> {};

TEST_P(RobotMarkersTest, OneMarkerPerGeomInFramesTfResolves) {
  const std::string task = GetParam();
  ros::NodeHandle nh;
  Received r;
  auto on_markers = [&](const visualization_msgs::MarkerArray::ConstPtr& msg) {
    r.markers = *msg;
    r.have_markers = true;
  };
  auto on_tf = [&](const tf2_msgs::TFMessage::ConstPtr& msg) {
    for (const auto& t : msg->transforms) r.tf.setTransform(t, "ppos_sim");
  };
  ros::Subscriber markers = nh.subscribe<visualization_msgs::MarkerArray>(
      "/" + task + "/ppos_sim/robot_markers", 1, on_markers);
  ros::Subscriber tf = nh.subscribe<tf2_msgs::TFMessage>("/" + task + "/tf", 100, on_tf);
  ASSERT_TRUE(spin_until([&] { return r.have_markers; }, 60.0)) << "no latched markers";

  const auto model_task = ppos::envs::make_task(task);
  const mjModel* m = model_task->model();
  // Two visual environments, each with one marker per geom, ids = geom ids.
  ASSERT_EQ(r.markers.markers.size(), 2u * static_cast<std::size_t>(m->ngeom));
  for (int e = 0; e < 2; ++e) {
    const std::string prefix = "env" + std::to_string(e);
    for (int g = 0; g < m->ngeom; ++g) {
      const Marker& marker = r.markers.markers[static_cast<std::size_t>(e * m->ngeom + g)];
      EXPECT_EQ(marker.ns, prefix);
      EXPECT_EQ(marker.id, g);
      // In the simulator's namespace /<task>, its tf prefix: frames <task>/env<k>/<body>.
      expect_marker_matches_geom(m, g, marker, task + "/" + prefix);
    }
  }
  // Every marker's frame reaches the world frame through the simulator's tf.
  for (const Marker& marker : r.markers.markers) {
    if (marker.header.frame_id == "world") continue;
    EXPECT_TRUE(spin_until(
        [&] { return r.tf.canTransform("world", marker.header.frame_id, ros::Time(0)); }, 20.0))
        << marker.header.frame_id << " is not on tf";
  }
}

INSTANTIATE_TEST_SUITE_P(EveryTask, RobotMarkersTest, ::testing::ValuesIn(ppos::envs::task_names()),
                         [](const auto& info) { return info.param; });

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_robot_markers");
  ros::NodeHandle keep_alive;
  return RUN_ALL_TESTS();
}
