# Hopper: what differs from config/base.yaml. Not in the paper: alpha from the alpha(|O|) rule;
# budget 1M as Tianshou's table.
alpha_ppos: auto
total_steps: 1000000
