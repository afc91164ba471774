# Hopper: not in the paper. What differs from config/paper/base.yaml: alpha from the
# alpha(|O|) rule. The budget is the paper's 250,000 gradient steps (Tianshou's table's 1M
# counted environment steps, another unit).
alpha_ppos: auto
