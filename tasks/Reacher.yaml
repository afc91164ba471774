# Reacher as a task file: the C++ task's rules (Gym v2), which it reproduces step for step and
# bit for bit (test/taskfile/test_task_file_parity.cpp).
name: Reacher
description: two-link arm reaching a random target; the reward is taken before the step
model: ../models/reacher.xml
frame_skip: 2
time_limit: 50

observation:
  - {qpos: [joint0, joint1], transform: cos}
  - {qpos: [joint0, joint1], transform: sin}
  - {qpos: [target_x, target_y]}
  - {qvel: [joint0, joint1]}
  - {difference: [fingertip, target]}   # body frames: fingertip minus target

action: all

reward:
  - {name: distance, distance: [fingertip, target], weight: -1, before_step: true}
  # fused: a0^2 + a1^2 with one rounding for a0^2's multiply-add, as GCC compiled the C++ task
  - {name: ctrl_cost, control_squared: all, fused: true, weight: -1, before_step: true}

reset:
  qpos: {uniform: 0.1}
  targets:
    # drawn in the square [-0.2, 0.2]^2 until inside the disc of radius 0.2 (Gym's rejection)
    - {joints: [target_x, target_y], uniform: 0.2, max_norm: 0.2}
  qvel: {uniform: 0.005}    # then the target's velocities are set to zero
