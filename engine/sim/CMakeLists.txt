# softbench::sim — Bullet soft-body ground truth. Bullet stays PRIVATE: no public header
# includes it (pimpl in world.cpp).
add_library(softbench_sim
  src/object.cpp
  src/object_mesh.cpp
  src/surface_sampler.cpp
  src/world.cpp
  src/step_matrix.cpp
  src/sag_study.cpp
  src/sim_cost.cpp
)
add_library(softbench::sim ALIAS softbench_sim)
target_include_directories(softbench_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softbench_sim PUBLIC softbench::common PRIVATE softbench::bullet)
softbench_target_defaults(softbench_sim)
# GCC flags Bullet's own inline btReducedVector code (instantiated in world.cpp) with
# -Wmaybe-uninitialized; it is third-party and not ours to fix.
set_source_files_properties(src/world.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
