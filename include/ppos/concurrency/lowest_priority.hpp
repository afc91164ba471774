#pragma once
/// @file
/// Work that should use only a CPU the rest of the process leaves: the evaluations that run
/// beside the training (training::RunSettings::background_evaluation). A thread of the
/// learner's updates that lost its core to such work would hold up all the others at the
/// update's next join, so that work must give way rather than share the cores fairly.

#include <sys/resource.h>
#include <unistd.h>

namespace ppos::concurrency {

/// Gives the calling thread the lowest priority of the normal class, nice 19 (on Linux, a
/// thread's own): beside threads of nice 0 it gets about 1.5% of a contended CPU, and all of
/// an idle one. Not SCHED_IDLE, which gives way to other processes' nice-19 work too and would
/// starve the evaluation that the training then waits for on a shared machine. Returns false
/// where refused (timing changes, numbers do not); lowering one's priority needs no privilege.
inline bool use_lowest_priority() {
  return setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 19) == 0;
}

}  // namespace ppos::concurrency
