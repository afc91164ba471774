# The simulator under the recommended preset (train.launch loads it into ppos_sim; ppos_train
# reads it): actions clamped into the control ranges, contact forces computed (Gymnasium v4).
clamp_actions: true
zero_contact_forces: false
