# Controller: sees only clouds, gripper poses and the rest cloud p^u. Never link an
# engine target (softbench::sim / softbench::render) from here.
foreach(sub api lattice tracking servo arap baselines)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
