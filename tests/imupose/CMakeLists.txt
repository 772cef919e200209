# The header library's tests, one program per header (Eigen and the fakes' header-only descriptor
# builder only: they build without the support libraries).
set(imupose_header_tests
  core/test_angles core/test_orientation core/test_random core/test_standardizer
  learn/test_activity_window learn/test_baselines learn/test_bfgs_minimizer learn/test_cg_minimizer learn/test_estimator
  learn/test_gp_likelihood learn/test_gp_model learn/test_gp_training learn/test_hmm_filter learn/test_joint_uncertainty
  learn/test_se_kernel learn/test_smo_solver learn/test_svm_cross_validation learn/test_svm_model
  learn/test_svm_training
  learn/detail/test_blocked_cholesky learn/detail/test_cpu_dispatch learn/detail/test_kernel_exp
  learn/detail/test_kernel_expansion learn/detail/test_kernel_row_cache learn/detail/test_kernel_row_gather learn/detail/test_lower_solve learn/detail/test_rbf_kernel_table
  learn/detail/test_huge_page_buffer learn/detail/test_smo_working_set learn/detail/test_squared_distances
  model/test_binary_io model/test_model_file model/test_model_file_body model/test_model_file_sections
  model/test_model_file_uncertainty
  motion/test_body_model motion/test_body_skeleton motion/test_bvh motion/test_kinematics motion/test_motion_cleanup
  motion/test_pose_error motion/test_sensor_features motion/test_sensor_noise motion/test_time_alignment
  motion/test_virtual_sensor
  sensors/test_hid_descriptor sensors/test_hid_orientation sensors/test_hub_report sensors/test_rvc_parser)
foreach(test IN LISTS imupose_header_tests)
  get_filename_component(name "${test}" NAME)
  imupose_add_gtest(${name} SOURCES "${test}.cpp" LABELS unit)
endforeach()
# The motion code on the real recordings; the shipped body models come in through io's YAML reader.
if(IMUPOSE_BUILD_APPS)
  imupose_add_gtest(data_motion SOURCES motion/data_motion.cpp LIBS imupose::io LABELS data)
endif()
