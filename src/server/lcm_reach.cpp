#include "server/lcm_reach.hpp"

#include <cctype>

namespace imupose::server {

int lcm_multicast_ttl(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return -1;
  const auto q = url.find('?');
  if (q == std::string::npos) return 0;
  // Options are key=value pairs separated by '&'.
  std::size_t pos = q + 1;
  while (pos <= url.size()) {
    const auto amp = url.find('&', pos);
    const std::string opt = url.substr(pos, amp == std::string::npos ? std::string::npos : amp - pos);
    if (opt.rfind("ttl=", 0) == 0) {
      const std::string v = opt.substr(4);
      if (v.empty() || v.size() > 3) return -1;
      for (const char ch : v)
        if (std::isdigit(static_cast<unsigned char>(ch)) == 0) return -1;
      return std::stoi(v);
    }
    if (amp == std::string::npos) break;
    pos = amp + 1;
  }
  return 0;
}

std::string lcm_reach_warning(const std::string& url) {
  const int ttl = lcm_multicast_ttl(url);
  if (ttl < 1) return {};
  return "lcm.url '" + url + "' has ttl=" + std::to_string(ttl) +
         ": poses (health data) leave this host, unencrypted and unauthenticated, to every machine " +
         (ttl == 1 ? "on the local network" : "within " + std::to_string(ttl) + " router hops") +
         " that joins the group; use ttl=0 and reach other machines through an SSH tunnel or an "
         "authenticated viewer (docs/poseserver.md, \"Security and privacy\")";
}

}  // namespace imupose::server
