# Identity of a training run, published once (latched) so that a bag alone says what it is.

Header header
string task
string method                # ppo, pporb or ppos
float64 alpha                # resolved coefficient
string alpha_setting         # as given: a number or "auto"
float64 eps
uint64 seed
uint64 total_steps           # environment-step budget
uint32 obs_dim
uint32 act_dim
uint32 num_envs
string ppos_version
string config                # the learner's full configuration, "key = value" lines
