# InvertedPendulum: not in the paper. Tuned for a short budget (this task is the rostest's
# learning check): shorter rollouts and more passes than the paper's locomotion settings.
alpha_ppos: auto
alpha_pporb: 0.3
eps: 0.2
learning_rate: 1.0e-3
lr_decay: true
gamma: 0.99
gae_lambda: 0.95
minibatch_size: 128
repeat: 10
rollout_steps: 256
actor_hidden: [64]
critic_hidden: [64]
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
total_steps: 60000
