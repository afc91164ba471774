#include "ppos/training/episode_recording.hpp"

namespace ppos::training {

void EpisodeRecording::add(int t, const envs::Task& env, const double* obs, const double* action,
                           double reward, bool terminated, bool truncated) {
  if (steps.empty()) {
    task = env.name();
    dt = env.dt();
  }
  RecordedStep s;
  s.t = t;
  s.observation.assign(obs, obs + env.obs_dim());
  if (action != nullptr) s.action.assign(action, action + env.act_dim());
  s.reward = reward;
  s.terminated = terminated;
  s.truncated = truncated;
  // On the last step the pool has reset the environment already: its state is the next
  // episode's.
  s.has_state = !s.done();
  if (s.has_state) {
    const mjModel* m = env.model();
    const mjData* d = env.data();
    s.qpos.assign(d->qpos, d->qpos + m->nq);
    s.qvel.assign(d->qvel, d->qvel + m->nv);
    s.xpos.assign(d->xpos, d->xpos + 3 * m->nbody);
    s.xquat.assign(d->xquat, d->xquat + 4 * m->nbody);
  }
  steps.push_back(std::move(s));
}

}  // namespace ppos::training
