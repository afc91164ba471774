# HalfCheetah, sample-efficient settings: the paper's objective, alpha and optimiser, with the rollout,
# passes, minibatch and networks of Tianshou's MuJoCo PPO (2,048-step rollouts of 8 x 256,
# 10 passes in minibatches of 64, two hidden layers of 64 tanh units). Within 250,000
# environment steps the paper's literal reading (config/HalfCheetah.yaml: 10-episode rollouts, 2 passes,
# 1 x 128 ReLU) takes few gradient steps and learns little; use this file with
#   roslaunch ppos train.launch task:=HalfCheetah config:=$(rospack find ppos)/config/efficient/HalfCheetah.yaml
alpha_ppos: 0.3
alpha_pporb: 0.3
eps: 0.2
learning_rate: 3.0e-4
lr_decay: true
gamma: 0.99
gae_lambda: 0.95
minibatch_size: 64
repeat: 10
rollout_steps: 256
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
total_steps: 250000
