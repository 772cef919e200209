imupose_add_gtest(test_report SOURCES test_report.cpp LIBS imupose::report LABELS unit)
