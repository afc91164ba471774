#pragma once
/// @file
/// MuJoCo body poses as tf2 transforms.

#include <geometry_msgs/TransformStamped.h>
#include <mujoco/mujoco.h>

#include <string>
#include <vector>

namespace ppos::nodes {

/// `prefix` as a frame prefix: without a leading '/' (tf2 frame ids have none) and ending in
/// '/' unless empty ("robot" -> "robot/", "/a/" -> "a/"). Given a node's namespace it is the
/// node's default tf prefix: "" in the root namespace ("/"), "a/b/" in "/a/b", so that the
/// frames of nodes in different namespaces never collide while a node in the root namespace
/// keeps the frames it always had.
std::string normalised_tf_prefix(const std::string& prefix);

/// Frame names of every body of `model` but the world: `<prefix><body name>` ("body<i>" for
/// unnamed bodies); entry 0 (the world body) is empty.
std::vector<std::string> body_frame_names(const mjModel* model, const std::string& prefix);

/// The world-frame pose of every body of `data` but the world, from xpos/xquat, as transforms
/// from `world_frame` to `frames[b]`, appended to `out`.
void append_body_transforms(const mjModel* model, const mjData* data,
                            const std::vector<std::string>& frames, const std::string& world_frame,
                            const ros::Time& stamp,
                            std::vector<geometry_msgs::TransformStamped>& out);
/// The same from poses in mjData's layout, xpos [nbody x 3] and xquat [nbody x 4] (a recorded
/// step's), for the frames.size() bodies of `frames`.
void append_body_transforms(const double* xpos, const double* xquat,
                            const std::vector<std::string>& frames, const std::string& world_frame,
                            const ros::Time& stamp,
                            std::vector<geometry_msgs::TransformStamped>& out);

}  // namespace ppos::nodes
