#include "ppos/core/thread_team.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "ppos/concurrency/spin_until.hpp"

namespace ppos::core {

namespace {

// Longest busy-wait for the next job or for the workers, before sleeping: an update's
// minibatches follow each other within microseconds, evaluations and collection within
// milliseconds.
constexpr std::chrono::microseconds kSpin(200);

}  // namespace

struct ThreadTeam::Shared {
  explicit Shared(int threads) : errors(static_cast<std::size_t>(threads)) {}

  // The job in flight, written by the caller before it publishes a new generation.
  const std::function<void(int)>* task = nullptr;
  int tasks = 0;
  int threads = 1;
  std::vector<std::exception_ptr> errors;  ///< per thread: the first failure of its tasks
  std::vector<int> error_task;

  std::mutex mutex;
  std::condition_variable start_cv, done_cv;
  std::atomic<std::uint64_t> generation{0};
  std::atomic<int> pending{0};
  std::atomic<bool> stopping{false};
  std::vector<std::thread> workers;

  void run_share(int thread) {
    for (int t = thread; t < tasks; t += threads) {
      try {
        (*task)(t);
      } catch (...) {
        if (!errors[static_cast<std::size_t>(thread)]) {
          errors[static_cast<std::size_t>(thread)] = std::current_exception();
          error_task[static_cast<std::size_t>(thread)] = t;
        }
      }
    }
  }

  void worker_loop(int thread) {
    std::uint64_t seen = 0;
    for (;;) {
      auto has_job = [&] {
        return stopping.load(std::memory_order_acquire) ||
               generation.load(std::memory_order_acquire) != seen;
      };
      if (!concurrency::spin_until(has_job, kSpin)) {
        std::unique_lock<std::mutex> lock(mutex);
        start_cv.wait(lock, has_job);
      }
      if (stopping.load(std::memory_order_acquire)) return;
      seen = generation.load(std::memory_order_acquire);
      run_share(thread);
      if (pending.fetch_sub(1, std::memory_order_acq_rel) == 1) {
        { std::lock_guard<std::mutex> lock(mutex); }
        done_cv.notify_one();
      }
    }
  }

  void stop() {
    stopping.store(true);
    { std::lock_guard<std::mutex> lock(mutex); }
    start_cv.notify_all();
    for (std::thread& w : workers) w.join();
    workers.clear();
  }
};

ThreadTeam::ThreadTeam(int threads) : threads_(threads) {
  if (threads < 1) {
    throw std::invalid_argument("ThreadTeam: threads must be >= 1, got " + std::to_string(threads));
  }
  if (threads == 1) return;
  shared_ = std::make_unique<Shared>(threads);
  shared_->threads = threads;
  shared_->error_task.assign(static_cast<std::size_t>(threads), 0);
  try {
    for (int w = 1; w < threads; ++w)
      shared_->workers.emplace_back(&Shared::worker_loop, shared_.get(), w);
  } catch (...) {
    shared_->stop();
    throw;
  }
}

ThreadTeam::~ThreadTeam() {
  if (shared_) shared_->stop();
}

ThreadTeam::ThreadTeam(const ThreadTeam& other) : ThreadTeam(other.threads_) {}

ThreadTeam& ThreadTeam::operator=(const ThreadTeam& other) {
  if (this != &other) *this = ThreadTeam(other.threads_);
  return *this;
}

ThreadTeam::ThreadTeam(ThreadTeam&& other) noexcept
    : threads_(other.threads_), shared_(std::move(other.shared_)) {
  other.threads_ = 1;
}

ThreadTeam& ThreadTeam::operator=(ThreadTeam&& other) noexcept {
  if (this != &other) {
    if (shared_) shared_->stop();
    threads_ = other.threads_;
    shared_ = std::move(other.shared_);
    other.threads_ = 1;
  }
  return *this;
}

void ThreadTeam::run(int tasks, const std::function<void(int)>& task) {
  if (!shared_ || tasks <= 1) {
    for (int t = 0; t < tasks; ++t) task(t);
    return;
  }
  Shared& s = *shared_;
  s.task = &task;
  s.tasks = tasks;
  for (auto& e : s.errors) e = nullptr;
  s.pending.store(threads_ - 1, std::memory_order_relaxed);
  s.generation.fetch_add(1, std::memory_order_release);  // publishes the job
  { std::lock_guard<std::mutex> lock(s.mutex); }
  s.start_cv.notify_all();
  s.run_share(0);
  auto all_done = [&] { return s.pending.load(std::memory_order_acquire) == 0; };
  if (!concurrency::spin_until(all_done, kSpin)) {
    std::unique_lock<std::mutex> lock(s.mutex);
    s.done_cv.wait(lock, all_done);
  }
  // The failure of the lowest task index, so that what is reported does not depend on timing.
  int first = -1;
  for (int w = 0; w < threads_; ++w) {
    if (s.errors[static_cast<std::size_t>(w)] &&
        (first < 0 || s.error_task[static_cast<std::size_t>(w)] <
                          s.error_task[static_cast<std::size_t>(first)])) {
      first = w;
    }
  }
  if (first >= 0) std::rethrow_exception(s.errors[static_cast<std::size_t>(first)]);
}

}  // namespace ppos::core
