# InvertedPendulum: not in the paper. The paper's protocol with alpha from the alpha(|O|) rule
# and a short budget; what differs from config/paper/base.yaml.
alpha_ppos: auto
total_steps: 20000         # gradient steps
