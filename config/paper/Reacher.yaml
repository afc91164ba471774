# Reacher, the paper's protocol: what differs from config/paper/base.yaml.
alpha_ppos: 0.3            # Table 2
rollout_steps: 100         # starting cache capacity: Reacher's episodes last 50 steps
