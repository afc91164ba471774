// evaluate_quantity: the reward and termination quantities of a task file, rounded as written
// (this file is compiled with -ffp-contract=off; see CMakeLists.txt).

#include "ppos/envs/task_quantity.hpp"

#include <algorithm>
#include <cmath>

namespace ppos::envs {

double evaluate_quantity(const TaskPlan::QuantityOp& q, const mjData* d, const double* action,
                         const double* before, double dt) {
  switch (q.kind) {
    case QuantityKind::kAlive:
      return 1.0;
    case QuantityKind::kJointPosition:
      return d->qpos[q.index];
    case QuantityKind::kJointVelocity:
      return d->qvel[q.index];
    case QuantityKind::kForwardVelocity: {
      const double now = q.of_joint ? d->qpos[q.index] : point_of(d, q.a)[q.axis];
      return (now - before[q.before_slot]) / dt;
    }
    case QuantityKind::kHeight:
      return point_of(d, q.a)[2];
    case QuantityKind::kUpright:
      return d->xmat[q.index];
    case QuantityKind::kDistance: {
      const double* a = point_of(d, q.a);
      const double* b = point_of(d, q.b);
      double sum_sq = 0;
      for (int k = 0; k < 3; ++k) {
        const double diff = a[k] - b[k];
        sum_sq += diff * diff;
      }
      return std::sqrt(sum_sq);
    }
    case QuantityKind::kControlSquared: {
      const int n = static_cast<int>(q.elements.size());
      if (q.fused) {
        double sum_sq = 0;
        for (int k = n - 1; k >= 0; --k) {
          const double a = action[q.elements[static_cast<std::size_t>(k)]];
          sum_sq = k == n - 1 ? a * a : std::fma(a, a, sum_sq);
        }
        return sum_sq;
      }
      double sum_sq = 0;
      for (int i : q.elements) sum_sq += action[i] * action[i];
      return sum_sq;
    }
    case QuantityKind::kContactForceSquared: {
      double sum_sq = 0;
      for (int b : q.elements) {
        for (int k = 0; k < 6; ++k) {
          const double f = std::clamp(d->cfrc_ext[6 * b + k], -q.clip, q.clip);
          sum_sq += f * f;
        }
      }
      return sum_sq;
    }
  }
  return 0.0;
}

}  // namespace ppos::envs
