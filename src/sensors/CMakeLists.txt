# imupose_sensors: the daemon's sensor sources and their byte-stream transports (termios tty,
# libserialport), RVC and replay inputs.
imupose_add_support_library(sensors
  SOURCES replay_source.cpp rvc_source.cpp serial_low_latency.cpp serial_port_stream.cpp source_factory.cpp
          source_spec.cpp tty_stream.cpp
  PUBLIC imupose::io imupose::lcmtypes
  PRIVATE Libserialport::Libserialport)
