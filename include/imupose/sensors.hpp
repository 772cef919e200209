// imupose/sensors: device parsers: BNO08x UART-RVC, HID report descriptors, the body-hub report (bytes in,
// samples out, never throw).
#pragma once

#include "imupose/sensors/hid_descriptor.hpp"
#include "imupose/sensors/hid_orientation.hpp"
#include "imupose/sensors/hub_report.hpp"
#include "imupose/sensors/rvc_parser.hpp"
#include "imupose/sensors/site_sample.hpp"
