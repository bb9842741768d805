softbench_add_test(test_sim
  SOURCES
    test_object_mesh.cpp
    test_surface_sampler.cpp
    test_world.cpp
    test_sag.cpp
    test_solver.cpp
  LIBS softbench::sim)
