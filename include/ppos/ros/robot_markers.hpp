#pragma once
/// @file
/// A MuJoCo model's geometry as RViz markers, attached to the body frames that tf carries.

#include <mujoco/mujoco.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

namespace ppos::nodes {

/// One marker per geom of `model`, in namespace `ns` with the geom id as marker id:
/// - boxes as CUBE (scale = 2 x half-sizes), spheres and ellipsoids as SPHERE (scale = 2 x
///   radii), cylinders as CYLINDER (2r, 2r, 2 x half-length), capsules as a TRIANGLE_LIST of a
///   capsule mesh in the geom frame (scale 1; its extent is 2r, 2r, 2 (r + half-length)), planes
///   as a flat CUBE of 2 x the plane's half-sizes (kInfinitePlaneHalfSize where MuJoCo's size is 0)
///   and kPlaneThickness, whose top face lies in the plane;
/// - the pose is the geom's local pose in its body (geom_pos, geom_quat), the frame
///   `body_frames[body]` (body_frame_names()) or `world_frame` for the world body's geoms, and
///   `frame_locked` is set so that RViz follows the bodies' tf;
/// - the colour is geom_rgba (the material's rgba when the geom has a material and keeps the
///   default grey, as MuJoCo's renderer does).
/// Throws std::invalid_argument for geom types it cannot draw (mesh, height field), naming the
/// geom.
visualization_msgs::MarkerArray robot_markers(const mjModel* model,
                                              const std::vector<std::string>& body_frames,
                                              const std::string& world_frame,
                                              const std::string& ns);

/// Thickness of the flat cube drawn for a plane geom (metres).
constexpr double kPlaneThickness = 0.01;

/// Half-size used for an infinite plane (MuJoCo size 0) in x or y (metres).
constexpr double kInfinitePlaneHalfSize = 20.0;

}  // namespace ppos::nodes
