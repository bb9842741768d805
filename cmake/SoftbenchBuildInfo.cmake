# softbench_use_build_info(<target>): <target> can #include "build_info.h", which defines
# SOFTBENCH_BUILD_GIT_SHA / SOFTBENCH_BUILD_GIT_DIRTY as of the last build (written by
# cmake/WriteBuildInfo.cmake on every build, touched only when the content changes).
# Used by the bench library and the fuzz parsers (both compile bench/src/provenance.cpp).
set(SOFTBENCH_BUILD_INFO_H ${CMAKE_BINARY_DIR}/generated/build_info.h)
function(softbench_use_build_info target)
  if(NOT TARGET softbench_build_info)
    add_custom_target(softbench_build_info
      COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${SOFTBENCH_BUILD_INFO_H}
              -P ${PROJECT_SOURCE_DIR}/cmake/WriteBuildInfo.cmake
      BYPRODUCTS ${SOFTBENCH_BUILD_INFO_H}
      COMMENT "softbench build info (git sha)" VERBATIM)
  endif()
  add_dependencies(${target} softbench_build_info)
  target_include_directories(${target} PRIVATE ${CMAKE_BINARY_DIR}/generated)
endfunction()
