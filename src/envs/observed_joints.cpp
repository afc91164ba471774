// The joints a task's observation depends on, from a task file's plan (or all of them).

#include "ppos/envs/observed_joints.hpp"

#include "ppos/envs/described_task.hpp"

namespace ppos::envs {

namespace {

/// Marks the joints of a model as the observation's reads reach them.
class JointReads {
 public:
  explicit JointReads(const mjModel* m)
      : m_(m), position_(static_cast<std::size_t>(m->njnt)), velocity_(position_.size()) {}

  void all() {
    position_.assign(position_.size(), true);
    velocity_.assign(velocity_.size(), true);
  }
  /// qpos entries [first, first + count).
  void qpos(int first, int count) {
    for (int j = 0; j < m_->njnt; ++j) {
      const int begin = m_->jnt_qposadr[j];
      const int end = j + 1 < m_->njnt ? m_->jnt_qposadr[j + 1] : m_->nq;
      if (begin < first + count && first < end) position_[j] = true;
    }
  }
  /// qvel entries [first, first + count).
  void qvel(int first, int count) {
    for (int v = first; v < first + count; ++v) velocity_[m_->dof_jntid[v]] = true;
  }
  /// The joints between `body` and the world: its pose depends on their positions (and its
  /// velocity on their velocities).
  void chain(int body, bool velocity) {
    for (int b = body; b > 0; b = m_->body_parentid[b]) {
      for (int k = 0; k < m_->body_jntnum[b]; ++k) {
        const int j = m_->body_jntadr[b] + k;
        position_[j] = true;
        if (velocity) velocity_[j] = true;
      }
    }
  }
  /// A point of the plan: a body's xpos or a site's position, from entry `index` on.
  void point(const TaskPlan::Point& p) {
    chain(p.field == TaskPlan::Field::kSiteXpos ? m_->site_bodyid[p.index / 3] : p.index / 3,
          false);
  }

  std::vector<ObservedJoint> joints() const {
    std::vector<ObservedJoint> out;
    for (int j = 0; j < m_->njnt; ++j) {
      if (!position_[j] && !velocity_[j]) continue;
      ObservedJoint o;
      o.id = j;
      const char* name = mj_id2name(m_, mjOBJ_JOINT, j);
      o.name = name != nullptr ? name : "";
      o.type = m_->jnt_type[j];
      o.position = position_[j];
      o.velocity = velocity_[j];
      out.push_back(o);
    }
    return out;
  }

 private:
  const mjModel* m_;
  std::vector<bool> position_, velocity_;
};

}  // namespace

std::vector<ObservedJoint> observed_joints(const Task& task) {
  const mjModel* m = task.model();
  JointReads reads(m);
  const auto* described = dynamic_cast<const DescribedTask*>(&task);
  if (described == nullptr) {
    reads.all();  // a C++ task's observation is code: assume it reads everything
    return reads.joints();
  }
  using Kind = TaskPlan::ObservationOp::Kind;
  using Field = TaskPlan::Field;
  for (const TaskPlan::ObservationOp& op : described->plan().observation) {
    switch (op.kind) {
      case Kind::kCopy:
        switch (op.field) {
          case Field::kQpos:
            reads.qpos(op.source, op.count);
            break;
          case Field::kQvel:
            reads.qvel(op.source, op.count);
            break;
          case Field::kXpos:
          case Field::kXquat: {
            const int width = op.field == Field::kXpos ? 3 : 4;
            for (int b = op.source / width; b <= (op.source + op.count - 1) / width; ++b) {
              reads.chain(b, false);
            }
            break;
          }
          case Field::kSiteXpos:
            for (int s = op.source / 3; s <= (op.source + op.count - 1) / 3; ++s) {
              reads.chain(m->site_bodyid[s], false);
            }
            break;
          case Field::kSensordata:  // a sensor may read any state
          case Field::kCfrcExt:     // contact forces depend on every body's motion
            reads.all();
            break;
        }
        break;
      case Kind::kDifference:
        reads.point(op.a);
        reads.point(op.b);
        break;
      case Kind::kBodyVelocity:
        reads.chain(op.source, true);
        break;
      case Kind::kPreviousAction:
        break;
    }
  }
  return reads.joints();
}

}  // namespace ppos::envs
