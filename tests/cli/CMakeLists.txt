imupose_add_gtest(test_cli SOURCES test_numeric_option.cpp LIBS imupose::cli LABELS unit)
