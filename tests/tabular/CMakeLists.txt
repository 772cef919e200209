# The tabular CSV format (src/io/csv_table) and the posetrain/posepredict tools built on it.
if(TARGET imupose_io)
  imupose_add_gtest(test_csv_table SOURCES test_csv_table.cpp LIBS imupose_io LABELS unit)
endif()
