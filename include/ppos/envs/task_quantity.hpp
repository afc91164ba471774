#pragma once

/// @file
/// The scalar quantities of a TaskPlan (reward terms, healthy ranges) evaluated on mjData. Its
/// translation unit is compiled with -ffp-contract=off: every sum and product is rounded as
/// written, so that a task file's rewards do not hinge on where the compiler fuses a
/// multiply-add (TaskPlan::QuantityOp::fused asks for fused multiply-adds explicitly).

#include <mujoco/mujoco.h>

#include "ppos/envs/task_plan.hpp"

namespace ppos::envs {

/// The value of `q` in `d`: `action` [nu] is the step's action (kControlSquared), `before` the
/// positions recorded before the step (kForwardVelocity, by before_slot) and `dt` the step's
/// duration.
double evaluate_quantity(const TaskPlan::QuantityOp& q, const mjData* d, const double* action,
                         const double* before, double dt);

/// Position of `p` in `d` (3 entries).
inline const double* point_of(const mjData* d, const TaskPlan::Point& p) {
  return (p.field == TaskPlan::Field::kSiteXpos ? d->site_xpos : d->xpos) + p.index;
}

}  // namespace ppos::envs
