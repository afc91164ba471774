# The full MuJoCo state of one environment at one step: what an exact replay (rendering) of a
# recorded episode needs. Written to episode bags on /ppos_eval/state next to the observations.

Header header                # same stamp as the EnvObservation of that step
uint64 step                  # step index within the episode (0: the reset state)
string task                  # e.g. "HalfCheetah"
float64[] qpos               # [nq] generalised positions (mjData.qpos)
float64[] qvel               # [nv] generalised velocities (mjData.qvel)
