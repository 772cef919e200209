# The dataset builder on the real recordings; its end-to-end case runs posesynth.
imupose_add_gtest(data_dataset_builder SOURCES data_dataset_builder.cpp LIBS imupose::dataset LABELS data)
add_dependencies(data_dataset_builder posesynth)
target_compile_definitions(data_dataset_builder PRIVATE IMUPOSE_POSESYNTH="$<TARGET_FILE:posesynth>")
