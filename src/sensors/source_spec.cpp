#include "sensors/source_spec.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "imupose/core/error.hpp"

namespace imupose::sensors {

std::string SourceSpec::get(const std::string& name, const std::string& fallback) const {
  const auto it = params.find(name);
  return it == params.end() ? fallback : it->second;
}

double SourceSpec::get_double(const std::string& name, double fallback, double lo, double hi) const {
  const auto it = params.find(name);
  if (it == params.end()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || end == nullptr || *end != '\0' || !std::isfinite(v))
    fail(name, "'" + it->second + "' is not a number");
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << "value " << v << " out of range, expected " << lo << " .. " << hi;
    fail(name, os.str());
  }
  return v;
}

int SourceSpec::get_int(const std::string& name, int fallback, int lo, int hi) const {
  const double v = get_double(name, fallback, lo, hi);
  if (v != std::floor(v)) fail(name, "expected an integer, found " + get(name));
  return static_cast<int>(v);
}

void SourceSpec::fail(const std::string& param, const std::string& what) const {
  throw FormatError(origin + (param.empty() ? "" : "." + param) + ": " + what);
}

}  // namespace imupose::sensors
