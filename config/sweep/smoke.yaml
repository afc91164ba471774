# The smoke grid: seconds, not learning. What the sweep's tests run (test/sweep/), and a quick
# check that a machine or a cluster runs the whole pipeline: 2 methods x 2 seeds on
# InvertedPendulum, a few thousand steps each, 2 evaluations of 2 test episodes.
name: smoke
tasks: [InvertedPendulum]
methods: [ppo, ppos]
seeds: [0, 1]
alphas: [default]
presets: [default]
budget: 6144              # 3 updates of 8 environments x 256 steps
num_envs: 8
threads: 1
epochs: 2
test_episodes: 2
checkpoint_every: 1       # a checkpoint after every update, so that a killed cell resumes
