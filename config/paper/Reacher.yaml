# Reacher, the paper's settings: what differs from config/paper/base.yaml.
alpha_ppos: 0.3            # Table 2
rollout_steps: 63          # Reacher episodes last 50 steps: 63 x 8 environments is the paper's 10 episodes
