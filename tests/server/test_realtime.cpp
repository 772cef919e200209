// The `realtime` config key and apply_realtime(): what is parsed, what is refused, and what the daemon
// logs when the kernel grants or refuses the scheduling policy and the memory lock (system calls faked).
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <pwd.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>
#include <vector>

#include "imupose/core/error.hpp"
#include "server/config.hpp"
#include "server/huge_pages.hpp"
#include "server/realtime.hpp"
#include "support/huge_page_checks.hpp"

namespace {

using namespace imupose;
using namespace imupose::server;

std::string config_with(const std::string& realtime) {
  return "%YAML:1.0\n---\nmodel: m.imp\nsites: [a]\nsensors:\n  - { type: replay, site: a, path: x.csv }\n" +
         realtime;
}

RealtimeConfig parse(const std::string& realtime) {
  return parse_server_config(config_with(realtime), "/cfg/server.yaml").realtime;
}

std::string parse_error(const std::string& realtime) {
  try {
    (void)parse(realtime);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(RealtimeConfig, AbsentChangesNothing) {
  const RealtimeConfig c = parse("");
  EXPECT_EQ(c.policy, SchedPolicy::kUnchanged);
  EXPECT_FALSE(c.lock_memory);
  EXPECT_FALSE(c.requested());
}

TEST(RealtimeConfig, FifoWithPriorityAndLockedMemory) {
  const RealtimeConfig c = parse("realtime: { policy: fifo, priority: 20, lock_memory: 1 }\n");
  EXPECT_EQ(c.policy, SchedPolicy::kFifo);
  EXPECT_EQ(c.priority, 20);
  EXPECT_TRUE(c.lock_memory);
  EXPECT_TRUE(c.requested());
  EXPECT_EQ(parse("realtime: { policy: rr, priority: 99 }\n").policy, SchedPolicy::kRr);
  EXPECT_EQ(parse("realtime: { policy: other }\n").policy, SchedPolicy::kOther);
  EXPECT_TRUE(parse("realtime: { lock_memory: 1 }\n").requested());
  EXPECT_FALSE(c.huge_pages);
  const RealtimeConfig h = parse("realtime: { huge_pages: 1 }\n");
  EXPECT_TRUE(h.huge_pages);
  EXPECT_EQ(h.policy, SchedPolicy::kUnchanged);
  EXPECT_TRUE(h.requested());
}

TEST(RealtimeConfig, RefusesWhatTheKernelWouldRefuseOrMisread) {
  EXPECT_NE(parse_error("realtime: { policy: deadline, priority: 5 }\n")
                .find("server.yaml: realtime.policy: 'deadline'"),
            std::string::npos);
  EXPECT_NE(parse_error("realtime: { policy: fifo }\n").find("realtime.priority: missing"),
            std::string::npos);
  EXPECT_NE(parse_error("realtime: { policy: fifo, priority: 0 }\n").find("realtime.priority"),
            std::string::npos);
  EXPECT_NE(parse_error("realtime: { policy: fifo, priority: 100 }\n").find("realtime.priority"),
            std::string::npos);
  EXPECT_NE(parse_error("realtime: { policy: fifo, priority: 2.5 }\n").find("not a whole number"),
            std::string::npos);
  EXPECT_NE(parse_error("realtime: { policy: other, priority: 10 }\n").find("realtime.priority"),
            std::string::npos);
  EXPECT_NE(parse_error("realtime: { policy: fifo, priority: 10, lock: 1 }\n").find("realtime.lock"),
            std::string::npos);
  EXPECT_NE(parse_error("realtime: { huge_pages: maybe }\n").find("realtime.huge_pages"), std::string::npos);
  EXPECT_NE(parse_error("realtime: { huge_page: 1 }\n").find("did you mean 'huge_pages'"), std::string::npos);
}

struct Recorder {
  std::ostringstream text;
  std::shared_ptr<spdlog::logger> log =
      std::make_shared<spdlog::logger>("rt", std::make_shared<spdlog::sinks::ostream_sink_st>(text));
  int sched_calls = 0;
  int lock_calls = 0;
  std::string order;  // "h" huge pages, "l" lock, "s" scheduler, in call order
  SchedPolicy last_policy = SchedPolicy::kUnchanged;
  int last_priority = -1;
  RealtimeSyscalls syscalls(int sched_err, int lock_err, int huge_err = 0) {
    RealtimeSyscalls s;
    s.set_scheduler = [this, sched_err](SchedPolicy p, int prio) {
      ++sched_calls;
      order += "s";
      last_policy = p;
      last_priority = prio;
      return sched_err;
    };
    s.lock_all_memory = [this, lock_err] {
      ++lock_calls;
      order += "l";
      return lock_err;
    };
    s.use_huge_pages = [this, huge_err](std::size_t& bytes) {
      order += "h";
      bytes = huge_err == 0 ? std::size_t{34} << 20 : 0;
      return huge_err;
    };
    return s;
  }
};

TEST(ApplyRealtime, GrantedLogsThePolicyAndTheLock) {
  Recorder rec;
  RealtimeConfig c;
  c.policy = SchedPolicy::kFifo;
  c.priority = 20;
  c.lock_memory = true;
  const RealtimeOutcome out = apply_realtime(c, rec.syscalls(0, 0), *rec.log);
  EXPECT_TRUE(out.scheduled);
  EXPECT_TRUE(out.locked);
  EXPECT_EQ(rec.last_policy, SchedPolicy::kFifo);
  EXPECT_EQ(rec.last_priority, 20);
  EXPECT_NE(rec.text.str().find("realtime_scheduling policy=fifo priority=20"), std::string::npos);
  EXPECT_NE(rec.text.str().find("memory_locked"), std::string::npos);
}

TEST(ApplyRealtime, RefusedIsLoggedOnceWithTheReasonAndTheDaemonRunsOn) {
  Recorder rec;
  RealtimeConfig c;
  c.policy = SchedPolicy::kRr;
  c.priority = 10;
  c.lock_memory = true;
  const RealtimeOutcome out = apply_realtime(c, rec.syscalls(EPERM, ENOMEM), *rec.log);
  EXPECT_FALSE(out.scheduled);
  EXPECT_FALSE(out.locked);
  const std::string t = rec.text.str();
  EXPECT_NE(t.find("realtime_scheduling_not_permitted policy=rr priority=10"), std::string::npos) << t;
  EXPECT_NE(t.find(std::strerror(EPERM)), std::string::npos) << t;
  EXPECT_NE(t.find("LimitRTPRIO="), std::string::npos) << t;
  EXPECT_NE(t.find("memory_lock_failed"), std::string::npos) << t;
  EXPECT_NE(t.find("LimitMEMLOCK="), std::string::npos) << t;
  EXPECT_EQ(rec.sched_calls, 1);
  EXPECT_EQ(rec.lock_calls, 1);
}

// The memory work (collapse, then lock) is done before the thread turns real-time.
TEST(ApplyRealtime, HugePagesThenTheLockThenThePolicyAllLogged) {
  Recorder rec;
  RealtimeConfig c;
  c.huge_pages = true;
  c.lock_memory = true;
  c.policy = SchedPolicy::kFifo;
  c.priority = 20;
  const RealtimeOutcome out = apply_realtime(c, rec.syscalls(0, 0), *rec.log);
  EXPECT_EQ(rec.order, "hls");
  EXPECT_EQ(out.huge_page_bytes, std::size_t{34} << 20);
  EXPECT_NE(rec.text.str().find("huge_pages mib=34"), std::string::npos) << rec.text.str();

  Recorder refused;
  const RealtimeOutcome none = apply_realtime(c, refused.syscalls(0, 0, EINVAL), *refused.log);
  EXPECT_EQ(none.huge_page_bytes, 0U);
  EXPECT_TRUE(none.locked);  // the lock and the policy do not depend on it
  EXPECT_TRUE(none.scheduled);
  const std::string t = refused.text.str();
  EXPECT_NE(
      t.find("huge_pages_failed error=\"" + std::string(std::strerror(EINVAL)) + "\" running_without=1"),
      std::string::npos)
      << t;
  EXPECT_NE(t.find("transparent_hugepage/enabled"), std::string::npos) << t;
}

TEST(ApplyRealtime, NothingRequestedMakesNoCall) {
  Recorder rec;
  const RealtimeOutcome out = apply_realtime(RealtimeConfig{}, rec.syscalls(EPERM, EPERM), *rec.log);
  EXPECT_TRUE(out.scheduled);
  EXPECT_FALSE(out.locked);
  EXPECT_EQ(rec.sched_calls, 0);
  EXPECT_EQ(rec.lock_calls, 0);
  EXPECT_TRUE(rec.text.str().empty());
}

// With the real system calls. The policy is per thread: apply_realtime() moves the thread that calls it
// (the daemon's loop) and no other one. Needs the permission (root or a sufficient RLIMIT_RTPRIO).
TEST(RealtimeSystem, MovesTheCallingThreadOnly) {
  auto log = spdlog::default_logger()->clone("rt_system");
  RealtimeConfig c;
  c.policy = SchedPolicy::kFifo;
  c.priority = 7;
  RealtimeOutcome out;
  int policy = -1;
  sched_param param{};
  std::thread loop([&] {
    out = apply_realtime(c, RealtimeSyscalls::system(), *log);
    policy = ::sched_getscheduler(0);
    (void)::sched_getparam(0, &param);
  });
  loop.join();
  if (!out.scheduled) GTEST_SKIP() << "SCHED_FIFO not permitted here (no root, RLIMIT_RTPRIO < 7)";
  EXPECT_EQ(policy, SCHED_FIFO);
  EXPECT_EQ(param.sched_priority, 7);
  EXPECT_EQ(::sched_getscheduler(0), SCHED_OTHER);  // the thread that started it is untouched
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::string text, line;
  while (std::getline(in, line)) text += line + "\n";
  return text;
}

// kB of anonymous huge pages of this process.
long anon_huge_kb() {
  const std::string t = read_text("/proc/self/smaps_rollup");
  const auto at = t.find("AnonHugePages:");
  return at == std::string::npos ? -1 : std::stol(t.substr(at + 14));
}

// The real madvise calls on a 16 MiB block like a model's matrices: it ends up in huge pages.
TEST(RealtimeSystem, HugePagesBackTheHeap) {
  SKIP_WITHOUT_TRANSPARENT_HUGE_PAGES();                 // e.g. qemu-user: madvise() never reaches the kernel
  std::vector<double> model(std::size_t{2} << 20, 1.0);  // 16 MiB, touched
  const long before = anon_huge_kb();
  const HugePageOutcome h = back_with_huge_pages();
  if (h.bytes == 0 && h.error == EINVAL) GTEST_SKIP() << "no MADV_COLLAPSE (Linux < 6.1)";
  EXPECT_GE(h.bytes, std::size_t{14} << 20);  // the block less at most 2 MiB of alignment
  EXPECT_GE(anon_huge_kb() - before, 14 * 1024);
  EXPECT_EQ(model[model.size() / 2], 1.0);  // contents unchanged
}

// What the systemd unit relies on: without privileges, RLIMIT_RTPRIO (LimitRTPRIO=) permits exactly the
// priorities up to the limit. In a child that sets the limit to 10 (or keeps a lower hard limit it
// cannot raise: without CAP_SYS_RESOURCE) and then drops root if it has it, as systemd does for the
// unit: limit + 1 is refused and logged, the limit itself is granted (checked when the limit is >= 1).
// Exit code: 0 both checked, 10 only the refusal (limit 0), 2 root could not be dropped, else the step.
TEST(RealtimeSystem, RefusedAboveTheRtprioLimitAndGrantedUpToIt) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // The limit first: once unprivileged the child could not raise it.
    rlimit limit{10, 10};
    if (::setrlimit(RLIMIT_RTPRIO, &limit) != 0 && ::getrlimit(RLIMIT_RTPRIO, &limit) != 0) ::_exit(3);
    const int max_prio = static_cast<int>(std::min<rlim_t>(limit.rlim_max, 98));
    if (::geteuid() == 0) {
      const passwd* nobody = ::getpwnam("nobody");
      if (nobody == nullptr || ::setgid(nobody->pw_gid) != 0 || ::setuid(nobody->pw_uid) != 0) ::_exit(2);
    }
    std::ostringstream text;
    spdlog::logger log("rt_child", std::make_shared<spdlog::sinks::ostream_sink_st>(text));
    RealtimeConfig c;
    c.policy = SchedPolicy::kFifo;
    c.priority = max_prio + 1;
    if (apply_realtime(c, RealtimeSyscalls::system(), log).scheduled) ::_exit(4);
    const std::string refused =
        "realtime_scheduling_not_permitted policy=fifo priority=" + std::to_string(max_prio + 1);
    if (text.str().find(refused) == std::string::npos) ::_exit(5);
    if (::sched_getscheduler(0) != SCHED_OTHER) ::_exit(6);
    if (max_prio < 1) ::_exit(10);
    c.priority = max_prio;
    if (!apply_realtime(c, RealtimeSyscalls::system(), log).scheduled) ::_exit(7);
    sched_param p{};
    if (::sched_getscheduler(0) != SCHED_FIFO || ::sched_getparam(0, &p) != 0 || p.sched_priority != max_prio)
      ::_exit(8);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 2) GTEST_SKIP() << "cannot drop root to 'nobody' here";
  if (WEXITSTATUS(status) == 10) {
    std::cout << "note: RLIMIT_RTPRIO is 0 and cannot be raised here: only the refusal was checked\n";
    return;
  }
  EXPECT_EQ(WEXITSTATUS(status), 0) << "failed at step " << WEXITSTATUS(status);
}

}  // namespace
