# rosdep keys that ros/rosdistro does not define, for the system packages ppos needs on Debian.
# Add them to rosdep once (as root), then `rosdep update`:
#   echo "yaml file://$PWD/rosdep/ppos.yaml" > /etc/ros/rosdep/sources.list.d/50-ppos.list
mujoco:
  debian: [libmujoco-dev]
libegl-dev:
  debian: [libegl-dev]
libegl-mesa0:
  debian: [libegl-mesa0, libgl1-mesa-dri]
slurm-wlm:
  debian: [slurm-wlm]
munge:
  debian: [munge]
