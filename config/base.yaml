# Recommended settings, shared by every task (train.launch's preset:=default loads this file, then
# config/<task>.yaml, which holds only what differs). Private parameters of ppos_trainer: every key
# is a field of ppos::core::PpoConfig (include/ppos/core/ppo_config.hpp) or one of the trainer's
# own parameters (alpha_ppos / alpha_pporb, used when alpha:=default); any other key is an error.
#
# The paper's objective, alpha and optimiser, with the rollout, passes, minibatch and networks of
# Tianshou's MuJoCo PPO: 2,048-step rollouts (8 environments x 256 steps), 10 passes in
# minibatches of 64, two hidden layers of 64 tanh units. With these, HalfCheetah runs within
# the paper's 250,000 environment steps. The budget is counted in environment steps
# (budget_unit: env_steps) over fixed-length rollouts (rollout_episodes: 0). The paper's protocol
# (10-episode rollouts, 2 passes, 1 x 128 ReLU, 250,000 *gradient* steps as its Tianshou trainer
# counted them: about 16M environment steps for HalfCheetah) is config/paper/ (preset:=paper).
alpha_pporb: 0.3
eps: 0.2
learning_rate: 3.0e-4
lr_decay: true
gamma: 0.99
gae_lambda: 0.95
minibatch_size: 64
repeat: 10
rollout_steps: 256         # per environment per update: 8 x 256 = 2,048 steps
actor_hidden: [64, 64]
critic_hidden: [64, 64]
activation: tanh
initial_log_std: -0.5
vf_coef: 0.25
ent_coef: 0.0
max_grad_norm: 0.5
norm_adv: true
recompute_adv: true
obs_norm: true
reward_scale: true
action_scaling: true
total_steps: 250000        # environment steps
budget_unit: env_steps
rollout_episodes: 0        # fixed-length rollouts of rollout_steps
# Evaluations (the trainer's own): 100 epochs of deterministic test episodes, from the same
# initial states each time. One episode of 1,000 steps each keeps a HalfCheetah run's
# evaluations at about a sixth of its time (28% with two); tasks of short or cheap episodes
# play two (Reacher.yaml, Humanoid.yaml). What one episode does to the Table 1 statistic's noise:
# docs/RESULTS.md, "Evaluation noise".
test_episodes: 1
