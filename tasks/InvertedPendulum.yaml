# InvertedPendulum as a task file: the C++ task's rules (Gym v2), step for step, terminations
# included (test/taskfile/test_task_file_parity.cpp).
name: InvertedPendulum
description: cart-pole balancing; +1 per step until the pole tilts beyond 0.2 rad
model: ../models/inverted_pendulum.xml
frame_skip: 2
time_limit: 1000

observation:
  - qpos: all               # cart position, pole angle
  - qvel: all

action: all

reward:
  - {name: alive, alive: true, weight: 1.0}   # paid also on the terminating step, as v2

termination:
  not_finite: true
  healthy:
    - {joint_position: hinge, range: [-0.2, 0.2]}

reset:
  qpos: {uniform: 0.01}
  qvel: {uniform: 0.01}
