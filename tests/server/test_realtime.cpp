// The `realtime` config key and apply_realtime(): what is parsed, what is refused, and what the daemon
// logs when the kernel grants or refuses the scheduling policy and the memory lock (system calls faked).
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <sstream>

#include "imupose/core/error.hpp"
#include "server/config.hpp"
#include "server/realtime.hpp"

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
}

struct Recorder {
  std::ostringstream text;
  std::shared_ptr<spdlog::logger> log =
      std::make_shared<spdlog::logger>("rt", std::make_shared<spdlog::sinks::ostream_sink_st>(text));
  int sched_calls = 0;
  int lock_calls = 0;
  SchedPolicy last_policy = SchedPolicy::kUnchanged;
  int last_priority = -1;
  RealtimeSyscalls syscalls(int sched_err, int lock_err) {
    RealtimeSyscalls s;
    s.set_scheduler = [this, sched_err](SchedPolicy p, int prio) {
      ++sched_calls;
      last_policy = p;
      last_priority = prio;
      return sched_err;
    };
    s.lock_all_memory = [this, lock_err] {
      ++lock_calls;
      return lock_err;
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

TEST(ApplyRealtime, NothingRequestedMakesNoCall) {
  Recorder rec;
  const RealtimeOutcome out = apply_realtime(RealtimeConfig{}, rec.syscalls(EPERM, EPERM), *rec.log);
  EXPECT_TRUE(out.scheduled);
  EXPECT_FALSE(out.locked);
  EXPECT_EQ(rec.sched_calls, 0);
  EXPECT_EQ(rec.lock_calls, 0);
  EXPECT_TRUE(rec.text.str().empty());
}

}  // namespace
