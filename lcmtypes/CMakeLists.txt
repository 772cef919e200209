# LCM message definitions (package imupose). lcm-gen generates, at build time:
#  - C++ headers into <build>/lcmtypes/cpp/imupose/*.hpp, exposed by the INTERFACE target
#    imupose_lcmtypes (alias imupose::lcmtypes) as a SYSTEM include dir (generated code, not ours to lint);
#  - Python modules into <build>/lcmtypes/python/imupose/ for users (pip `lcm`), target imupose_lcmtypes_py.
find_program(LCM_GEN_EXECUTABLE lcm-gen REQUIRED)
set(imupose_lcm_files "")
foreach(type IN ITEMS calibrate_t pose_t sensor_frame_t skeleton_t status_t)
  list(APPEND imupose_lcm_files "${CMAKE_CURRENT_SOURCE_DIR}/${type}.lcm")
endforeach()

set(lcm_cpp_dir "${CMAKE_CURRENT_BINARY_DIR}/cpp")
set(lcm_py_dir "${CMAKE_CURRENT_BINARY_DIR}/python")
set(lcm_cpp_headers "")
set(lcm_py_files "${lcm_py_dir}/imupose/__init__.py")
foreach(f IN LISTS imupose_lcm_files)
  get_filename_component(type "${f}" NAME_WE)
  list(APPEND lcm_cpp_headers "${lcm_cpp_dir}/imupose/${type}.hpp")
  list(APPEND lcm_py_files "${lcm_py_dir}/imupose/${type}.py")
endforeach()

add_custom_command(
  OUTPUT ${lcm_cpp_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory "${lcm_cpp_dir}"
  COMMAND ${LCM_GEN_EXECUTABLE} --cpp --cpp-std c++11 --cpp-hpath "${lcm_cpp_dir}" ${imupose_lcm_files}
  DEPENDS ${imupose_lcm_files}
  COMMENT "lcm-gen: C++ message types"
  VERBATIM)
add_custom_command(
  OUTPUT ${lcm_py_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory "${lcm_py_dir}"
  COMMAND ${LCM_GEN_EXECUTABLE} --python --ppath "${lcm_py_dir}" ${imupose_lcm_files}
  DEPENDS ${imupose_lcm_files}
  COMMENT "lcm-gen: Python message types"
  VERBATIM)
add_custom_target(imupose_lcmtypes_gen DEPENDS ${lcm_cpp_headers})
add_custom_target(imupose_lcmtypes_py ALL DEPENDS ${lcm_py_files})

add_library(imupose_lcmtypes INTERFACE)
add_library(imupose::lcmtypes ALIAS imupose_lcmtypes)
add_dependencies(imupose_lcmtypes imupose_lcmtypes_gen)
target_include_directories(imupose_lcmtypes SYSTEM INTERFACE "${lcm_cpp_dir}")
target_link_libraries(imupose_lcmtypes INTERFACE LCM::LCM)
set(IMUPOSE_LCMTYPES_PYTHON_DIR "${lcm_py_dir}" CACHE INTERNAL "generated Python LCM types")
