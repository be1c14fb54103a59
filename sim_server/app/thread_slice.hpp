#pragma once
// A shorter scheduler slice for the calling thread under normal scheduling (SCHED_OTHER), so
// that it preempts the running task as soon as it wakes up. Linux's EEVDF scheduler (6.12 and
// later) lets a woken task take the CPU at once only when its virtual deadline, woken time +
// slice / weight, comes before the running task's; with the default slice (1.4 ms on the
// 2-core team machine: se.slice in /proc/PID/task/TID/sched) a sim thread waking every 1 ms for ~0.1 ms of work can wait
// behind a busy normal task of another process (a frame client decoding PNGs, a compiler) for
// up to that slice. A 0.1 ms slice puts its deadline first. It needs no privilege (no more CPU
// share: the weight, i.e. the nice value, is unchanged) and sched_setattr accepts
// [0.1 ms, 100 ms]; older kernels accept the call and ignore the value.
#include <cstdint>

#include "sim_server/util/result.hpp"

namespace tunesim::app {

// Ok, or an Error saying why not (the thread keeps the kernel's default slice).
Result<void> set_this_thread_slice_ns(int64_t slice_ns);

}  // namespace tunesim::app
