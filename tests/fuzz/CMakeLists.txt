# Fuzz targets: tests/fuzz/fuzz_<name>.cpp defines LLVMFuzzerTestOneInput.
#  - With IMUPOSE_BUILD_FUZZERS=ON and clang: real libFuzzer binaries (-fsanitize=fuzzer,address,undefined).
#  - Always: the same entry point linked with corpus_driver.cpp and run by ctest over every file in
#    tests/fuzz/corpus/<name>/ (hand-made corrupt inputs), so CI exercises the corpus with gcc too.
# imupose_add_fuzzer(<name> [LIBS ...]): fuzz_<name>.cpp over corpus/<name>/.
function(imupose_add_fuzzer short)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  set(name fuzz_${short})
  add_executable(${name}_corpus ${name}.cpp corpus_driver.cpp)
  target_link_libraries(${name}_corpus PRIVATE imupose::imupose ${ARG_LIBS})
  imupose_test_target(${name}_corpus)
  add_test(NAME ${name}_corpus COMMAND ${name}_corpus "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${short}")
  set_tests_properties(${name}_corpus PROPERTIES LABELS "unit;fuzz")
  if(IMUPOSE_BUILD_FUZZERS AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(${name} ${name}.cpp)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -g -O1)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${name} PRIVATE imupose::imupose ${ARG_LIBS})
  endif()
endfunction()

imupose_add_fuzzer(bvh)
imupose_add_fuzzer(hid_descriptor)
imupose_add_fuzzer(hub_report)
imupose_add_fuzzer(model_file)
if(IMUPOSE_BUILD_APPS)
  imupose_add_fuzzer(sensor_log LIBS imupose::io)
  imupose_add_fuzzer(csv_table LIBS imupose::io)
  imupose_add_fuzzer(server_config LIBS imupose::server)
endif()
