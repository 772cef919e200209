#include "sensors/hid/hid_source_factory.hpp"

#include "imupose/core/error.hpp"
#include "sensors/hid/hid_source.hpp"

namespace imupose::sensors::hid {

std::unique_ptr<SensorSource> make_hid_source(const SourceSpec& spec, const Clock& clock) {
  HidSourceConfig c = hid_config_from_params(spec.params, spec.site_indices, spec.origin);
  c.clock = &clock;
  try {
    return std::make_unique<HidSource>(std::move(c));
  } catch (const InvalidArgument& e) {
    spec.fail("", e.what());
  }
}

SourceFactories hid_source_factories() {
  return {{"hid", make_hid_source}};
}

}  // namespace imupose::sensors::hid
