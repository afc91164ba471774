# The paper's literal settings (Tables 2 and 3), shared by every task (train.launch's
# preset:=paper loads this file, then config/paper/<task>.yaml, which holds only what differs).
# Where the paper is silent: the defaults of Tianshou's MuJoCo PPO. Keys as in config/base.yaml.
# Read literally, these take few gradient steps: within 250,000 environment steps HalfCheetah
# barely starts to run. The recommended settings are config/base.yaml (preset:=default).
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
