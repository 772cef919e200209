imupose_add_gtest(test_study SOURCES test_calibration.cpp test_position_errors.cpp test_study.cpp LIBS imupose::eval imupose::report LABELS unit)
imupose_add_gtest(test_study_data SOURCES test_study_data.cpp LIBS imupose::eval imupose::report LABELS data)
