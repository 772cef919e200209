#include "sensors/source_factory.hpp"

namespace imupose::sensors {

std::unique_ptr<SensorSource> make_source(const SourceSpec& spec, const SourceFactories& factories,
                                          const Clock& clock) {
  const auto it = factories.find(spec.type);
  if (it == factories.end() || !it->second) {
    std::string known;
    for (const auto& [type, factory] : factories)
      if (factory) known += (known.empty() ? "" : ", ") + type;
    spec.fail("type", "unknown sensor type '" + spec.type + "' (known: " + known + ")");
  }
  return it->second(spec, clock);
}

}  // namespace imupose::sensors
