// The sensor inputs the server library builds in: rvc_tty (termios tty, pty or FIFO), rvc_serial
// (libserialport), replay (sensor log CSV) and lcm_log (sensor_frame_t from an LCM log). ServerOptions
// starts with these; an executable that links more inputs (e.g. the HID input) merges their factories.
#pragma once

#include "sensors/source_factory.hpp"

namespace imupose::server {

/// {"lcm_log", "replay", "rvc_serial", "rvc_tty"} → their factories.
sensors::SourceFactories builtin_source_factories();

}  // namespace imupose::server
