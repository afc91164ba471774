#pragma once
/// @file
/// Pinning threads to CPUs (Linux). Used to keep a lockstep exchange on one CPU: a message
/// between two threads on the same CPU costs a context switch, between two CPUs of a
/// virtual machine the wake-up of an idle vCPU, several times more.

#include <thread>
#include <vector>

namespace ppos::envs {

/// Throws std::invalid_argument naming `cpu` unless it is an online CPU of this machine.
void require_available_cpu(int cpu);

/// Pins the calling thread to `cpu` (0-based). Throws std::invalid_argument naming the CPU
/// when it is not online or not in the process's CPU set (cgroup), std::runtime_error for
/// other failures.
void pin_current_thread(int cpu);

/// Pins `thread` (running) to `cpu`; throws as pin_current_thread().
void pin_thread(std::thread& thread, int cpu);

}  // namespace ppos::envs
