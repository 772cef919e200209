# Transports on openpty pairs and FIFOs (libserialport cannot open ptys: its error paths only), replay
# and its loaders, and the HID input against the fake hidapi (imupose_hid_fake) and the real
# hidapi-hidraw (error paths).
imupose_add_gtest(test_transports SOURCES test_transports.cpp LIBS imupose::sensors util LABELS unit)
imupose_add_gtest(test_serial_low_latency SOURCES test_serial_low_latency.cpp LIBS imupose::sensors util
                  LABELS unit)
imupose_add_gtest(test_replay_source SOURCES test_replay_source.cpp LIBS imupose::sensors LABELS unit)
imupose_add_gtest(test_hid_source SOURCES hid/test_hid_source.cpp LIBS imupose::hid_fake LABELS unit)
imupose_add_gtest(test_hid_real SOURCES hid/test_hid_real.cpp LIBS imupose::hid LABELS unit)
