# One finished training episode.

Header header
string sim                   # the simulator's namespace, resolved (e.g. /ppos_sim)
uint32 env                   # environment index within the simulator node
float64 episode_return       # undiscounted sum of rewards
uint32 length                # steps
bool terminated              # ended in a terminal state (false: time limit or interrupted)
uint64 env_steps             # trainer's environment-step count when the episode ended
uint64 gradient_steps        # trainer's gradient-step (minibatch update) count when the episode ended
string[] reward_term_names
float64[] reward_terms       # per-term sums over the episode, same order as the names
float64 mean_entropy         # mean policy entropy (nats) over the episode's steps
string[] parameter_names     # the task's randomised parameters (Task::episode_parameters()), e.g.
                             # [body_mass/pole, gravity/z]; empty for a task that randomises nothing
float64[] parameter_values   # the values this episode drew, same order as the names
