#pragma once

/// @file
/// A pool of environments of one task, stepped in parallel on persistent worker threads.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "ppos/envs/task.hpp"

namespace ppos::envs {

/// Results of one EnvPool::step for all N environments; row-major. EnvPool::step sizes it.
struct StepBatch {
  std::vector<double> obs;  ///< [N x obs_dim]; first observation of the new episode where done
  std::vector<double> final_obs;  ///< [N x obs_dim]; last observation of the finished episode where
                                  ///< done (terminated || truncated), otherwise a copy of obs
  std::vector<double> reward;     ///< [N]
  std::vector<std::uint8_t> terminated, truncated;  ///< [N], 0 or 1
  std::vector<double> reward_terms;                 ///< [N x num_reward_terms]
  /// [N x num_episode_parameters]: the randomised parameters of the episode each step belonged
  /// to (the finished episode's where done), in Task::episode_parameters() order.
  std::vector<double> episode_parameters;
};

/// Steps N environments of one task on persistent worker threads.
///
/// All N tasks share one compiled mjModel. With T = min(num_threads, N) threads, the calling
/// thread works on the first of T contiguous slices of environments and T-1 worker threads
/// (started in the constructor, joined in the destructor) on the others. Environments are
/// independent, so results do not depend on T. Between calls a worker spins for at most
/// kSpinMicroseconds (waking a sleeping vCPU costs tens of microseconds, comparable to a whole
/// env step) and then sleeps on a condition variable, so an idle pool uses no CPU.
/// One EnvPool must not be used from several threads at once.
class EnvPool {
 public:
  /// Builds `num_envs` instances of `task`, a registered name (models from `model_dir`, "" =
  /// default_model_dir()) or a task file (see find_task()), parsing and compiling it once.
  /// Throws std::invalid_argument for an unknown task or num_envs < 1 / num_threads < 1, and
  /// std::runtime_error if the model cannot be loaded.
  EnvPool(const std::string& task, int num_envs, int num_threads, std::uint64_t seed,
          const std::string& model_dir = "", const TaskOptions& options = {});
  ~EnvPool();
  EnvPool(const EnvPool&) = delete;
  EnvPool& operator=(const EnvPool&) = delete;

  int num_envs() const { return static_cast<int>(tasks_.size()); }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }
  /// Threads used by step(), the calling one included: min(num_threads, num_envs).
  int num_threads() const { return num_slices_; }
  int num_reward_terms() const { return num_terms_; }
  /// Randomised parameters per episode (Task::episode_parameters(); 0 without randomisation).
  int num_episode_parameters() const { return num_parameters_; }
  /// The names of StepBatch::episode_parameters' columns, in Task::episode_parameters() order
  /// (the same for every environment: they come from the one task plan).
  std::vector<std::string> episode_parameter_names() const;
  /// The task as other processes name it (TaskSource::reference): the name given, or a task
  /// file's absolute path.
  const std::string& task_reference() const { return task_reference_; }
  const Task& task(int i) const { return *tasks_.at(static_cast<std::size_t>(i)); }

  /// Pins worker thread w (w = 1 .. num_threads() - 1; the calling thread is not the pool's)
  /// to cpus[(w - 1) % cpus.size()]. Throws std::invalid_argument for an empty list or a CPU
  /// the process may not use (see pin_thread()).
  void pin_workers(const std::vector<int>& cpus);

  /// Resets all environments; env i is first re-seeded with env_seed(seed, i) (SplitMix64), so
  /// each reset() restarts the pool's reproducible sequence. obs_out: [num_envs x obs_dim].
  void reset(double* obs_out);
  /// Resets all environments from their random streams where they are (no re-seeding): each
  /// call starts new initial states, as a Gym vector env's reset() does.
  void reset_continuing(double* obs_out);

  /// Steps every environment with its row of `actions` [num_envs x act_dim] and fills `out`
  /// (resized as needed). Finished environments (terminated or truncated) are reset at once:
  /// out.obs then holds the first observation of the new episode and out.final_obs the last one
  /// of the finished episode. All actions are validated before any environment is stepped; a bad
  /// one throws std::invalid_argument "EnvPool: env <i>: <task's message>" and nothing changes.
  void step(const double* actions, StepBatch& out);

 private:
  /// Longest busy-wait of a worker for the next job (and of step() for the workers), before
  /// blocking on a condition variable.
  static constexpr int kSpinMicroseconds = 200;

  enum class Job { kReset, kResetContinuing, kStep };

  void run_job(Job job);      // runs `job` on all slices and waits for them
  void run_slice(int slice);  // the envs of one slice; records the first failure
  void step_env(int i);
  void worker_loop(int slice);
  void stop_workers();

  std::vector<std::unique_ptr<Task>> tasks_;
  std::uint64_t seed_;
  std::string task_reference_;
  int obs_dim_ = 0, act_dim_ = 0, num_terms_ = 0, num_parameters_ = 0, num_slices_ = 1;

  // Arguments of the job in flight (set by the caller thread before waking the workers).
  Job job_ = Job::kStep;
  const double* job_actions_ = nullptr;
  double* job_obs_ = nullptr;
  StepBatch* job_out_ = nullptr;

  struct Failure {
    int env = -1;
    std::exception_ptr error;
  };
  std::vector<Failure> failures_;  // [num_slices]

  std::vector<std::thread> workers_;  // slices 1 .. num_slices-1
  // Hand-off: the caller publishes a job by incrementing generation_; each worker decrements
  // pending_ when done. The atomics allow the bounded spin; the mutex/condition variables are
  // for sleeping (every store that a sleeper waits for is followed by lock + notify, so no wake-up
  // is lost).
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stopping_{false};
};

}  // namespace ppos::envs
