# Statistics of one PPO/PPORB/PPOS update.

Header header
uint64 update                # 1 for the first update
uint64 env_steps             # environment steps collected so far
uint64 gradient_steps        # minibatch updates so far, this update's included
uint32 samples               # transitions in the rollout
uint32 minibatches           # gradient steps
float64 policy_loss
float64 value_loss
float64 entropy              # policy entropy after the update (nats)
float64 approx_kl
float64 clip_fraction        # fraction of samples with |r - 1| > eps
float64 max_ratio_deviation  # largest |r - 1|
float64 learning_rate
float64 grad_norm            # mean global gradient norm before clipping
float64 explained_variance
float64 steps_per_second     # collection rate: environment steps per second between the previous update and this one
float64 update_seconds       # wall-clock time of the update itself
# Where the run's wall-clock time went since its first step (or its resumption), in seconds;
# the shares are these over their sum.
float64 simulator_seconds    # outside the learner: simulating (ppos_train) or waiting on the simulator node (trainer node)
float64 acting_seconds       # choosing actions and storing steps
float64 updating_seconds     # updates, this one included
float64 evaluating_seconds   # test episodes
