# Cart-pole swing-up: the pole starts hanging down; the reward pays for an upright pole and a
# cart near the centre, and charges for effort. Not a Gym task: the package's example of a robot
# that is only files (models/cartpole_swingup.xml, this file, config/CartPoleSwingUp.yaml).
# Trained with: ppos_train --task CartPoleSwingUp (docs/task_files.md, "A robot of files").
name: CartPoleSwingUp
description: swing the pole up from hanging and balance it, cart near the centre
model: ../models/cartpole_swingup.xml
frame_skip: 4               # dt = 0.04 s
time_limit: 250             # 10 s

observation:
  - {qpos: slider}                       # cart position, m
  - {qpos: hinge, transform: cos}        # the angle winds: cos and sin, not the angle
  - {qpos: hinge, transform: sin}
  - {qvel: all, scale: [1, 0.2]}         # cart velocity, pole angular velocity / 5

action: all                              # the motor on the cart, [-1, 1]

reward:
  - {name: upright, upright: pole, weight: 1.0}                  # cos of the tilt: -1 .. 1
  - {name: centre, distance: [cart, centre], weight: -0.2}      # |cart x|, m
  - {name: ctrl_cost, control_squared: all, weight: -0.05}

termination:
  not_finite: true

reset:
  qpos:
    - {joints: [slider], uniform: 0.05}
    - {joints: [hinge], uniform: [3.0416, 3.2416]}   # pi +- 0.1: hanging down
  qvel: {uniform: 0.05}

# Domain randomisation, drawn every episode when a run asks for it (ppos_train --randomise true
# is the default; the test episodes use the nominal model unless --test-randomise true).
# docs/task_files.md's robustness experiment trained with this block.
randomisation:
  - {body_mass: [pole], scale: [0.5, 2.0]}       # mass and inertia
  - {body_mass: [cart], scale: [0.7, 1.5]}
  - {joint_damping: [hinge], scale: [0.5, 2.0]}
  - {actuator_gain: [push], scale: [0.8, 1.2]}
  - {observation_noise: [0.0, 0.005]}            # std, per episode; a normal draw per entry per step
