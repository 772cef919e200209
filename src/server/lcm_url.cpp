#include "server/lcm_url.hpp"

#include <cstdlib>
#include <map>
#include <set>
#include <vector>

namespace imupose::server {

namespace {

/// Part of the URL for a message: at most 60 characters.
std::string shown(const std::string& text) {
  return text.size() <= 60 ? text : text.substr(0, 60) + "...";
}

/// `text` as a whole number in [lo, hi], or -1 when it is not one.
long long whole_number(const std::string& text, long long lo, long long hi) {
  if (text.empty() || text.size() > 12 || text.find_first_not_of("0123456789") != std::string::npos)
    return -1;
  const long long v = std::strtoll(text.c_str(), nullptr, 10);
  return v >= lo && v <= hi ? v : -1;
}

/// "a.b.c.d" with each part 0 .. 255; the first part in `first_lo .. first_hi`.
bool ipv4(const std::string& text, int first_lo, int first_hi) {
  std::vector<long long> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = text.find('.', start);
    parts.push_back(whole_number(text.substr(start, dot - start), 0, 255));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (parts.size() != 4) return false;
  for (long long p : parts)
    if (p < 0) return false;
  return parts[0] >= first_lo && parts[0] <= first_hi;
}

/// "host:port" (udpm: a multicast address); "" when fine.
std::string network_problem(const std::string& provider, const std::string& network) {
  const std::size_t colon = network.rfind(':');
  if (colon == std::string::npos) return "network '" + shown(network) + "': expected address:port";
  if (whole_number(network.substr(colon + 1), 1, 65535) < 0)
    return "port '" + shown(network.substr(colon + 1)) + "' out of range, expected 1 .. 65535";
  const std::string host = network.substr(0, colon);
  if (provider == "tcpq") return host.empty() ? "network '" + shown(network) + "': empty host" : "";
  if (!ipv4(host, 224, 239))
    return "address '" + shown(host) + "': expected a multicast IPv4 address 224.0.0.0 .. 239.255.255.255";
  return "";
}

}  // namespace

std::string lcm_url_problem(const std::string& url) {
  if (url.size() > 1024) return "longer than 1024 characters, not an LCM URL";
  const std::size_t sep = url.find("://");
  if (sep == std::string::npos)
    return "'" + shown(url) + "' is not an LCM URL (expected provider://network?options)";
  const std::string provider = url.substr(0, sep);
  const std::set<std::string> providers{"udpm", "mpudpm", "memq", "file", "tcpq"};
  if (providers.count(provider) == 0)
    return "unknown provider '" + shown(provider) + "' (expected udpm, mpudpm, memq, file or tcpq)";
  const std::string rest = url.substr(sep + 3);
  const std::size_t q = rest.find('?');
  const std::string network = rest.substr(0, q);
  std::map<std::string, std::string> options;
  if (q != std::string::npos) {
    std::size_t start = q + 1;
    while (start <= rest.size()) {
      const std::size_t amp = rest.find('&', start);
      const std::string kv = rest.substr(start, amp - start);
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) return "option '" + shown(kv) + "': expected name=value";
      options[kv.substr(0, eq)] = kv.substr(eq + 1);
      if (amp == std::string::npos) break;
      start = amp + 1;
    }
  }
  const auto only = [&](const std::set<std::string>& allowed) -> std::string {
    for (const auto& kv : options)
      if (allowed.count(kv.first) == 0)
        return "option '" + shown(kv.first) + "' is not known to the " + provider + " provider";
    return "";
  };
  if (provider == "udpm" || provider == "mpudpm") {
    if (!network.empty()) {
      const std::string p = network_problem("udpm", network);
      if (!p.empty()) return p;
    }
    if (provider == "mpudpm") return "";
    if (const std::string p = only({"ttl", "recv_buf_size"}); !p.empty()) return p;
    if (options.count("ttl") != 0 && whole_number(options["ttl"], 0, 255) < 0)
      return "ttl '" + shown(options["ttl"]) + "' out of range, expected 0 .. 255";
    if (options.count("recv_buf_size") != 0 && whole_number(options["recv_buf_size"], 1, 2147483647) < 0)
      return "recv_buf_size '" + shown(options["recv_buf_size"]) + "' out of range, expected 1 .. 2147483647";
    return "";
  }
  if (provider == "memq") {
    if (!network.empty()) return "memq:// takes no network, found '" + shown(network) + "'";
    return only({});
  }
  if (provider == "file") {
    if (network.empty()) return "file:// needs a log file path";
    if (const std::string p = only({"mode", "speed", "start_timestamp"}); !p.empty()) return p;
    if (options.count("mode") != 0 && options["mode"] != "r" && options["mode"] != "w" &&
        options["mode"] != "a")
      return "mode '" + shown(options["mode"]) + "', expected r, w or a";
    return "";
  }
  // tcpq
  if (network.empty()) return "";
  return network_problem("tcpq", network);
}

}  // namespace imupose::server
