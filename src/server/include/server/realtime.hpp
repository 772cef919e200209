// Real-time scheduling of poseserver's loop thread and locked memory (config key `realtime`).
//
// On a wearable the daemon shares two or four cores with recorders and viewers; under the default
// time-sharing policy a busy neighbour delays a frame by whole scheduler slices (milliseconds). A
// SCHED_FIFO/SCHED_RR priority lets the loop pre-empt them as soon as a packet arrives, and locked
// memory keeps page faults (swap, reclaimed file pages) off the per-frame path; huge pages keep the
// model's memory in few TLB entries (huge_pages.hpp). None needs root:
// the systemd unit grants them through LimitRTPRIO= and LimitMEMLOCK=. When the kernel refuses, the
// daemon logs it once and runs on without (the poses are the same, only later under load).
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace spdlog {
class logger;
}

namespace imupose::server {

enum class SchedPolicy { kUnchanged, kOther, kFifo, kRr };

struct RealtimeConfig {
  SchedPolicy policy = SchedPolicy::kUnchanged;  ///< kUnchanged: leave the inherited scheduling alone
  int priority = 0;                              ///< 1..99 for fifo/rr; 0 for other
  bool lock_memory = false;                      ///< mlockall(current | future) after start-up
  bool huge_pages = false;  ///< anonymous memory in transparent huge pages (huge_pages.hpp)

  /// true when anything is requested (a policy, locked memory or huge pages).
  [[nodiscard]] bool requested() const noexcept {
    return policy != SchedPolicy::kUnchanged || lock_memory || huge_pages;
  }
};

/// "fifo", "rr", "other", or "unchanged".
const char* sched_policy_name(SchedPolicy p) noexcept;

/// The system calls apply_realtime() makes; tests replace them. Each returns 0 or an errno value.
struct RealtimeSyscalls {
  std::function<int(SchedPolicy policy, int priority)> set_scheduler;  ///< the calling thread
  std::function<int()> lock_all_memory;                                ///< current and future pages
  /// Returns 0 and the bytes now in huge pages, or an errno value when none could be.
  std::function<int(std::size_t& bytes)> use_huge_pages;
  /// sched_setscheduler(0, ...), mlockall(MCL_CURRENT | MCL_FUTURE) and back_with_huge_pages().
  static RealtimeSyscalls system();
};

struct RealtimeOutcome {
  bool scheduled = false;           ///< the policy is in effect (also true when none was requested)
  bool locked = false;              ///< memory is locked
  std::size_t huge_page_bytes = 0;  ///< anonymous memory backed by huge pages
};

/// Applies `cfg` to the calling thread (and the process's memory) and logs one line per part:
/// `realtime_scheduling policy=fifo priority=20`, `huge_pages mib=...`, `memory_locked`, or on refusal
/// `realtime_scheduling_not_permitted ... running_without=1` / `huge_pages_failed ...` /
/// `memory_lock_failed ...` with the errno text and what grants it. Order: huge pages, the lock
/// (collapsing locked pages is not guaranteed), then the policy. Never throws.
RealtimeOutcome apply_realtime(const RealtimeConfig& cfg, const RealtimeSyscalls& sys, spdlog::logger& log);

}  // namespace imupose::server
