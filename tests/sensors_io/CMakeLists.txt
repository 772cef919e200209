# Tests of the sensor-side support code in src/io (sensor log, manifests, noise YAML, dataset builder)
# and data tests on the real recordings (label "data"; they skip when IMUPOSE_DATA_ROOT is absent).
if(TARGET imupose_io)
  imupose_add_gtest(test_sensors_io SOURCES test_sensor_log.cpp test_manifest.cpp test_noise_yaml.cpp
                    LIBS imupose_io LABELS unit)
  imupose_add_gtest(test_sensors_data SOURCES test_sensors_data.cpp LIBS imupose_io LABELS data)
  if(TARGET posesynth)
    add_dependencies(test_sensors_data posesynth)  # the end-to-end test runs the tool
    target_compile_definitions(test_sensors_data PRIVATE IMUPOSE_POSESYNTH="$<TARGET_FILE:posesynth>")
  endif()
endif()
