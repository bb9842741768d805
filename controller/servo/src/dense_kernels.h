#pragma once
// Dense kernels of SupernodalCholesky on raw column-major panels (double*, leading dimension
// ld) and row-major right-hand sides: AVX2+FMA, compiled with __attribute__((target("avx2,fma")))
// in dense_kernels.cpp only and run only where CpuHasAvx2Fma() (softbench/common/cpu_features.h). Why not
// -march: Debian's Bullet/PCL are SSE2 builds and Eigen types compiled for other vector ABIs
// must not meet them (mixed Eigen alignment ABIs crash), so no Eigen type enters these
// functions. Deterministic (fixed loop order, no threads). Without AVX2+FMA there is no
// supernodal path: a portable set of these kernels measured only 1.2x faster than Eigen's
// SimplicialLDLT on the whole servo step (controller/servo/README.md), below the 1.5x that
// hand-written code must earn here, so that CPU uses the library.
namespace sb::servo::detail {

struct DenseKernels {
  /// In-place Cholesky of one panel: `a` is nrows × k (nrows >= k >= 1), column-major, leading
  /// dimension ld >= nrows. Afterwards the lower triangle of the top k × k block is L11
  /// (A11 = L11 L11ᵀ) and rows [k, nrows) are L21 = A21 L11⁻ᵀ. The strict upper triangle of
  /// the top block is scratch (overwritten, never read). Returns false at a pivot that is not
  /// > 0 and finite (the factors are then invalid).
  bool (*panel_factor)(double* a, int ld, int nrows, int k);
  /// Rank-k update of a later panel: for q < w and q <= r < h,
  ///   dst[q][pos[r]] −= Σ_{p<k} a[r + p·ld] · a[q + p·ld]
  /// (`a`: the h below-diagonal rows of a panel from the first one that maps into the target
  /// panel; dst[q] is the target's column for row q; pos ascending). w <= h.
  void (*update_scatter)(const double* a, int ld, int k, int h, int w, const int* pos, double* const* dst);
  /// One panel's step of L y = b on row-major Y (n × ldy, ldy a multiple of 4, rows of the
  /// panel's columns at Yp = Y + first·ldy): Yp ← L11⁻¹ Yp, then Y[rows[r]] −= L21(r,:) Yp for
  /// r < m. `a` is the factored panel (k columns, k + m rows, leading dimension ld).
  void (*solve_forward)(const double* a, int ld, int k, int m, const int* rows, double* Y, double* Yp, int ldy);
  /// One panel's step of Lᵀ x = y: Yp ← L11⁻ᵀ (Yp − Σ_r L21(r,:)ᵀ Y[rows[r]]).
  void (*solve_backward)(const double* a, int ld, int k, int m, const int* rows, const double* Y, double* Yp,
                         int ldy);
};

/// The AVX2+FMA kernels, or nullptr when this CPU lacks AVX2 or FMA.
const DenseKernels* Avx2Kernels();

}  // namespace sb::servo::detail
