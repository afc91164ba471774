# The paper's alpha sweep (Section 4.3, Fig. 5), on Ant: the paper ran it on Humanoid and Ant
# and found 0.2 best on Ant (0.05 on Humanoid); Ant at 250,000 environment steps costs a
# quarter of Humanoid's 1,000,000. The paper names no list of values: these bracket its
# choices (0.05 Humanoid, 0.2 Ant, 0.3 the low-dimensional tasks) with 0 (PPOS's F is PPO's clip
# at alpha 0) and 0.5, and add `auto`, the alpha(|O|) rule (0.3333 exp(-0.0048 |O|): 0.195 for
# Ant's 111 observations). Negative alphas, which the paper also tried on Ant, are refused by
# the trainer. PPO once, as the reference: 7 PPOS columns + 1 PPO, ten seeds: 80 cells.
name: alpha
tasks: [Ant]
methods: [ppo, ppos]
seeds: 0-9
alphas: [0, 0.05, 0.1, 0.2, 0.3, 0.5, auto]
presets: [default]
budget: 250000
threads: 1
