#include "sim_server/app/thread_slice.hpp"

#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace tunesim::app {
namespace {
// struct sched_attr of <linux/sched/types.h> (glibc 2.36 has no wrapper).
struct SchedAttr {
  uint32_t size;
  uint32_t sched_policy;
  uint64_t sched_flags;
  int32_t sched_nice;
  uint32_t sched_priority;
  uint64_t sched_runtime;  // SCHED_OTHER / SCHED_BATCH: the requested slice, ns
  uint64_t sched_deadline;
  uint64_t sched_period;
};
}  // namespace

Result<void> set_this_thread_slice_ns(int64_t slice_ns) {
  SchedAttr a{};
  if (syscall(SYS_sched_getattr, 0, &a, sizeof a, 0) != 0)
    return error(std::string("sched_getattr: ") + std::strerror(errno));
  if (a.sched_policy != SCHED_OTHER) return error("the thread is not under normal scheduling");
  a.size = sizeof a;
  a.sched_flags = 0;
  a.sched_runtime = static_cast<uint64_t>(slice_ns);
  if (syscall(SYS_sched_setattr, 0, &a, 0) != 0)
    return Error{std::string("sched_setattr: ") + std::strerror(errno), "slice_ns", std::to_string(slice_ns),
                 "[100000, 100000000]"};
  return {};
}

}  // namespace tunesim::app
