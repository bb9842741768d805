#include "softbench/tracking/point_grid.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "softbench/common/check.h"
#include "softbench/common/cpu_features.h"

namespace sb::tracking {
namespace {

// Cells are addressed by a dense index; beyond this many the cell edge is enlarged (a huge
// box with a tiny cell would only cost memory: the search is exact at any cell size).
constexpr double kMaxCells = 1 << 22;

double CellCount(const Vec3& ext, double h) {
  double c = 1.0;
  for (int a = 0; a < 3; ++a) c *= std::floor(ext[a] / h) + 1.0;
  return c;
}

// The smallest cell edge (within 0.5 %) whose grid has at most `target` cells. Axes shorter
// than a cell get one cell, so a flat sheet is gridded in 2D, a straight rope in 1D.
double AutoCell(const Vec3& ext, double target) {
  double hi = std::max(ext.maxCoeff(), 1e-9) * 1.0001;  // one cell per axis
  double lo = hi;
  while (CellCount(ext, lo) <= target && lo > 1e-12) lo *= 0.5;
  if (CellCount(ext, lo) <= target) return lo;
  while (hi / lo > 1.005) {
    const double mid = std::sqrt(lo * hi);
    (CellCount(ext, mid) <= target ? hi : lo) = mid;
  }
  return hi;
}


constexpr double kInf = std::numeric_limits<double>::infinity();

// ------------------------------------------------------------ the 3×3×3 block scan kernels
// Both ISAs compute exactly what a scalar loop computes: d² = (dx·dx + dy·dy) + dz·dz in
// double with separate multiplies and adds (no FMA: SSE2 has none, and the AVX2 target below
// deliberately leaves "fma" out, so GCC cannot contract), then the lexicographic minimum of
// (d², column index) over the points with d² ≤ the initial bound. That minimum does not
// depend on the visiting order, so independent lanes reduced at the end give the scalar
// answer bit for bit. A run [a, b) is read in chunks of 4 from a (the arrays carry kPad
// padding entries); lanes at or past b are masked off (the scatter stores them back
// unchanged). The first chunk is unconditional, so a run of 0–4 points (the common case)
// costs no data-dependent branch.
// The scatter (NearestMutual): every point read also keeps the query as its nearest so far
// (sb: d², sj: query column as a double): queries come in increasing j, so a strict < keeps
// the lowest j on a tie.

void ScanSse2(const PointGrid::Soa& g, const int* ab, int nr, const double* q, double* best, double* bid, double j) {
  const __m128d vqx = _mm_set1_pd(q[0]), vqy = _mm_set1_pd(q[1]), vqz = _mm_set1_pd(q[2]), vj = _mm_set1_pd(j);
  const __m128d off0 = _mm_set_pd(1.0, 0.0), off1 = _mm_set_pd(3.0, 2.0);
  __m128d bv[2] = {_mm_set1_pd(*best), _mm_set1_pd(*best)}, iv[2] = {_mm_set1_pd(*bid), _mm_set1_pd(*bid)};
  auto sel = [](__m128d m, __m128d a, __m128d b) { return _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b)); };
  for (int r = 0; r < nr; ++r) {
    const int a = ab[2 * r], b = ab[2 * r + 1];
    const __m128d vb = _mm_set1_pd(b);
    int s = a;
    do {
      for (int h = 0; h < 2; ++h) {
        const int t = s + 2 * h;
        const __m128d dx = _mm_sub_pd(_mm_loadu_pd(g.x + t), vqx);
        const __m128d dy = _mm_sub_pd(_mm_loadu_pd(g.y + t), vqy);
        const __m128d dz = _mm_sub_pd(_mm_loadu_pd(g.z + t), vqz);
        const __m128d d2 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
        const __m128d id = _mm_loadu_pd(g.id + t);
        const __m128d valid = _mm_cmplt_pd(_mm_add_pd(_mm_set1_pd(s), h ? off1 : off0), vb);
        const __m128d win =
            _mm_or_pd(_mm_cmplt_pd(d2, bv[h]), _mm_and_pd(_mm_cmpeq_pd(d2, bv[h]), _mm_cmplt_pd(id, iv[h])));
        const __m128d m = _mm_and_pd(win, valid);
        bv[h] = sel(m, d2, bv[h]);
        iv[h] = sel(m, id, iv[h]);
        const __m128d sbv = _mm_loadu_pd(g.sb + t);
        const __m128d ms = _mm_and_pd(_mm_cmplt_pd(d2, sbv), valid);
        _mm_storeu_pd(g.sb + t, sel(ms, d2, sbv));
        _mm_storeu_pd(g.sj + t, sel(ms, vj, _mm_loadu_pd(g.sj + t)));
      }
      s += 4;
    } while (s < b);
  }
  alignas(16) double bd[4], bi[4];
  _mm_store_pd(bd, bv[0]), _mm_store_pd(bd + 2, bv[1]), _mm_store_pd(bi, iv[0]), _mm_store_pd(bi + 2, iv[1]);
  for (int l = 0; l < 4; ++l)
    if (bd[l] < *best || (bd[l] == *best && bi[l] < *bid)) *best = bd[l], *bid = bi[l];
}

#define SB_GRID_AVX2 __attribute__((target("avx2")))

SB_GRID_AVX2 void ScanAvx2(const PointGrid::Soa& g, const int* ab, int nr, const double* q, double* best, double* bid,
                           double j) {
  const __m256d vqx = _mm256_set1_pd(q[0]), vqy = _mm256_set1_pd(q[1]), vqz = _mm256_set1_pd(q[2]);
  const __m256d vj = _mm256_set1_pd(j), off = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
  // Two accumulators (even / odd runs): halves the loop-carried compare-blend chain.
  __m256d bv[2] = {_mm256_set1_pd(*best), _mm256_set1_pd(*best)}, iv[2] = {_mm256_set1_pd(*bid), _mm256_set1_pd(*bid)};
  for (int r = 0; r < nr; ++r) {
    const int a = ab[2 * r], b = ab[2 * r + 1], k = r & 1;
    const __m256d vb = _mm256_set1_pd(b);
    int s = a;
    do {
      const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(g.x + s), vqx);
      const __m256d dy = _mm256_sub_pd(_mm256_loadu_pd(g.y + s), vqy);
      const __m256d dz = _mm256_sub_pd(_mm256_loadu_pd(g.z + s), vqz);
      const __m256d d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
      const __m256d id = _mm256_loadu_pd(g.id + s);
      const __m256d valid = _mm256_cmp_pd(_mm256_add_pd(_mm256_set1_pd(s), off), vb, _CMP_LT_OQ);
      const __m256d win = _mm256_or_pd(_mm256_cmp_pd(d2, bv[k], _CMP_LT_OQ),
                                       _mm256_and_pd(_mm256_cmp_pd(d2, bv[k], _CMP_EQ_OQ), _mm256_cmp_pd(id, iv[k], _CMP_LT_OQ)));
      const __m256d m = _mm256_and_pd(win, valid);
      bv[k] = _mm256_blendv_pd(bv[k], d2, m);
      iv[k] = _mm256_blendv_pd(iv[k], id, m);
      const __m256d sbv = _mm256_loadu_pd(g.sb + s);
      const __m256d ms = _mm256_and_pd(_mm256_cmp_pd(d2, sbv, _CMP_LT_OQ), valid);
      _mm256_storeu_pd(g.sb + s, _mm256_blendv_pd(sbv, d2, ms));
      _mm256_storeu_pd(g.sj + s, _mm256_blendv_pd(_mm256_loadu_pd(g.sj + s), vj, ms));
      s += 4;
    } while (s < b);
  }
  alignas(32) double bd[8], bi[8];
  _mm256_store_pd(bd, bv[0]), _mm256_store_pd(bd + 4, bv[1]), _mm256_store_pd(bi, iv[0]), _mm256_store_pd(bi + 4, iv[1]);
  for (int l = 0; l < 8; ++l)
    if (bd[l] < *best || (bd[l] == *best && bi[l] < *bid)) *best = bd[l], *bid = bi[l];
}

struct Kernels {
  const char* name;
  PointGrid::ScanFn scatter;  // the block scan with the scatter (only NearestMutual uses the kernels)
};
const Kernels kSse2{"sse2", ScanSse2};
const Kernels kAvx2{"avx2", ScanAvx2};

const Kernels* KernelsFor(GridKernel k) {
  const bool avx2 = CpuHasAvx2();
  switch (k) {
    case GridKernel::kBest: return avx2 ? &kAvx2 : &kSse2;
    case GridKernel::kSse2: return &kSse2;
    case GridKernel::kAvx2: return avx2 ? &kAvx2 : nullptr;
  }
  return nullptr;
}

}  // namespace

bool GridAvx2Available() { return KernelsFor(GridKernel::kAvx2) != nullptr; }

PointGrid::PointGrid() { SetKernel(GridKernel::kBest); }

void PointGrid::SetKernel(GridKernel k) {
  const Kernels* ks = KernelsFor(k);
  if (ks == nullptr) InvalidArgument("point_grid.kernel", "avx2", "this CPU lacks AVX2 (use best or sse2)");
  kernel_name_ = ks->name;
  scan_scatter_ = ks->scatter;
}

void PointGrid::Build(const Points& P, int count, double cell, double cells_per_point) {
  const int n = count < 0 ? static_cast<int>(P.cols()) : count;
  SB_CHECK(n <= P.cols());
  if (!(cell >= 0) || !std::isfinite(cell)) InvalidArgument("point_grid.cell", cell, "must be finite and >= 0 [m] (0 = auto)");
  if (!(cells_per_point > 0) || !std::isfinite(cells_per_point))
    InvalidArgument("point_grid.cells_per_point", cells_per_point, "must be finite and > 0");
  index_.resize(n);
  // + kPad: the block scan reads whole chunks of 4 past a run's end (masked off).
  for (auto* v : {&xs_, &ys_, &zs_, &ids_}) v->resize(static_cast<size_t>(n) + kPad, 0.0);
  xyz_.resize(3 * static_cast<size_t>(n));
  if (n == 0) {
    n_[0] = n_[1] = n_[2] = 0;
    start_.assign(1, 0);
    return;
  }
  Vec3 lo = P.col(0), hi = P.col(0);
  for (int j = 0; j < n; ++j) {
    const auto p = P.col(j);
    if (!p.allFinite()) InvalidArgument("point_grid.points[" + std::to_string(j) + "]", "non-finite", "must be finite");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec3 ext = hi - lo;
  h_ = cell > 0 ? cell : AutoCell(ext, std::max(1.0, cells_per_point * n));
  while (CellCount(ext, h_) > kMaxCells) h_ *= 1.25;
  inv_h_ = 1.0 / h_;
  origin_ = lo;
  for (int a = 0; a < 3; ++a) n_[a] = static_cast<int>(std::floor(ext[a] * inv_h_)) + 1;
  const size_t cells = static_cast<size_t>(n_[0]) * n_[1] * n_[2];
  // Counting sort by cell index (x fastest): a run of cells along x is a contiguous range.
  // Counts, inclusive prefix sums (start_[c] = end of cell c), then a backward fill that
  // decrements each cell's end to its begin: stable (within a cell the columns stay in
  // increasing order) and one pass over the cells fewer than a forward fill with a shift.
  start_.assign(cells + 1, 0);
  cell_of_.resize(n);
  for (int j = 0; j < n; ++j) {
    const int c = CellCoord(P(0, j), 0) + n_[0] * (CellCoord(P(1, j), 1) + n_[1] * CellCoord(P(2, j), 2));
    cell_of_[j] = c;
    ++start_[c];
  }
  for (size_t c = 1; c < cells; ++c) start_[c] += start_[c - 1];
  start_[cells] = n;
  for (int j = n - 1; j >= 0; --j) {
    const int s = --start_[cell_of_[j]];
    index_[s] = j;
    ids_[s] = j;
    xs_[s] = P(0, j), ys_[s] = P(1, j), zs_[s] = P(2, j);
    xyz_[3 * s] = P(0, j), xyz_[3 * s + 1] = P(1, j), xyz_[3 * s + 2] = P(2, j);
  }
}

// Can anything outside the cube of Chebyshev radius k (cells) around cell c be nearer to qa
// than `best`? Faces at the grid's edge are closed: nothing lies beyond them.
inline bool PointGrid::Done(const int* c, const double* qa, int k, double best) const {
  double bound = std::numeric_limits<double>::infinity();
  bool open = false;
  for (int a = 0; a < 3; ++a) {
    if (c[a] - k > 0) open = true, bound = std::min(bound, qa[a] - (origin_[a] + (c[a] - k) * h_));
    if (c[a] + k < n_[a] - 1) open = true, bound = std::min(bound, origin_[a] + (c[a] + k + 1) * h_ - qa[a]);
  }
  if (!open) return true;
  bound -= 1e-9 * h_;  // the rounding of the cell coordinate
  return bound > 0 && best <= bound * bound;
}

// NearestMutual's 3×3×3 cells around c (one contiguous x-run per y, z; with cells about as
// big as the point spacing this is the whole search for almost every query), vectorised: the
// query's own nearest, and the query (column j) offered to every point read as its nearest.
void PointGrid::ScanBlock(const int* c, const double* qa, double* best, int* bi, int j, double* sb, double* sj) const {
  const int nx = n_[0], ny = n_[1], nz = n_[2];
  const int x0 = std::max(0, c[0] - 1), x1 = std::min(nx - 1, c[0] + 1);
  const int y0 = std::max(0, c[1] - 1), y1 = std::min(ny - 1, c[1] + 1);
  const int z0 = std::max(0, c[2] - 1), z1 = std::min(nz - 1, c[2] + 1);
  int ab[18], nr = 0;
  for (int z = z0; z <= z1; ++z)
    for (int y = y0; y <= y1; ++y, ++nr) {
      const int row = nx * (y + ny * z);
      ab[2 * nr] = start_[row + x0], ab[2 * nr + 1] = start_[row + x1 + 1];
    }
  // The lanes carry the column index as a double (exact below 2^53); none yet: +inf.
  double bid = *bi < 0 ? kInf : *bi;
  const Soa g{xs_.data(), ys_.data(), zs_.data(), ids_.data(), sb, sj};
  scan_scatter_(g, ab, nr, qa, best, &bid, j);
  if (bid < kInf) *bi = static_cast<int>(bid);
}

int PointGrid::Nearest(const Vec3& q, double* dist2, double max_dist) const {
  if (index_.empty()) return -1;
  const double qa[3] = {q.x(), q.y(), q.z()};
  const int c[3] = {CellCoord(qa[0], 0), CellCoord(qa[1], 1), CellCoord(qa[2], 2)};
  double best = max_dist > 0 ? max_dist * max_dist : std::numeric_limits<double>::infinity();
  int bi = -1;
  // The 3×3×3 cells, scalar and inline, on the interleaved copy (one stream): for one query
  // the vector kernels measured slower (micro: nn_grid 1.0–1.27×, icp 1.1×), the structure of
  // arrays and an out-of-line scan ~1.08×: at 8 cells per point a run holds 0–3 points.
  const int nx = n_[0], ny = n_[1], nz = n_[2];
  const double qx = qa[0], qy = qa[1], qz = qa[2];
  const int x0 = std::max(0, c[0] - 1), x1 = std::min(nx - 1, c[0] + 1);
  const int y0 = std::max(0, c[1] - 1), y1 = std::min(ny - 1, c[1] + 1);
  const int z0 = std::max(0, c[2] - 1), z1 = std::min(nz - 1, c[2] + 1);
  for (int z = z0; z <= z1; ++z)
    for (int y = y0; y <= y1; ++y) {
      const int row = nx * (y + ny * z);
      for (int s = start_[row + x0], s1 = start_[row + x1 + 1]; s < s1; ++s) {
        const double dx = xyz_[3 * s] - qx, dy = xyz_[3 * s + 1] - qy, dz = xyz_[3 * s + 2] - qz;
        const double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < best || (d2 == best && (bi < 0 || index_[s] < bi))) best = d2, bi = index_[s];
      }
    }
  if (Done(c, qa, 1, best)) return Finish(bi, best, dist2);
  return Beyond(c, qa, best, bi, dist2);
}

int PointGrid::Beyond(const int* c, const double* qa, double best, int bi, double* dist2) const {
  if (Done(c, qa, 1, best)) return Finish(bi, best, dist2);
  const double qx = qa[0], qy = qa[1], qz = qa[2];
  auto scan = [&](int s0, int s1) {
    for (int s = s0; s < s1; ++s) {
      const double dx = xyz_[3 * s] - qx, dy = xyz_[3 * s + 1] - qy, dz = xyz_[3 * s + 2] - qz;
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 < best || (d2 == best && (bi < 0 || index_[s] < bi))) best = d2, bi = index_[s];
    }
  };
  const int nx = n_[0], ny = n_[1], nz = n_[2];
  // Nothing found yet: grow shells of Chebyshev radius k until a point turns up (a whole
  // x-run is one range, so a shell costs O(k²) lookups, not O(k³)).
  for (int k = 2; bi < 0; ++k) {
    const int x0 = std::max(0, c[0] - k), x1 = std::min(nx - 1, c[0] + k);
    const int y0 = std::max(0, c[1] - k), y1 = std::min(ny - 1, c[1] + k);
    const int z0 = std::max(0, c[2] - k), z1 = std::min(nz - 1, c[2] + k);
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y) {
        const int row = nx * (y + ny * z);
        if (std::abs(z - c[2]) == k || std::abs(y - c[1]) == k) {
          scan(start_[row + x0], start_[row + x1 + 1]);
        } else {
          if (c[0] - k >= 0) scan(start_[row + c[0] - k], start_[row + c[0] - k + 1]);
          if (c[0] + k < nx) scan(start_[row + c[0] + k], start_[row + c[0] + k + 1]);
        }
      }
    if (Done(c, qa, k, best)) return Finish(bi, best, dist2);
  }
  // A candidate at distance r = √best: anything nearer lies in the cells that meet the ball
  // of radius r around q. Visit exactly those rows, each trimmed to the ball's x extent
  // (r widened by a hair against rounding; rescanning the first cells is harmless).
  const double r = std::sqrt(best) * (1 + 1e-12) + 1e-300;
  auto slab = [&](double x, int a, int cell) {  // distance from x to cell `cell` on axis a
    const double lo = origin_[a] + cell * h_;
    return x < lo ? lo - x : (x > lo + h_ ? x - lo - h_ : 0.0);
  };
  const int z0 = CellCoord(qz - r, 2), z1 = CellCoord(qz + r, 2);
  for (int z = z0; z <= z1; ++z) {
    const double dz = slab(qz, 2, z), rz2 = r * r - dz * dz;
    if (rz2 < 0) continue;
    const double ry = std::sqrt(rz2);
    const int y0 = CellCoord(qy - ry, 1), y1 = CellCoord(qy + ry, 1);
    for (int y = y0; y <= y1; ++y) {
      const double dy = slab(qy, 1, y), rx2 = rz2 - dy * dy;
      if (rx2 < 0) continue;
      const double rx = std::sqrt(rx2);
      const int row = nx * (y + ny * z);
      scan(start_[row + CellCoord(qx - rx, 0)], start_[row + CellCoord(qx + rx, 0) + 1]);
    }
  }
  return Finish(bi, best, dist2);
}

int PointGrid::NearestMutual(const Points& Q, int count, int* q_nn, int* p_nn, MutualScratch* scratch) const {
  const int m = count < 0 ? static_cast<int>(Q.cols()) : count;
  const int n = Size();
  SB_CHECK(m <= Q.cols());
  SB_CHECK((m == 0 || q_nn != nullptr) && (n == 0 || p_nn != nullptr) && scratch != nullptr && &scratch->q_grid != this);
  if (n == 0 || m == 0) {
    std::fill(q_nn, q_nn + (n == 0 ? m : 0), -1);
    std::fill(p_nn, p_nn + (m == 0 ? n : 0), -1);
    return 0;
  }
  // Pass 1, per query j: its own search (Nearest, unchanged), and while reading the 3×3×3
  // cells each point there records its nearest query so far (sb/si by sorted slot).
  std::vector<double>& sb = scratch->sb;
  std::vector<double>& sj = scratch->sj;
  sb.assign(n + kPad, kInf);
  sj.assign(n + kPad, -1.0);
  PointGrid* q_grid = &scratch->q_grid;
  for (int j = 0; j < m; ++j) {
    const double qa[3] = {Q(0, j), Q(1, j), Q(2, j)};
    if (!(std::isfinite(qa[0]) && std::isfinite(qa[1]) && std::isfinite(qa[2])))
      InvalidArgument("point_grid.queries[" + std::to_string(j) + "]", "non-finite", "must be finite");
    const int c[3] = {CellCoord(qa[0], 0), CellCoord(qa[1], 1), CellCoord(qa[2], 2)};
    double best = std::numeric_limits<double>::infinity();
    int bi = -1;
    ScanBlock(c, qa, &best, &bi, j, sb.data(), sj.data());
    q_nn[j] = Beyond(c, qa, best, bi, nullptr);
  }
  // Pass 2, per point p: the queries that read p are exactly those whose (clamped) cell lies
  // within one cell of p's, i.e. every query inside p's own 3×3×3 cube; one outside it lies
  // beyond an open face of that cube (a query clamped across the grid's edge counts as in
  // the edge cell). So if p's best is no farther than those faces (Done(1), the test a query
  // ends with), no unread query is as near and the recorded j is exact, ties included.
  // The rest (p far from every query) search a grid over Q.
  // By cell (the points are sorted by cell, so c is each point's own cell without CellCoord).
  int fallback = 0;
  int c[3], cell = 0;
  for (c[2] = 0; c[2] < n_[2]; ++c[2])
    for (c[1] = 0; c[1] < n_[1]; ++c[1])
      for (c[0] = 0; c[0] < n_[0]; ++c[0], ++cell)
        for (int s = start_[cell]; s < start_[cell + 1]; ++s) {
          const double pa[3] = {xs_[s], ys_[s], zs_[s]};
          if (sj[s] >= 0 && Done(c, pa, 1, sb[s])) {
            p_nn[index_[s]] = static_cast<int>(sj[s]);
            continue;
          }
          if (fallback++ == 0) q_grid->Build(Q, m);
          p_nn[index_[s]] = q_grid->Nearest(Vec3(pa[0], pa[1], pa[2]));
        }
  return fallback;
}

int PointGrid::Finish(int bi, double best, double* dist2) {
  if (bi >= 0 && dist2) *dist2 = best;
  return bi;
}

}  // namespace sb::tracking
