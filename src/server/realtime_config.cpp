#include "realtime_config.hpp"

#include <cmath>

namespace imupose::server {

RealtimeConfig parse_realtime_config(const io::YamlNode& node, io::YamlReader& r) {
  RealtimeConfig c;
  if (!r.map(node, "realtime")) return c;
  r.check_keys(node, "realtime", {"policy", "priority", "lock_memory", "huge_pages"});
  const std::string policy = r.string(node["policy"], "realtime.policy").value_or("unchanged");
  if (policy == "fifo") {
    c.policy = SchedPolicy::kFifo;
  } else if (policy == "rr") {
    c.policy = SchedPolicy::kRr;
  } else if (policy == "other") {
    c.policy = SchedPolicy::kOther;
  } else if (policy != "unchanged") {
    r.fail("realtime.policy", "'" + policy + "', expected fifo, rr, other or unchanged");
  }
  const bool rt = c.policy == SchedPolicy::kFifo || c.policy == SchedPolicy::kRr;
  const double prio = r.number(node["priority"], "realtime.priority", io::YamlReader::Need::kOptional,
                               rt ? 1.0 : 0.0, rt ? 99.0 : 0.0)
                          .value_or(rt ? -1.0 : 0.0);
  if (rt && prio < 0) r.fail("realtime.priority", "missing (required with policy fifo or rr: 1..99)");
  if (prio != std::floor(prio)) r.fail("realtime.priority", "not a whole number");
  c.priority = static_cast<int>(prio);
  c.lock_memory = r.boolean(node["lock_memory"], "realtime.lock_memory").value_or(false);
  c.huge_pages = r.boolean(node["huge_pages"], "realtime.huge_pages").value_or(false);
  return c;
}

}  // namespace imupose::server
