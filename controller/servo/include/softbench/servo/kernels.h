#pragma once
/// Choice of the dense kernels behind SupernodalCholesky and ArapHessian: hand-written on raw
/// arrays, AVX2+FMA (compiled with a function target attribute, picked at run time; the build
/// itself stays SSE2 like Debian's Bullet/PCL) or portable C++. The sets differ only in
/// rounding (~1e-16 relative); tests compare them.
namespace sb::servo {

enum class DenseKernelSet { kBest, kPortable, kAvx2 };

/// True if this CPU runs the AVX2+FMA set (DenseKernelSet::kBest then means kAvx2).
bool Avx2KernelsAvailable();

namespace detail {
struct DenseKernels;
/// The set for `k`; throws std::invalid_argument for kAvx2 on a CPU without AVX2/FMA or an
/// unknown value (the message names `field`).
const DenseKernels* SelectKernels(DenseKernelSet k, const char* field);
}  // namespace detail

}  // namespace sb::servo
