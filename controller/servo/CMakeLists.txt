# Servo: deformation Jacobians, control law and planner (paper §V, §VII-E).
# Controller code: links the lattice/ARAP core only, never an engine target.
add_library(softbench_servo
  src/partition.cpp
  src/grasp.cpp
  src/arap_hessian.cpp
  src/supernodal_cholesky.cpp
  src/dense_kernels.cpp
  src/hrr_factorization.cpp
  src/jacobian.cpp
  src/jacobian_exact.cpp
  src/jacobian_numeric.cpp
  src/residual_solver.cpp
  src/jacobian_paper.cpp
  src/jacobian_paper_centred.cpp
  src/jacobian_diminishing_rigidity.cpp
  src/control.cpp
  src/servo.cpp
  src/planner.cpp
)
add_library(softbench::servo ALIAS softbench_servo)
target_include_directories(softbench_servo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softbench_servo PUBLIC softbench::lattice softbench::controller_api PRIVATE softbench::suitesparse)
softbench_target_defaults(softbench_servo)
