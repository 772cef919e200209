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

# imupose_add_subdirectories(): add every direct subfolder that has a CMakeLists.txt, in name order.
function(imupose_add_subdirectories)
  file(GLOB children LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
  list(SORT children)
  foreach(child IN LISTS children)
    if(IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${child}" AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt")
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()

# imupose_support_libs(<source> <tag> <libs-var> <missing-var>): the libraries a bench/fuzz source names
# in a line "// <tag>-libs: a b", and those of them that are project libraries (imupose*) not built in
# this configuration (e.g. IMUPOSE_BUILD_APPS=OFF); other names are system libraries.
function(imupose_support_libs source tag libs_var missing_var)
  set(libs "")
  file(STRINGS "${source}" libs_line REGEX "^// ${tag}-libs:")
  if(libs_line)
    string(REPLACE "// ${tag}-libs:" "" libs "${libs_line}")
    separate_arguments(libs)
  endif()
  set(missing "")
  foreach(lib IN LISTS libs)
    if(lib MATCHES "^imupose" AND NOT TARGET ${lib})
      list(APPEND missing ${lib})
    endif()
  endforeach()
  set(${libs_var} "${libs}" PARENT_SCOPE)
  set(${missing_var} "${missing}" PARENT_SCOPE)
endfunction()
