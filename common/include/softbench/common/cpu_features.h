#pragma once
/// The one run-time CPU-feature check of the project. The build stays at x86-64's SSE2
/// baseline (no -march: Debian's Bullet/PCL are SSE2 builds, and Eigen types compiled for other
/// vector ABIs must not meet theirs); the few hand-written vector kernels are compiled with
/// __attribute__((target(...))) on raw arrays and run only where these say so:
///   the supernodal Cholesky's panel kernels (controller/servo/src/dense_kernels.cpp): AVX2+FMA,
///   the point grid's mutual-nearest scan (controller/tracking/src/point_grid.cpp): AVX2.
/// Each answer is computed once (first call) and is the same for the whole process.
namespace sb {

bool CpuHasAvx2();
bool CpuHasAvx2Fma();

}  // namespace sb
