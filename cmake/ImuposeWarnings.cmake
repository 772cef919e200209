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
    endif()
  endif()
endfunction()
