imupose_add_gtest(test_io SOURCES test_body_model_yaml.cpp test_body_skeleton_file.cpp test_csv_table.cpp
                  test_manifest.cpp test_message_text.cpp test_noise_yaml.cpp test_output_set.cpp
                  test_sensor_log.cpp test_yaml_reader.cpp LIBS imupose::io LABELS unit)
