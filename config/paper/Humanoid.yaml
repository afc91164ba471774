# Humanoid, the paper's protocol: what differs from config/paper/base.yaml. PPORB alpha 0.02
# as in the paper's appendix (the PPORB authors' paper says 0.1).
alpha_ppos: 0.05           # Table 2
alpha_pporb: 0.02
total_steps: 1000000       # gradient steps: the paper's 1,000,000
