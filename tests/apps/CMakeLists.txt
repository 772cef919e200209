# The tabular tools as processes: posetrain --csv and posepredict on CSV files.
imupose_add_gtest(test_tabular_tools SOURCES test_tabular_tools.cpp LIBS imupose::io LABELS unit)
target_compile_definitions(test_tabular_tools PRIVATE POSETRAIN_EXE="$<TARGET_FILE:posetrain>"
                                                      POSEPREDICT_EXE="$<TARGET_FILE:posepredict>")
add_dependencies(test_tabular_tools posetrain posepredict)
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
