if(TARGET imupose_report)
  imupose_add_gtest(test_report SOURCES test_report.cpp LIBS imupose_report LABELS unit)
endif()
