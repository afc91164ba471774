# Reacher: what differs from config/base.yaml.
alpha_ppos: 0.3            # paper Table 2
# 50-step episodes: two per evaluation are 11% of a run's time, and the target's place, drawn
# with the initial state, is most of one episode's score (docs/RESULTS.md, "Evaluation noise").
test_episodes: 2
