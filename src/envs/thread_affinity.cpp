#include "ppos/envs/thread_affinity.hpp"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace ppos::envs {

namespace {

std::string not_available(int cpu) {
  return "CPU " + std::to_string(cpu) + " is not available (this machine has " +
         std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) + " online CPUs, numbered from 0)";
}

void pin(pthread_t thread, int cpu) {
  require_available_cpu(cpu);
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  // The calling thread's own mask does not limit the new one (a pinned thread may pin another
  // thread elsewhere); the cgroup's CPU set does, and answers EINVAL.
  const int err = pthread_setaffinity_np(thread, sizeof(set), &set);
  if (err == EINVAL) throw std::invalid_argument(not_available(cpu));
  if (err != 0) {
    throw std::runtime_error("pinning a thread to CPU " + std::to_string(cpu) + ": " +
                             std::strerror(err));
  }
}

}  // namespace

void require_available_cpu(int cpu) {
  if (cpu < 0 || cpu >= CPU_SETSIZE || cpu >= sysconf(_SC_NPROCESSORS_ONLN)) {
    throw std::invalid_argument(not_available(cpu));
  }
}

void pin_current_thread(int cpu) {
  pin(pthread_self(), cpu);
}

void pin_thread(std::thread& thread, int cpu) {
  pin(thread.native_handle(), cpu);
}

}  // namespace ppos::envs
