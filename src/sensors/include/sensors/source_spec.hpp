// What a sensor input's factory gets from the daemon's config: one entry of `sensors:` with its sites
// resolved to their global indices and its remaining keys as text. Neutral on purpose: the server's
// config produces it, and every input library (RVC/replay here, HID in sensors/hid) consumes it without
// knowing the server.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace imupose::sensors {

struct SourceSpec {
  std::string type;                ///< selects the factory (source_factory.hpp)
  std::vector<std::string> sites;  ///< "site: x" or "sites: [a, b]" (hubs, replay logs)
  std::vector<int> site_indices;   ///< global index of sites[k] (what SiteSample::site must carry)
  std::size_t site_count = 0;      ///< configured body sites: global indices are 0 .. site_count-1
  /// The remaining scalar keys as text (nested maps flattened with '.'); the factory validates them.
  std::map<std::string, std::string> params;
  std::string origin;  ///< "<config file>: sensors[i]", the prefix of every message about this entry

  /// A param, or `fallback` when absent.
  [[nodiscard]] std::string get(const std::string& name, const std::string& fallback = "") const;
  [[nodiscard]] bool has(const std::string& name) const { return params.count(name) != 0; }
  /// Numeric params; throw FormatError naming "<origin>.<name>" when not a number or out of [lo, hi].
  [[nodiscard]] double get_double(const std::string& name, double fallback, double lo, double hi) const;
  [[nodiscard]] int get_int(const std::string& name, int fallback, int lo, int hi) const;
  /// Throws FormatError "<origin>.<param>: <what>" ("<origin>: <what>" when `param` is empty).
  [[noreturn]] void fail(const std::string& param, const std::string& what) const;
};

}  // namespace imupose::sensors
