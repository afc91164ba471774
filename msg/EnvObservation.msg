# What every environment of one simulator node saw after one step (or after a reset).
# Arrays are row-major: environment i's observation is observations[i*obs_dim : (i+1)*obs_dim].

Header header                # stamp: simulated time of the step when /use_sim_time is set, else wall-clock time of publishing
uint64 session               # random id of the simulator process; a new value means it restarted
uint64 step                  # step index within the session; the EnvAction answering it repeats it
bool is_reset                # first observation of a session (or after the reset service): no rewards
string task                  # e.g. "HalfCheetah"
uint32 num_envs
uint32 obs_dim
float64[] observations       # [num_envs x obs_dim], after automatic resets of finished episodes
float64[] rewards            # [num_envs], reward of the step that led here
string[] reward_term_names   # e.g. [forward, ctrl_cost]; the terms sum to the reward
float64[] reward_terms       # [num_envs x num_terms]
uint8[] terminated           # [num_envs], 1 where the episode ended in a terminal state
uint8[] truncated            # [num_envs], 1 where the episode hit the time limit
float64[] final_observations # [num_envs x obs_dim], every env's observation after the step, before any automatic
                             # reset: where terminated or truncated, the episode's last observation; elsewhere
                             # equal to the row of observations (zeros in the is_reset message)
string[] parameter_names     # the task's randomised parameters (Task::episode_parameters()); empty for a
                             # task that randomises nothing
float64[] episode_parameters # [num_envs x num_parameters], the values of the episode each step belonged to:
                             # where terminated or truncated, the finished episode's (as final_observations);
                             # elsewhere the episode in progress's (empty in the is_reset message)
string actions_from          # caller id of the node whose actions produced this step (empty in the is_reset
                             # message): a trainer refuses steps that another node's actions produced
