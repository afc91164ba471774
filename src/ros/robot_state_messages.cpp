// A simulated robot's joint state and floating base as a real robot's drivers publish them.

#include "ppos/ros/robot_state_messages.hpp"

namespace ppos::nodes {

RobotStateMessages::RobotStateMessages(const mjModel* model, const std::string& world_frame,
                                       const std::string& base_frame_prefix)
    : world_frame_(world_frame) {
  for (int j = 0; j < model->njnt; ++j) {
    const char* name = mj_id2name(model, mjOBJ_JOINT, j);
    const std::string text = name != nullptr ? name : "joint" + std::to_string(j);
    const int type = model->jnt_type[j];
    if (type == mjJNT_HINGE || type == mjJNT_SLIDE) {
      qpos_.push_back(model->jnt_qposadr[j]);
      dofs_.push_back(model->jnt_dofadr[j]);
      names_.push_back(text);
    } else if (type == mjJNT_FREE && base_joint_ < 0) {
      base_joint_ = j;
      base_qpos_ = model->jnt_qposadr[j];
      base_dof_ = model->jnt_dofadr[j];
      const char* body = mj_id2name(model, mjOBJ_BODY, model->jnt_bodyid[j]);
      base_frame_ = base_frame_prefix +
                    (body != nullptr ? body : "body" + std::to_string(model->jnt_bodyid[j]));
    } else {
      skipped_.push_back(text);
    }
  }
}

void RobotStateMessages::fill_joint_state(const mjData* d, const ros::Time& stamp,
                                          sensor_msgs::JointState& out) const {
  out.header.stamp = stamp;
  out.name = names_;
  const std::size_t n = names_.size();
  out.position.resize(n);
  out.velocity.resize(n);
  out.effort.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.position[i] = d->qpos[qpos_[i]];
    out.velocity[i] = d->qvel[dofs_[i]];
    out.effort[i] = d->qfrc_actuator[dofs_[i]];
  }
}

void RobotStateMessages::fill_odometry(const mjData* d, const ros::Time& stamp,
                                       nav_msgs::Odometry& out) const {
  if (base_joint_ < 0) return;
  const double* q = d->qpos + base_qpos_;
  const double* v = d->qvel + base_dof_;
  out.header.stamp = stamp;
  out.header.frame_id = world_frame_;
  out.child_frame_id = base_frame_;
  out.pose.pose.position.x = q[0];
  out.pose.pose.position.y = q[1];
  out.pose.pose.position.z = q[2];
  out.pose.pose.orientation.w = q[3];
  out.pose.pose.orientation.x = q[4];
  out.pose.pose.orientation.y = q[5];
  out.pose.pose.orientation.z = q[6];
  double inverse[4], linear[3];
  mju_negQuat(inverse, q + 3);
  mju_rotVecQuat(linear, v, inverse);  // world frame -> base frame
  out.twist.twist.linear.x = linear[0];
  out.twist.twist.linear.y = linear[1];
  out.twist.twist.linear.z = linear[2];
  out.twist.twist.angular.x = v[3];
  out.twist.twist.angular.y = v[4];
  out.twist.twist.angular.z = v[5];
}

}  // namespace ppos::nodes
