# The paper's protocol: its trainer, Tianshou 0.3.0's test/continuous/test_ppo.py with Table 3's
# arguments, setting by setting (docs/reproduction.md has one row per setting with the Tianshou
# file and line it comes from). train.launch's preset:=paper loads this file, then
# config/paper/<task>.yaml (only what differs); config/paper/sim.yaml goes to the simulator.
# Keys as in config/base.yaml (PpoConfig's fields) and the trainer's own (test_episodes, ...).
#
# The budget: 100 epochs x 2,500 "steps per epoch", which Tianshou 0.3's on-policy trainer
# counted in minibatch updates (gradient steps): 250,000 gradient steps, a test after each epoch.
# A collect is 10 whole episodes over the 8 training environments (HalfCheetah: 16 episodes,
# 16,000 transitions, 125 minibatches x 2 passes = 250 gradient steps), so a HalfCheetah run is
# about 16M environment steps. The sample-efficient settings to train with are config/base.yaml.
budget_unit: gradient_steps
total_steps: 250000        # epoch 100 x step per epoch 2500
epochs: 100                # a test after every epoch
epoch_counting: per_epoch  # each epoch counts its own 2,500 from 0, an update's overshoot dropped
rollout_episodes: 10       # collect per step 10: an update once 10 episodes have ended, each whole
rollout_steps: 1250        # each environment's starting cache capacity (they grow)
num_envs: 8                # training num 8 (Table 3)
repeat: 2                  # repeat per collect 2
minibatch_size: 128        # batch size 128
merge_last_minibatch: true # batch.split(batch_size, merge_last=True)
recompute_adv: false       # advantages computed once per collect (process_fn)
# Networks: Net(layer_num=1) is Linear(obs, 128) + ReLU and one more Linear(128, 128) + ReLU: two
# hidden layers; actor and critic each their own; orthogonal weights (gain 1), zero biases.
actor_hidden: [128, 128]
critic_hidden: [128, 128]
activation: relu
weight_init: unit
# The policy: mean = max_action * tanh(Linear), log std a free parameter starting at 0; the
# samples go to the environment as they are (no action_range: MuJoCo clamps the forces).
mean_squash: true
initial_log_std: 0.0
action_scaling: false
clip_actions: false
# The objective and the optimiser.
alpha_pporb: 0.3
eps: 0.2                   # eps clip
vf_coef: 0.25              # vf_coef 0.5 x the value loss's own 0.5 (ppo.py)
ent_coef: 0.01
value_clip: true
learning_rate: 3.0e-4      # the paper's (Table 3)
lr_decay: false
max_grad_norm: 0.5
gamma: 0.99
gae_lambda: 0.95
# No running normalisers: rewards, returns and advantages standardised per batch (rew_norm 1),
# and Gym's TimeLimit ends taken as terminal. (Its GAE's np.roll of the values changes nothing:
# src/core/gae.hpp says why.)
obs_norm: false
reward_scale: false
norm_adv: false
rew_norm: true
bootstrap_truncated: false
# Tests: test num 100, each test episode played by the policy's samples (PPOPolicy.forward samples
# in testing too), from fresh initial states each time.
test_episodes: 100
test_policy: stochastic
