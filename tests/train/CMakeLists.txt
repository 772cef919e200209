imupose_add_gtest(test_model_training SOURCES test_model_training.cpp LIBS imupose::train LABELS unit)
