#pragma once
/// @file
/// A fixed team of threads that runs numbered tasks together: the parallel part of an update.

#include <functional>
#include <memory>

namespace ppos::core {

/// Runs tasks 0 .. n-1 of a job on `size()` threads: the calling thread and size() - 1
/// persistent workers. Task t always runs on thread t % size(), but callers must not rely on
/// it: the tasks of one job write disjoint outputs, so that results never depend on the
/// number of threads. Between jobs a worker spins for a short while (a job follows the last
/// within microseconds during an update; waking a sleeping vCPU costs tens of them) and then
/// sleeps, so an idle team uses no CPU. A team of one thread starts none and runs every task
/// in the caller.
///
/// Copies get threads of their own (as many); a team must not run jobs from two threads at once.
class ThreadTeam {
 public:
  /// `threads` >= 1 (throws std::invalid_argument otherwise).
  explicit ThreadTeam(int threads = 1);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam& other);
  ThreadTeam& operator=(const ThreadTeam& other);
  ThreadTeam(ThreadTeam&&) noexcept;
  ThreadTeam& operator=(ThreadTeam&&) noexcept;

  int size() const { return threads_; }

  /// Runs task(0) .. task(tasks - 1) and returns when all have finished. An exception thrown by
  /// a task is rethrown here (the one of the lowest task index) after every task has ended.
  void run(int tasks, const std::function<void(int)>& task);

 private:
  struct Shared;
  int threads_ = 1;
  std::unique_ptr<Shared> shared_;  ///< null for one thread
};

}  // namespace ppos::core
