# Engine: the ground truth (Bullet) and the camera (OSMesa). Bench links these; the
# controller never does.
foreach(sub sim render)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
