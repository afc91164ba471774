# Walker2d: not in the paper. What differs from config/paper/base.yaml: alpha from the
# alpha(|O|) rule; budget 1M as Tianshou's table.
alpha_ppos: auto
total_steps: 1000000
