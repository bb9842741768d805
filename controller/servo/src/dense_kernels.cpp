#include "dense_kernels.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "softbench/common/cpu_features.h"

namespace sb::servo::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

#define SB_AVX2 __attribute__((target("avx2,fma")))
#define SB_AVX2_INLINE __attribute__((target("avx2,fma"), always_inline)) inline

// Lanes [0, n) set (n may be <= 0 or >= 4).
SB_AVX2_INLINE __m256i TailMask(int n) {
  return _mm256_cmpgt_epi64(_mm256_set1_epi64x(n), _mm256_set_epi64x(3, 2, 1, 0));
}

// acc[v][c] = Σ_{p<k} a[r0 + 4v + i + p·ld] · a[q[c] + p·ld] for rows i of an 8 × 4 tile.
// kMasked: only rows < nr of the tile exist (masked loads read nothing past them). The loops
// over v and c are unrolled (pragma) so that acc lives in registers: with runtime indices GCC
// keeps it on the stack, which was measured 2–3× slower.
template <bool kMasked>
SB_AVX2_INLINE void Tile8x4(const double* a, long ld, int k, int r0, int nr, const int* q, __m256d acc[2][4]) {
#pragma GCC unroll 2
  for (int v = 0; v < 2; ++v)
#pragma GCC unroll 4
    for (int c = 0; c < 4; ++c) acc[v][c] = _mm256_setzero_pd();
  const __m256i m0 = TailMask(nr), m1 = TailMask(nr - 4);
  const double* ar = a + r0;
  const double *b0 = a + q[0], *b1 = a + q[1], *b2 = a + q[2], *b3 = a + q[3];
  for (int p = 0; p < k; ++p, ar += ld, b0 += ld, b1 += ld, b2 += ld, b3 += ld) {
    __m256d x0, x1;
    if (kMasked) {
      x0 = _mm256_maskload_pd(ar, m0);
      x1 = _mm256_maskload_pd(ar + 4, m1);
    } else {
      x0 = _mm256_loadu_pd(ar);
      x1 = _mm256_loadu_pd(ar + 4);
    }
    __m256d b = _mm256_broadcast_sd(b0);
    acc[0][0] = _mm256_fmadd_pd(x0, b, acc[0][0]);
    acc[1][0] = _mm256_fmadd_pd(x1, b, acc[1][0]);
    b = _mm256_broadcast_sd(b1);
    acc[0][1] = _mm256_fmadd_pd(x0, b, acc[0][1]);
    acc[1][1] = _mm256_fmadd_pd(x1, b, acc[1][1]);
    b = _mm256_broadcast_sd(b2);
    acc[0][2] = _mm256_fmadd_pd(x0, b, acc[0][2]);
    acc[1][2] = _mm256_fmadd_pd(x1, b, acc[1][2]);
    b = _mm256_broadcast_sd(b3);
    acc[0][3] = _mm256_fmadd_pd(x0, b, acc[0][3]);
    acc[1][3] = _mm256_fmadd_pd(x1, b, acc[1][3]);
  }
}

SB_AVX2 void UpdateScatterAvx2(const double* a, int ld, int k, int h, int w, const int* pos, double* const* dst) {
  for (int j0 = 0; j0 < w; j0 += 4) {
    const int nc = std::min(4, w - j0);
    int q[4];
    for (int c = 0; c < 4; ++c) q[c] = j0 + std::min(c, nc - 1);  // clamped: columns >= w are not stored
    for (int r0 = j0; r0 < h; r0 += 8) {
      const int nr = std::min(8, h - r0);
      __m256d acc[2][4];
      if (nr == 8) Tile8x4<false>(a, ld, k, r0, nr, q, acc);
      else Tile8x4<true>(a, ld, k, r0, nr, q, acc);
      // Per 4-row half: where its rows are all below the diagonal and map to consecutive
      // target rows (3×3 node blocks, runs of shared structure: the common case), subtract
      // whole vectors; elsewhere scatter the entries one by one.
#pragma GCC unroll 2
      for (int v = 0; v < 2; ++v) {
        const int rv = r0 + 4 * v;
        if (rv + 4 <= h && rv >= j0 + 3 && pos[rv + 3] - pos[rv] == 3) {
#pragma GCC unroll 4
          for (int c = 0; c < 4; ++c) {
            if (c >= nc) break;
            double* d = dst[j0 + c] + pos[rv];
            _mm256_storeu_pd(d, _mm256_sub_pd(_mm256_loadu_pd(d), acc[v][c]));
          }
          continue;
        }
        if (rv >= h) break;
        alignas(32) double t[4][4];
#pragma GCC unroll 4
        for (int c = 0; c < 4; ++c) _mm256_store_pd(t[c], acc[v][c]);
        const int n = std::min(4, h - rv);
        for (int c = 0; c < nc; ++c) {
          double* d = dst[j0 + c];
          for (int i = std::max(0, j0 + c - rv); i < n; ++i) d[pos[rv + i]] -= t[c][i];
        }
      }
    }
  }
}

// y[0, n) *= s (vectorised; unaligned start).
SB_AVX2_INLINE void Scale(double* y, int n, double s) {
  const __m256d vs = _mm256_set1_pd(s);
  int i = 0;
  for (; i + 4 <= n; i += 4) _mm256_storeu_pd(y + i, _mm256_mul_pd(_mm256_loadu_pd(y + i), vs));
  for (; i < n; ++i) y[i] *= s;
}

// y[0, n) −= l · x[0, n).
SB_AVX2_INLINE void Axpy(double* y, const double* x, int n, double l) {
  const __m256d vl = _mm256_set1_pd(l);
  int i = 0;
  for (; i + 4 <= n; i += 4)
    _mm256_storeu_pd(y + i, _mm256_fnmadd_pd(vl, _mm256_loadu_pd(x + i), _mm256_loadu_pd(y + i)));
  for (; i < n; ++i) y[i] -= l * x[i];
}

SB_AVX2 bool PanelFactorAvx2(double* a, int ld, int nrows, int k) {
  const long L = ld;
  for (int j0 = 0; j0 < k; j0 += 4) {
    const int bw = std::min(4, k - j0);
    // Left-looking block column [j0, j0 + bw): subtract the contributions of columns [0, j0)
    // (a GEMM on 8 × 4 tiles; rows above the diagonal of the block only touch scratch).
    if (j0 > 0) {
      int q[4];
      for (int c = 0; c < 4; ++c) q[c] = j0 + std::min(c, bw - 1);
      for (int r0 = j0; r0 < nrows; r0 += 8) {
        const int nr = std::min(8, nrows - r0);
        __m256d acc[2][4];
        if (nr == 8) Tile8x4<false>(a, L, j0, r0, nr, q, acc);
        else Tile8x4<true>(a, L, j0, r0, nr, q, acc);
        const __m256i m0 = TailMask(nr), m1 = TailMask(nr - 4);
#pragma GCC unroll 4
        for (int c = 0; c < 4; ++c) {
          if (c >= bw) break;
          double* d = a + (j0 + c) * L + r0;
          if (nr == 8) {
            _mm256_storeu_pd(d, _mm256_sub_pd(_mm256_loadu_pd(d), acc[0][c]));
            _mm256_storeu_pd(d + 4, _mm256_sub_pd(_mm256_loadu_pd(d + 4), acc[1][c]));
          } else {
            _mm256_maskstore_pd(d, m0, _mm256_sub_pd(_mm256_maskload_pd(d, m0), acc[0][c]));
            _mm256_maskstore_pd(d + 4, m1, _mm256_sub_pd(_mm256_maskload_pd(d + 4, m1), acc[1][c]));
          }
        }
      }
    }
    // Factor the bw × bw diagonal block and finish the block column (right-looking inside it).
    for (int c = 0; c < bw; ++c) {
      const int j = j0 + c;
      double* cj = a + j * L;
      const double d = cj[j];
      if (!(d > 0.0 && d < kInf)) return false;
      const double s = std::sqrt(d);
      cj[j] = s;
      Scale(cj + j + 1, nrows - j - 1, 1.0 / s);
      for (int c2 = c + 1; c2 < bw; ++c2) {
        const int j2 = j0 + c2;
        Axpy(a + j2 * L + j2, cj + j2, nrows - j2, cj[j2]);
      }
    }
  }
  return true;
}

// Triangular part of the forward step: Yp ← L11⁻¹ Yp (ldy multiple of 4).
SB_AVX2_INLINE void TrsmLower(const double* a, long ld, int k, double* Yp, int ldy) {
  for (int j = 0; j < k; ++j) {
    const double* cj = a + j * ld;
    double* yj = Yp + static_cast<long>(j) * ldy;
    const __m256d dj = _mm256_set1_pd(cj[j]);
    for (int c = 0; c < ldy; c += 4) _mm256_storeu_pd(yj + c, _mm256_div_pd(_mm256_loadu_pd(yj + c), dj));
    for (int i = j + 1; i < k; ++i) Axpy(Yp + static_cast<long>(i) * ldy, yj, ldy, cj[i]);
  }
}

// Y[rows[r]] −= Σ_p L21(r, p) Yp[p] on columns [c0, c0 + 4 NV), two rows at a time.
template <int NV>
SB_AVX2_INLINE void ForwardScatter(const double* a, long ld, int k, int m, const int* rows, double* Y, const double* Yp,
                                   int ldy, int c0) {
  int r = 0;
  for (; r + 2 <= m; r += 2) {
    __m256d acc0[NV], acc1[NV];
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) acc0[v] = acc1[v] = _mm256_setzero_pd();
    const double* l = a + k + r;
    const double* yp = Yp + c0;
    for (int p = 0; p < k; ++p, l += ld, yp += ldy) {
      const __m256d l0 = _mm256_broadcast_sd(l), l1 = _mm256_broadcast_sd(l + 1);
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) {
        const __m256d x = _mm256_loadu_pd(yp + 4 * v);
        acc0[v] = _mm256_fmadd_pd(l0, x, acc0[v]);
        acc1[v] = _mm256_fmadd_pd(l1, x, acc1[v]);
      }
    }
    double* y0 = Y + static_cast<long>(rows[r]) * ldy + c0;
    double* y1 = Y + static_cast<long>(rows[r + 1]) * ldy + c0;
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) {
      _mm256_storeu_pd(y0 + 4 * v, _mm256_sub_pd(_mm256_loadu_pd(y0 + 4 * v), acc0[v]));
      _mm256_storeu_pd(y1 + 4 * v, _mm256_sub_pd(_mm256_loadu_pd(y1 + 4 * v), acc1[v]));
    }
  }
  if (r < m) {
    __m256d acc0[NV];
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) acc0[v] = _mm256_setzero_pd();
    const double* l = a + k + r;
    const double* yp = Yp + c0;
    for (int p = 0; p < k; ++p, l += ld, yp += ldy) {
      const __m256d l0 = _mm256_broadcast_sd(l);
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc0[v] = _mm256_fmadd_pd(l0, _mm256_loadu_pd(yp + 4 * v), acc0[v]);
    }
    double* y0 = Y + static_cast<long>(rows[r]) * ldy + c0;
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) _mm256_storeu_pd(y0 + 4 * v, _mm256_sub_pd(_mm256_loadu_pd(y0 + 4 * v), acc0[v]));
  }
}

SB_AVX2 void SolveForwardAvx2(const double* a, int ld, int k, int m, const int* rows, double* Y, double* Yp, int ldy) {
  const long L = ld;
  TrsmLower(a, L, k, Yp, ldy);
  for (int c0 = 0; c0 < ldy; c0 += 16) {
    switch (std::min(4, (ldy - c0) / 4)) {
      case 1: ForwardScatter<1>(a, L, k, m, rows, Y, Yp, ldy, c0); break;
      case 2: ForwardScatter<2>(a, L, k, m, rows, Y, Yp, ldy, c0); break;
      case 3: ForwardScatter<3>(a, L, k, m, rows, Y, Yp, ldy, c0); break;
      default: ForwardScatter<4>(a, L, k, m, rows, Y, Yp, ldy, c0); break;
    }
  }
}

// Yp[p] −= Σ_r L21(r, p) Y[rows[r]] on columns [c0, c0 + 4 NV), two panel columns at a time.
template <int NV>
SB_AVX2_INLINE void BackwardGather(const double* a, long ld, int k, int m, const int* rows, const double* Y, double* Yp,
                                   int ldy, int c0) {
  for (int p = 0; p < k; p += 2) {
    const bool two = p + 1 < k;
    __m256d acc0[NV], acc1[NV];
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) acc0[v] = acc1[v] = _mm256_setzero_pd();
    const double* l0 = a + p * ld + k;
    const double* l1 = two ? l0 + ld : l0;  // one column left: computed twice, stored once
    for (int r = 0; r < m; ++r) {
      const double* y = Y + static_cast<long>(rows[r]) * ldy + c0;
      const __m256d b0 = _mm256_broadcast_sd(l0 + r), b1 = _mm256_broadcast_sd(l1 + r);
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) {
        const __m256d x = _mm256_loadu_pd(y + 4 * v);
        acc0[v] = _mm256_fmadd_pd(b0, x, acc0[v]);
        acc1[v] = _mm256_fmadd_pd(b1, x, acc1[v]);
      }
    }
    double* y0 = Yp + static_cast<long>(p) * ldy + c0;
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) _mm256_storeu_pd(y0 + 4 * v, _mm256_sub_pd(_mm256_loadu_pd(y0 + 4 * v), acc0[v]));
    if (!two) break;
    double* y1 = y0 + ldy;
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) _mm256_storeu_pd(y1 + 4 * v, _mm256_sub_pd(_mm256_loadu_pd(y1 + 4 * v), acc1[v]));
  }
}

SB_AVX2 void SolveBackwardAvx2(const double* a, int ld, int k, int m, const int* rows, const double* Y, double* Yp,
                               int ldy) {
  const long L = ld;
  if (m > 0) {
    for (int c0 = 0; c0 < ldy; c0 += 16) {
      switch (std::min(4, (ldy - c0) / 4)) {
        case 1: BackwardGather<1>(a, L, k, m, rows, Y, Yp, ldy, c0); break;
        case 2: BackwardGather<2>(a, L, k, m, rows, Y, Yp, ldy, c0); break;
        case 3: BackwardGather<3>(a, L, k, m, rows, Y, Yp, ldy, c0); break;
        default: BackwardGather<4>(a, L, k, m, rows, Y, Yp, ldy, c0); break;
      }
    }
  }
  for (int j = k - 1; j >= 0; --j) {  // Yp ← L11⁻ᵀ Yp
    const double* cj = a + j * L;
    double* yj = Yp + static_cast<long>(j) * ldy;
    for (int i = j + 1; i < k; ++i) Axpy(yj, Yp + static_cast<long>(i) * ldy, ldy, cj[i]);
    const __m256d dj = _mm256_set1_pd(cj[j]);
    for (int c = 0; c < ldy; c += 4) _mm256_storeu_pd(yj + c, _mm256_div_pd(_mm256_loadu_pd(yj + c), dj));
  }
}

#undef SB_AVX2
#undef SB_AVX2_INLINE

}  // namespace

const DenseKernels* Avx2Kernels() {
  static const DenseKernels k{PanelFactorAvx2, UpdateScatterAvx2, SolveForwardAvx2, SolveBackwardAvx2};
  return CpuHasAvx2Fma() ? &k : nullptr;
}

}  // namespace sb::servo::detail
