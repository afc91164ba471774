# Deterministic test episodes run at the end of a training epoch, on test environments that
# share the training observation-normaliser statistics, frozen. Table 1 is built from these.

Header header
uint32 epoch                 # 1 for the first epoch
uint64 env_steps             # training environment steps when the evaluation ran
uint64 gradient_steps        # training gradient steps (minibatch updates) when the evaluation ran
uint32 episodes
float64 mean_return
float64 std_return
float64 mean_length
float64[] returns            # one per episode
