# imupose_io: the tools' file formats: CSV tables, the one YAML reader (OpenCV FileStorage behind
# yaml_reader.hpp) and the YAML files read with it (body models, manifests, noise parameters), sensor
# logs, and atomic file writing, which every tool's output goes through.
imupose_add_support_library(io
  SOURCES atomic_file.cpp body_model_yaml.cpp body_skeleton_file.cpp csv_table.cpp manifest.cpp message_text.cpp
          noise_yaml.cpp output_set.cpp sensor_log.cpp
          yaml_reader.cpp
  PRIVATE OpenCVCore::OpenCVCore)
# Body model folders tried after $IMUPOSE_BODY_MODEL_DIR (io::default_body_model_dir()): the source
# tree, the install rule of cmake/ImuposeInstall.cmake, and that path relative to an installed tool.
file(RELATIVE_PATH imupose_body_from_bindir "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_DATADIR}/imupose/body")
target_compile_definitions(imupose_io PRIVATE
  IMUPOSE_SOURCE_BODY_MODEL_DIR="${PROJECT_SOURCE_DIR}/models/body"
  IMUPOSE_INSTALLED_BODY_MODEL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/imupose/body"
  IMUPOSE_BODY_MODEL_DIR_FROM_BINDIR="${imupose_body_from_bindir}")
