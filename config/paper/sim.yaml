# The simulator under the paper's protocol (train.launch preset:=paper loads it into ppos_sim; and
# ppos_train --preset paper reads it): Gym's MuJoCo "-v2" environments as the paper ran them,
# through mujoco-py 2.x.
clamp_actions: false       # the raw action goes to mjData.ctrl; the control cost is of the raw value
zero_contact_forces: true  # cfrc_ext read as zeros (mujoco-py 2.x never computed it): Ant, Humanoid
