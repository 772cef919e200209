# imupose_train: the training back end (a complete Model from feature/target frames, behind
# posetrain --csv), the sensor layout recovered from feature column names, and the person trainer (a
# person's recordings from a manifest, posetrain --manifest and posedemo-model).
imupose_add_support_library(train
  SOURCES feature_layout.cpp model_training.cpp person_trainer.cpp
  PUBLIC imupose::dataset nlohmann_json::nlohmann_json)
