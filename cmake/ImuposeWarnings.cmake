# imupose_set_warnings(<target>): warnings per target, never global flags. Every project target calls it,
# so it also applies the per-target CPU option IMUPOSE_NATIVE.
function(imupose_set_warnings target)
  if(IMUPOSE_NATIVE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -march=native)
  endif()
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                             -Wold-style-cast -Wcast-align -Woverloaded-virtual
                                             -Wnull-dereference -Wdouble-promotion -Wformat=2)
    if(IMUPOSE_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
      # GCC 12 for aarch64 reports a null dereference inside libstdc++'s own std::string destructor
      # when a std::vector<std::string> is destroyed (inlined at -O2; x86-64 does not): a false
      # positive in the standard library, so it stays a warning there instead of failing the build.
      if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
        target_compile_options(${target} PRIVATE -Wno-error=null-dereference)
      endif()
    endif()
  endif()
endfunction()
