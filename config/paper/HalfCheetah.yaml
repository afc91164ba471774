# HalfCheetah, the paper's protocol: what differs from config/paper/base.yaml.
alpha_ppos: 0.3            # Table 2
