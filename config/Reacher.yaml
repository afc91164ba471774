# Reacher: what differs from config/base.yaml.
alpha_ppos: 0.3            # paper Table 2
