# Humanoid: what differs from config/base.yaml. PPORB alpha 0.02 as in the paper's appendix
# (the PPORB authors' paper says 0.1).
alpha_ppos: 0.05           # paper Table 2
alpha_pporb: 0.02
total_steps: 1000000       # the paper's budget for Humanoid
test_episodes: 2           # evaluations are 2% of a 1M-step run (the Humanoid falls early)
