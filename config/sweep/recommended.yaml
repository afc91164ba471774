# Table 1 on the recommended settings (config/base.yaml + config/<task>.yaml, preset default)
# at the paper's budget read as environment steps: 250,000 (Humanoid 1,000,000). Five tasks x
# three methods x ten seeds: 150 cells. Evaluations as train.launch's defaults (100 epochs of
# 1 deterministic test episode; the cells archived by 2026-12-24 played 2, and
# scripts/make_results.sh scores them by their first: ppos_analyze --test-episodes 1).
name: recommended
tasks: [Humanoid, Ant, HalfCheetah, Swimmer, Reacher]
methods: [ppo, pporb, ppos]
seeds: 0-9
alphas: [default]
presets: [default]
budget:
  default: 250000
  Humanoid: 1000000
threads: 1
