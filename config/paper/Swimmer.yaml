# Swimmer, the paper's settings: what differs from config/paper/base.yaml.
alpha_ppos: 0.3            # Table 2
