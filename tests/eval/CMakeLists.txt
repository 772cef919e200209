if(TARGET imupose_eval)
  imupose_add_gtest(test_study SOURCES test_study.cpp LIBS imupose_eval imupose_report LABELS unit)
endif()
