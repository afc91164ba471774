// EnvPool: N tasks on persistent worker threads, with automatic resets.

#include "ppos/envs/env_pool.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "ppos/concurrency/spin_until.hpp"
#include "ppos/envs/random.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ppos/envs/thread_affinity.hpp"

namespace ppos::envs {

EnvPool::EnvPool(const std::string& task, int num_envs, int num_threads, std::uint64_t seed,
                 const std::string& model_dir, const TaskOptions& options)
    : seed_(seed) {
  if (num_envs < 1) {
    throw std::invalid_argument("EnvPool: num_envs is " + std::to_string(num_envs) +
                                ", expected >= 1");
  }
  if (num_threads < 1) {
    throw std::invalid_argument("EnvPool: num_threads is " + std::to_string(num_threads) +
                                ", expected >= 1");
  }
  const TaskSource source = find_task(task, model_dir);  // a task file is parsed once
  task_reference_ = source.reference;
  const LoadedModel model = load_model(source.model_path);  // compiled once
  tasks_.reserve(static_cast<std::size_t>(num_envs));
  for (int i = 0; i < num_envs; ++i) {
    tasks_.push_back(source.build(model, options));
    tasks_.back()->seed(env_seed(seed_, i));
  }
  obs_dim_ = tasks_[0]->obs_dim();
  act_dim_ = tasks_[0]->act_dim();
  num_terms_ = static_cast<int>(tasks_[0]->reward_term_names().size());
  num_parameters_ = static_cast<int>(tasks_[0]->episode_parameters().size());

  num_slices_ = std::min(num_threads, num_envs);
  failures_.resize(static_cast<std::size_t>(num_slices_));
  workers_.reserve(static_cast<std::size_t>(num_slices_ - 1));
  try {
    for (int s = 1; s < num_slices_; ++s) workers_.emplace_back(&EnvPool::worker_loop, this, s);
  } catch (...) {
    stop_workers();  // the destructor will not run: join the threads already started
    throw;
  }
}

EnvPool::~EnvPool() {
  stop_workers();
}

void EnvPool::stop_workers() {
  stopping_.store(true);
  { std::lock_guard<std::mutex> lock(mutex_); }
  start_cv_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
}

void EnvPool::worker_loop(int slice) {
  std::uint64_t seen = 0;
  const auto budget = std::chrono::microseconds(kSpinMicroseconds);
  for (;;) {
    auto has_job = [&] {
      return stopping_.load(std::memory_order_acquire) ||
             generation_.load(std::memory_order_acquire) != seen;
    };
    if (!concurrency::spin_until(has_job, budget)) {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, has_job);
    }
    if (stopping_.load(std::memory_order_acquire)) return;
    seen = generation_.load(std::memory_order_acquire);
    run_slice(slice);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      { std::lock_guard<std::mutex> lock(mutex_); }
      done_cv_.notify_one();
    }
  }
}

void EnvPool::run_job(Job job) {
  job_ = job;
  for (Failure& f : failures_) f = Failure{};
  if (num_slices_ > 1) {
    pending_.store(num_slices_ - 1, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);  // publishes the job's arguments
    { std::lock_guard<std::mutex> lock(mutex_); }
    start_cv_.notify_all();
  }
  run_slice(0);
  if (num_slices_ > 1) {
    auto all_done = [&] { return pending_.load(std::memory_order_acquire) == 0; };
    if (!concurrency::spin_until(all_done, std::chrono::microseconds(kSpinMicroseconds))) {
      std::unique_lock<std::mutex> lock(mutex_);
      done_cv_.wait(lock, all_done);
    }
  }
  // Report the failure of the lowest env index, so the message does not depend on timing.
  for (const Failure& f : failures_) {
    if (!f.error) continue;
    try {
      std::rethrow_exception(f.error);
    } catch (const std::exception& e) {
      throw std::runtime_error("EnvPool: env " + std::to_string(f.env) + ": " + e.what());
    }
  }
}

void EnvPool::run_slice(int slice) {
  const int n = num_envs();
  const int begin = static_cast<int>(static_cast<long long>(n) * slice / num_slices_);
  const int end = static_cast<int>(static_cast<long long>(n) * (slice + 1) / num_slices_);
  int i = begin;
  try {
    for (; i < end; ++i) {
      if (job_ == Job::kReset || job_ == Job::kResetContinuing) {
        Task& t = *tasks_[static_cast<std::size_t>(i)];
        if (job_ == Job::kReset) t.seed(env_seed(seed_, i));
        t.reset(job_obs_ + static_cast<std::size_t>(i) * obs_dim_);
      } else {
        step_env(i);
      }
    }
  } catch (...) {
    failures_[static_cast<std::size_t>(slice)] = Failure{i, std::current_exception()};
  }
}

void EnvPool::step_env(int i) {
  const auto u = static_cast<std::size_t>(i);
  const std::size_t od = static_cast<std::size_t>(obs_dim_);
  Task& t = *tasks_[u];
  StepBatch& out = *job_out_;
  double* obs = out.obs.data() + u * od;
  // step() validated every action before the job started.
  const StepOutcome r =
      t.step_validated(job_actions_ + u * static_cast<std::size_t>(act_dim_), obs);
  out.reward[u] = r.reward;
  out.terminated[u] = r.terminated ? 1 : 0;
  out.truncated[u] = r.truncated ? 1 : 0;
  std::copy(t.reward_terms().begin(), t.reward_terms().end(),
            out.reward_terms.begin() + static_cast<std::ptrdiff_t>(u * num_terms_));
  std::copy(obs, obs + od, out.final_obs.data() + u * od);
  if (num_parameters_ > 0) {
    auto to = out.episode_parameters.begin() + static_cast<std::ptrdiff_t>(u * num_parameters_);
    for (const EpisodeParameter& p : t.episode_parameters()) *to++ = p.value;
  }
  if (r.terminated || r.truncated) t.reset(obs);
}

std::vector<std::string> EnvPool::episode_parameter_names() const {
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(num_parameters_));
  for (const EpisodeParameter& p : tasks_[0]->episode_parameters()) names.push_back(p.name);
  return names;
}

void EnvPool::pin_workers(const std::vector<int>& cpus) {
  if (cpus.empty()) throw std::invalid_argument("EnvPool: pin_workers: no CPUs given");
  for (std::size_t w = 0; w < workers_.size(); ++w) {
    const int cpu = cpus[w % cpus.size()];
    try {
      pin_thread(workers_[w], cpu);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("EnvPool: worker " + std::to_string(w + 1) + ": " + e.what());
    }
  }
}

void EnvPool::reset(double* obs_out) {
  if (obs_out == nullptr) throw std::invalid_argument("EnvPool: reset: obs_out is a null pointer");
  job_obs_ = obs_out;
  run_job(Job::kReset);
}

void EnvPool::reset_continuing(double* obs_out) {
  if (obs_out == nullptr) throw std::invalid_argument("EnvPool: reset: obs_out is a null pointer");
  job_obs_ = obs_out;
  run_job(Job::kResetContinuing);
}

void EnvPool::step(const double* actions, StepBatch& out) {
  if (actions == nullptr) throw std::invalid_argument("EnvPool: step: actions is a null pointer");
  const int n = num_envs();
  for (int i = 0; i < n; ++i) {
    try {
      tasks_[static_cast<std::size_t>(i)]->validate_action(
          actions + static_cast<std::size_t>(i) * act_dim_, act_dim_);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("EnvPool: env " + std::to_string(i) + ": " + e.what());
    }
  }
  const auto un = static_cast<std::size_t>(n);
  out.obs.resize(un * obs_dim_);
  out.final_obs.resize(un * obs_dim_);
  out.reward.resize(un);
  out.terminated.resize(un);
  out.truncated.resize(un);
  out.reward_terms.resize(un * num_terms_);
  out.episode_parameters.resize(un * num_parameters_);
  job_actions_ = actions;
  job_out_ = &out;
  run_job(Job::kStep);
}

}  // namespace ppos::envs
