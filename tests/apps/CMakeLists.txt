# The tabular tools as processes: posetrain --csv and posepredict on CSV files.
imupose_add_gtest(test_tabular_tools SOURCES test_tabular_tools.cpp LIBS imupose::io LABELS unit)
target_compile_definitions(test_tabular_tools PRIVATE POSETRAIN_EXE="$<TARGET_FILE:posetrain>"
                                                      POSEPREDICT_EXE="$<TARGET_FILE:posepredict>")
add_dependencies(test_tabular_tools posetrain posepredict)

# Bad inputs and every numeric option's range, through the tools' processes.
set(imupose_tool_exes POSETRAIN_EXE="$<TARGET_FILE:posetrain>" POSEPREDICT_EXE="$<TARGET_FILE:posepredict>"
    POSESYNTH_EXE="$<TARGET_FILE:posesynth>" POSEEVAL_EXE="$<TARGET_FILE:poseeval>"
    POSESUB_EXE="$<TARGET_FILE:posesub>" POSESERVER_EXE="$<TARGET_FILE:poseserver>"
    POSEVIEW_EXE="$<TARGET_FILE:poseview>" POSEEXPORT_EXE="$<TARGET_FILE:poseexport>"
    IMUPOSE_VERSION="${PROJECT_VERSION}")
imupose_add_gtest(test_tool_inputs SOURCES test_tool_inputs.cpp LIBS imupose::io LABELS unit)
imupose_add_gtest(test_numeric_option_bounds SOURCES test_numeric_option_bounds.cpp LABELS unit)
foreach(t test_tool_inputs test_numeric_option_bounds)
  target_compile_definitions(${t} PRIVATE ${imupose_tool_exes})
  add_dependencies(${t} posetrain posepredict posesynth poseeval posesub poseserver poseview poseexport)
endforeach()
imupose_add_gtest(test_posesub SOURCES test_posesub.cpp LIBS imupose::lcmtypes LABELS unit)
target_compile_definitions(test_posesub PRIVATE POSESUB_EXE="$<TARGET_FILE:posesub>")
add_dependencies(test_posesub posesub)
# posetrain refusing degenerate training data before any work (processes, no timing).
imupose_add_gtest(test_posetrain_data SOURCES test_posetrain_data.cpp LABELS unit)
target_compile_definitions(test_posetrain_data PRIVATE POSETRAIN_EXE="$<TARGET_FILE:posetrain>")
add_dependencies(test_posetrain_data posetrain)
# posepredict --bvh on the demo model: the BVH reads back to the angles and joint positions.
imupose_add_gtest(test_bvh_export SOURCES test_bvh_export.cpp LIBS imupose::io LABELS unit)
target_compile_definitions(test_bvh_export PRIVATE POSEPREDICT_EXE="$<TARGET_FILE:posepredict>")
add_dependencies(test_bvh_export posepredict)
# poseexport on an LCM log written like lcm-logger records poseserver.
imupose_add_gtest(test_poseexport SOURCES test_poseexport.cpp LIBS imupose::server imupose::io LABELS unit)
target_compile_definitions(test_poseexport PRIVATE POSEEXPORT_EXE="$<TARGET_FILE:poseexport>")
add_dependencies(test_poseexport poseexport)
# The independent checks in the peer venv (scripts/peer-venv installs it; needs PyPI on first use):
# bvhio reads the exported BVH to the library's joint positions, and the Python LCM example computes
# them from skeleton_t + pose_t.
add_test(NAME peer_bvh_positions
         COMMAND bash "${PROJECT_SOURCE_DIR}/tests/peer/run_body_checks.sh" bvh "$<TARGET_FILE:test_bvh_export>")
add_test(NAME python_body_positions
         COMMAND bash "${PROJECT_SOURCE_DIR}/tests/peer/run_body_checks.sh" lcm "$<TARGET_FILE:test_poseexport>"
                 "${IMUPOSE_LCMTYPES_PYTHON_DIR}")
set_tests_properties(peer_bvh_positions python_body_positions PROPERTIES LABELS peer TIMEOUT 900
                     ENVIRONMENT "${IMUPOSE_TEST_ENV}")
# Every shipped example config passes poseserver --check-config and keeps poses on this host.
add_test(NAME apps_example_configs
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/check_example_configs.sh" "${PROJECT_SOURCE_DIR}"
                 ${CMAKE_CROSSCOMPILING_EMULATOR} "$<TARGET_FILE:poseserver>")
set_tests_properties(apps_example_configs PROPERTIES LABELS "unit")
