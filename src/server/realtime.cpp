#include "server/realtime.hpp"

#include "server/huge_pages.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstring>

namespace imupose::server {

const char* sched_policy_name(SchedPolicy p) noexcept {
  switch (p) {
    case SchedPolicy::kOther:
      return "other";
    case SchedPolicy::kFifo:
      return "fifo";
    case SchedPolicy::kRr:
      return "rr";
    case SchedPolicy::kUnchanged:
      break;
  }
  return "unchanged";
}

RealtimeSyscalls RealtimeSyscalls::system() {
  RealtimeSyscalls s;
  s.set_scheduler = [](SchedPolicy policy, int priority) {
    const int native = policy == SchedPolicy::kFifo ? SCHED_FIFO
                       : policy == SchedPolicy::kRr ? SCHED_RR
                                                    : SCHED_OTHER;
    sched_param param{};
    param.sched_priority = priority;
    return ::sched_setscheduler(0, native, &param) == 0 ? 0 : errno;
  };
  s.lock_all_memory = [] { return ::mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? 0 : errno; };
  s.use_huge_pages = [](std::size_t& bytes) {
    const HugePageOutcome h = back_with_huge_pages();
    bytes = h.bytes;
    return h.bytes > 0 ? 0 : (h.error != 0 ? h.error : ENOMEM);
  };
  return s;
}

RealtimeOutcome apply_realtime(const RealtimeConfig& cfg, const RealtimeSyscalls& sys, spdlog::logger& log) {
  RealtimeOutcome out;
  out.scheduled = true;
  // Memory first: collapsing and locking are start-up work that should not run at real-time priority.
  if (cfg.huge_pages) {
    std::size_t bytes = 0;
    const int err = sys.use_huge_pages(bytes);
    if (err == 0) {
      out.huge_page_bytes = bytes;
      log.info("huge_pages mib={}", bytes >> 20);
    } else {
      log.warn(
          "huge_pages_failed error=\"{}\" running_without=1 "
          "hint=\"needs Linux >= 6.1 (MADV_COLLAPSE) and /sys/kernel/mm/transparent_hugepage/enabled "
          "madvise or always\"",
          std::strerror(err));
    }
  }
  if (cfg.lock_memory) {
    const int err = sys.lock_all_memory();
    out.locked = err == 0;
    if (out.locked) {
      log.info("memory_locked current=1 future=1");
    } else {
      log.warn(
          "memory_lock_failed error=\"{}\" running_without=1 "
          "hint=\"the systemd unit grants it with LimitMEMLOCK=; elsewhere ulimit -l or CAP_IPC_LOCK\"",
          std::strerror(err));
    }
  }
  if (cfg.policy != SchedPolicy::kUnchanged) {
    const int err = sys.set_scheduler(cfg.policy, cfg.priority);
    out.scheduled = err == 0;
    if (out.scheduled) {
      log.info("realtime_scheduling policy={} priority={}", sched_policy_name(cfg.policy), cfg.priority);
    } else {
      log.warn(
          "realtime_scheduling_not_permitted policy={} priority={} error=\"{}\" running_without=1 "
          "hint=\"the systemd unit grants it with LimitRTPRIO=; elsewhere ulimit -r or CAP_SYS_NICE\"",
          sched_policy_name(cfg.policy), cfg.priority, std::strerror(err));
    }
  }
  return out;
}

}  // namespace imupose::server
