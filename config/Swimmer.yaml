# Swimmer: hyperparameters of the trainer (private parameters of ppos_trainer).
# Paper settings (Tables 2 and 3) unless noted; every key is a field of ppos::core::PpoConfig
# (see include/ppos/core/ppo_config.hpp), plus alpha_ppos / alpha_pporb, used when alpha:=default.

alpha_ppos: 0.3
alpha_pporb: 0.3
eps: 0.2
learning_rate: 3.0e-4
lr_decay: true
gamma: 0.99
gae_lambda: 0.95
minibatch_size: 128
repeat: 2
rollout_steps: 1250        # per environment per update: with 8 environments, the paper's 10 episodes
actor_hidden: [128]
critic_hidden: [128]
activation: relu
initial_log_std: -0.5
vf_coef: 0.25
ent_coef: 0.0
max_grad_norm: 0.5
norm_adv: true
recompute_adv: true
obs_norm: true
reward_scale: true
action_scaling: true
total_steps: 250000
