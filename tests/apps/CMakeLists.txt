# The tabular tools as processes: posetrain --csv and posepredict on CSV files.
imupose_add_gtest(test_tabular_tools SOURCES test_tabular_tools.cpp LIBS imupose::io LABELS unit)
target_compile_definitions(test_tabular_tools PRIVATE POSETRAIN_EXE="$<TARGET_FILE:posetrain>"
                                                      POSEPREDICT_EXE="$<TARGET_FILE:posepredict>")
add_dependencies(test_tabular_tools posetrain posepredict)
# posetrain refusing degenerate training data before any work (processes, no timing).
imupose_add_gtest(test_posetrain_data SOURCES test_posetrain_data.cpp LABELS unit)
target_compile_definitions(test_posetrain_data PRIVATE POSETRAIN_EXE="$<TARGET_FILE:posetrain>")
add_dependencies(test_posetrain_data posetrain)
