// Sensor inputs by type. The daemon does not know the input libraries: the executable composes the
// factories it links (the server's built-in ones, the HID input's) into one SourceFactories map and
// injects it. Factories validate their params and construct without opening any device (so
// --check-config can run them); they throw FormatError naming "<config file>: sensors[i].<key>".
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>

#include "sensors/clock.hpp"
#include "sensors/sensor_source.hpp"
#include "sensors/source_spec.hpp"

namespace imupose::sensors {

using SourceFactory =
    std::function<std::unique_ptr<SensorSource>(const SourceSpec& spec, const Clock& clock)>;
/// Factory by type name ("rvc_tty", "hid", ...); sorted, so messages list the types in order.
using SourceFactories = std::map<std::string, SourceFactory>;

/// Builds the source of `spec` with the factory of spec.type; an unknown type → FormatError
/// "<origin>.type: unknown sensor type 'x' (known: a, b, ...)".
std::unique_ptr<SensorSource> make_source(const SourceSpec& spec, const SourceFactories& factories,
                                          const Clock& clock);

}  // namespace imupose::sensors
