if(TARGET imupose_eval)
  imupose_add_gtest(test_study SOURCES test_study.cpp LIBS imupose_eval imupose_report LABELS unit)
endif()
if(TARGET imupose_eval_data)
  imupose_add_gtest(test_study_data SOURCES test_study_data.cpp LIBS imupose_eval_data imupose_eval imupose_report
                    LABELS data)
endif()
