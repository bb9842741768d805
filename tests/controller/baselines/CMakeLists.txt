# The baseline controllers (pose-replay, adaptive) on engine-free fixtures: rigid grippers
# integrated with IntegrateTwist and a synthetic linear object.
softbench_add_test(test_baselines
  SOURCES test_options.cpp test_pose_replay.cpp test_feature_jacobian.cpp test_adaptive.cpp
  LIBS softbench::baselines)

# Closed loop on the engine (Bullet + OSMesa camera): tests may link the engine, the
# controllers never do.
if(TARGET softbench::sim AND TARGET softbench::render)
  softbench_add_test(test_baselines_engine SOURCES test_baselines_engine.cpp
                     LIBS softbench::baselines softbench::sim softbench::render)
endif()
