# imupose_dataset: recordings (BVH mocap, optional real sensor logs) and manifests -> the learning data
# X (sensor features) and Y (35 joint angles) per take, actor and activity: the dataset builder
# (posesynth, posetrain --manifest), the in-memory Take/Dataset of the experiments, and their loader.
imupose_add_support_library(dataset
  SOURCES dataset.cpp dataset_builder.cpp dataset_loader.cpp
  PUBLIC imupose::io)
