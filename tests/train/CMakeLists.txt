# The training back end (src/train): posetrain --csv and manifest training share it.
if(TARGET imupose_train)
  imupose_add_gtest(test_model_training SOURCES test_model_training.cpp LIBS imupose::train LABELS unit)
endif()
