# Ant: what differs from config/base.yaml.
alpha_ppos: 0.2            # paper Table 2
