# Identity of a training run, published once (latched) so that a bag alone says what it is.

Header header
string task
string method                # ppo, pporb or ppos
float64 alpha                # resolved coefficient
string alpha_setting         # as given: a number or "auto"
float64 eps
uint64 seed
uint64 total_steps           # budget, in budget_unit
string budget_unit           # env_steps or gradient_steps
uint64 env_steps             # environment steps already collected when the run started (resumed runs)
uint64 gradient_steps        # gradient steps already taken when the run started (resumed runs)
uint32 obs_dim
uint32 act_dim
uint32 num_envs
string ppos_version
string config                # the learner's full configuration, "key = value" lines
string test_policy           # deterministic or stochastic: what plays the evaluations' test episodes ("" in bags recorded before it was added)
uint32 test_episodes         # test episodes per evaluation (0: no evaluations; also in bags recorded before it was added)
