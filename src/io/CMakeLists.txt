# imupose_io: file formats of the tools (body models, manifests, sensor logs, CSV) via OpenCV
# FileStorage. Every src/io/*.cpp is compiled in, so new readers need no edit here.
file(GLOB io_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(imupose_io STATIC ${io_sources})
add_library(imupose::io ALIAS imupose_io)
target_include_directories(imupose_io PUBLIC "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(imupose_io PUBLIC imupose::imupose OpenCVCore::OpenCVCore)
# Body model folders tried after $IMUPOSE_BODY_MODEL_DIR (io::default_body_model_dir()): the source
# tree, the install rule of cmake/ImuposeInstall.cmake, and that path relative to an installed tool.
file(RELATIVE_PATH imupose_body_from_bindir "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_DATADIR}/imupose/body")
target_compile_definitions(imupose_io PRIVATE
  IMUPOSE_SOURCE_BODY_MODEL_DIR="${PROJECT_SOURCE_DIR}/models/body"
  IMUPOSE_INSTALLED_BODY_MODEL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/imupose/body"
  IMUPOSE_BODY_MODEL_DIR_FROM_BINDIR="${imupose_body_from_bindir}")
set_target_properties(imupose_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
imupose_set_warnings(imupose_io)
