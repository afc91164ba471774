# HalfCheetah as a task file: the C++ task's rules (Gym v3 reward, v2 observation), which it
# reproduces step for step and bit for bit (test/taskfile/test_task_file_parity.cpp).
name: HalfCheetah
description: planar runner; reward for forward speed, cost of effort; never terminates
model: ../models/half_cheetah.xml
frame_skip: 5
time_limit: 1000

observation:
  - qpos: all
    exclude: [rootx]        # translation invariant: the torso's x is left out
  - qvel: all

action: all

reward:
  - {name: forward, forward_velocity: rootx, weight: 1.0}
  - {name: ctrl_cost, control_squared: all, weight: -0.1}

reset:
  qpos: {uniform: 0.1}      # every entry += U(-0.1, 0.1)
  qvel: {normal: 0.1}       # every entry += 0.1 N(0, 1)
