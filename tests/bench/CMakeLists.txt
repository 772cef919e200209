# Google Benchmark programs: bench_<area>.cpp, header library only unless the file names support
# libraries in a comment line "// bench-libs: a b". A benchmark whose libraries are not built here
# (IMUPOSE_BUILD_APPS=OFF) is skipped with a status message.
if(NOT IMUPOSE_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
file(GLOB benches CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
foreach(src IN LISTS benches)
  get_filename_component(name "${src}" NAME_WE)
  imupose_support_libs("${src}" bench libs missing)
  if(missing)
    message(STATUS "imupose: skipping ${name}: needs ${missing}")
    continue()
  endif()
  add_executable(${name} "${src}")
  target_link_libraries(${name} PRIVATE imupose::imupose benchmark::benchmark ${libs})
  imupose_set_warnings(${name})
endforeach()
