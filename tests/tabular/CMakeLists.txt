# The tabular CSV format (src/io/csv_table) and the posetrain/posepredict tools built on it.
if(TARGET imupose_io)
  imupose_add_gtest(test_csv_table SOURCES test_csv_table.cpp LIBS imupose_io LABELS unit)
endif()
if(TARGET posetrain AND TARGET posepredict)
  imupose_add_gtest(test_tabular_tools SOURCES test_tabular_tools.cpp LIBS imupose_io LABELS unit)
  target_compile_definitions(test_tabular_tools PRIVATE POSETRAIN_EXE="$<TARGET_FILE:posetrain>"
                                                        POSEPREDICT_EXE="$<TARGET_FILE:posepredict>")
  add_dependencies(test_tabular_tools posetrain posepredict)
endif()
