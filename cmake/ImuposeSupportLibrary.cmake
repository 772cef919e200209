# imupose_add_support_library(<name> SOURCES ... [PUBLIC ...] [PRIVATE ...] [PUBLIC_DEFINITIONS ...])
#
# One support library of the tools (src/<name>/): a static library imupose_<name> (alias
# imupose::<name>) whose only public include root is src/<name>/include, which holds the headers as
# "<name>/<file>.hpp". A library sees another's headers only by linking it, so an include from a lower
# layer to a higher one does not compile; scripts/check-layers states the allowed order and checks the
# links and includes against it.
function(imupose_add_support_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target imupose_${name})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(imupose::${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
  target_link_libraries(${target} PUBLIC imupose::imupose ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  imupose_set_warnings(${target})
endfunction()
