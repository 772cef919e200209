imupose_add_gtest(test_cli SOURCES test_batch_memory.cpp test_numeric_option.cpp LIBS imupose::cli LABELS unit)
