# The tabular tools as processes: posetrain --csv and posepredict on CSV files.
imupose_add_gtest(test_tabular_tools SOURCES test_tabular_tools.cpp LIBS imupose::io LABELS unit)
target_compile_definitions(test_tabular_tools PRIVATE POSETRAIN_EXE="$<TARGET_FILE:posetrain>"
                                                      POSEPREDICT_EXE="$<TARGET_FILE:posepredict>")
add_dependencies(test_tabular_tools posetrain posepredict)

# Every shipped example config passes poseserver --check-config and keeps poses on this host.
add_test(NAME apps_example_configs
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/check_example_configs.sh" "${PROJECT_SOURCE_DIR}"
                 ${CMAKE_CROSSCOMPILING_EMULATOR} "$<TARGET_FILE:poseserver>")
set_tests_properties(apps_example_configs PROPERTIES LABELS "unit")
