# The paper's protocol (Tables 2 and 3), shared by every task (train.launch's preset:=paper loads
# this file, then config/paper/<task>.yaml, which holds only what differs). Keys as in
# config/base.yaml; where the paper is silent, the defaults of Tianshou's MuJoCo PPO.
#
# How the budget is read. The paper ran Tianshou's on-policy trainer of its time (0.2/0.3), whose
# arguments are Table 3's: epoch 100, step per epoch 2500, collect per step 10, repeat per
# collect 2, batch size 128. That trainer collected 10 whole episodes, ran 2 passes of minibatches
# of 128 over them, cleared the buffer and advanced the epoch's counter by the number of minibatch
# updates: step_per_epoch counted gradient steps. "250,000 timesteps" (100 x 2500) is therefore
# 250,000 gradient steps here (budget_unit: gradient_steps), and a rollout is 10 whole episodes
# (rollout_episodes: 10; steps of episodes still running carry over, as its collector's caches).
#
# Its cost: a HalfCheetah rollout is 16 episodes of 1000 steps (the 8 environments end theirs
# together, at 2,000 steps each the count passes 10), 125 minibatches x 2 passes = 250 gradient
# steps, so 250,000 gradient steps are 1,000 updates of 16,000 steps: about 16M environment steps
# (Humanoid's 1M: more, its episodes are shorter early on). The sample-efficient settings to
# train with are config/base.yaml (preset:=default), counted in environment steps.
budget_unit: gradient_steps
total_steps: 250000        # gradient steps: 100 epochs x 2500
rollout_episodes: 10       # collect per step: an update once 10 episodes have ended, each whole
rollout_steps: 1250        # with rollout_episodes: each environment's starting cache capacity
repeat: 2                  # repeat per collect
minibatch_size: 128        # batch size
alpha_pporb: 0.3
eps: 0.2
learning_rate: 3.0e-4
lr_decay: true             # linearly to 0 over the budget used (gradient steps)
gamma: 0.99
gae_lambda: 0.95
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
