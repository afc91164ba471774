# InvertedPendulum: what differs from config/base.yaml. Not in the paper: alpha from the
# alpha(|O|) rule; a short budget (the task is learnt within it; trainer.test checks that).
alpha_ppos: auto
total_steps: 60000
