# The paper's protocol (Tables 2 and 3 with config/paper/, preset paper): the five tasks of
# Table 1, the three methods, ten seeds: 150 cells. The budget is in the config's budget unit
# (`budget_unit` of config/paper/base.yaml: the paper's gradient steps when it says
# gradient_steps, else environment steps); Humanoid 1,000,000 as in the paper.
# Alpha: each config's alpha_ppos / alpha_pporb (Table 2; PPORB 0.3, Humanoid 0.02).
name: paper
tasks: [Humanoid, Ant, HalfCheetah, Swimmer, Reacher]
methods: [ppo, pporb, ppos]
seeds: 0-9
alphas: [default]
presets: [paper]
budget:
  default: 250000
  Humanoid: 1000000
threads: 1
epochs: 100
test_episodes: 100        # the paper's 100 test episodes per epoch
