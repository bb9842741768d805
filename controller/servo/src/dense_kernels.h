#pragma once
// Dense kernels of SupernodalCholesky on raw column-major panels (double*, leading dimension
// ld) and row-major right-hand sides. Two implementations with one contract: portable C++ (the
// project's SSE2 baseline) and AVX2+FMA, compiled with __attribute__((target("avx2,fma"))) in
// dense_kernels.cpp only and chosen at run time with __builtin_cpu_supports. Why not -march:
// Debian's Bullet/PCL are SSE2 builds and Eigen types compiled for other vector ABIs must not
// meet them (mixed Eigen alignment ABIs crash), so no Eigen type enters these functions.
// The two sets differ only in rounding (FMA contraction, summation order); each one is
// deterministic (fixed loop order, no threads).
namespace sb::servo::detail {

struct DenseKernels {
  const char* name;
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
  /// One node's term of the ARAP Hessian (ArapHessian::Assemble): for ring positions a <= b < d,
  ///   H(ring a, ring b) −= β_aᵀ T_b   and, for a != b, H(ring b, ring a) −= (β_aᵀ T_b)ᵀ,
  /// with β_a, T_b 3×3 given by rows padded to 4 (row k of β_a at beta[12a + 4k], lane 3 zero;
  /// T likewise). Block (a, b)'s entry (r, c) is v[bp[a·d + b] + c·stride[b] + r].
  void (*arap_node)(const double* beta, const double* T, int d, const int* bp, const int* stride, double* v);
};

const DenseKernels& PortableKernels();
/// The AVX2+FMA set, or nullptr when this CPU lacks AVX2 or FMA.
const DenseKernels* Avx2Kernels();
/// Avx2Kernels() where available, else PortableKernels().
const DenseKernels& BestKernels();

}  // namespace sb::servo::detail
