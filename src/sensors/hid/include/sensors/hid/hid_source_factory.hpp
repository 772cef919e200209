// The "hid" sensor input type: builds a HidSource from a config entry. The executable that links the
// HID input (poseserver with imupose_hid, its test variant with imupose_hid_fake) adds
// hid_source_factories() to the factories it injects into the server.
//
// Config entry (docs/hid-hub-report.md, "Host configuration"):
//   - { type: hid, site: left_forearm, vid: 0x045e, pid: 0x0b12, serial: "A1", report_interval_ms: 10 }
//   - { type: hid, kind: hub, sites: [pelvis, left_forearm, right_forearm, head], vid: 0x1209, pid: 0x0001 }
#pragma once

#include <memory>

#include "sensors/clock.hpp"
#include "sensors/sensor_source.hpp"
#include "sensors/source_factory.hpp"
#include "sensors/source_spec.hpp"

namespace imupose::sensors::hid {

/// Validates the entry (hid_config_from_params) and constructs the source without opening it. Throws
/// FormatError "<origin>...: ..." on a bad entry.
std::unique_ptr<SensorSource> make_hid_source(const SourceSpec& spec, const Clock& clock);

/// {"hid": make_hid_source}, to merge into the injected factories.
SourceFactories hid_source_factories();

}  // namespace imupose::sensors::hid
