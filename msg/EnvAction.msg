# The actions of all environments of one simulator node, answering one EnvObservation.

Header header
uint64 session               # EnvObservation.session being answered
uint64 step                  # EnvObservation.step being answered
uint32 num_envs
uint32 act_dim
float64[] actions            # [num_envs x act_dim], row-major; the simulator clips to the control range
bool finished                # the run is over: no more actions come (actions is empty), and the
                             # simulator ends (its trainer's shutdown_when_done)
