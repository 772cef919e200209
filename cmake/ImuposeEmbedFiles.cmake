# imupose_embed_files(<output.cpp> NAMESPACE <ns> FUNCTION <fn> BASE_DIR <dir> FILES <file>...)
#
# Generates <output.cpp> defining `const std::vector<EmbeddedFile>& <ns>::<fn>()` with the committed
# text files (path relative to BASE_DIR, content type from the extension, body), so that a program
# serves exactly the files of its source tree and nothing else, and needs no install prefix.
# The declaration of EmbeddedFile is the caller's (a header with `struct EmbeddedFile { std::string_view
# path, content_type, body; };` in <ns>); the header to include is given as HEADER.
function(imupose_embed_files output)
  cmake_parse_arguments(ARG "" "NAMESPACE;FUNCTION;BASE_DIR;HEADER" "FILES" ${ARGN})
  set(abs_files "")
  foreach(f IN LISTS ARG_FILES)
    list(APPEND abs_files "${ARG_BASE_DIR}/${f}")
  endforeach()
  add_custom_command(
    OUTPUT "${output}"
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${output} -DNAMESPACE=${ARG_NAMESPACE} -DFUNCTION=${ARG_FUNCTION}
            -DBASE_DIR=${ARG_BASE_DIR} -DHEADER=${ARG_HEADER} "-DFILES=${ARG_FILES}"
            -P "${PROJECT_SOURCE_DIR}/cmake/ImuposeEmbedFilesScript.cmake"
    DEPENDS ${abs_files} "${PROJECT_SOURCE_DIR}/cmake/ImuposeEmbedFilesScript.cmake"
    COMMENT "embedding ${ARG_FUNCTION}: ${ARG_FILES}"
    VERBATIM)
endfunction()
