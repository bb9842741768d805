#include "softbench/tracking/point_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "softbench/common/check.h"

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

}  // namespace


void PointGrid::Build(const Points& P, int count, double cell) {
  const int n = count < 0 ? static_cast<int>(P.cols()) : count;
  SB_CHECK(n <= P.cols());
  if (!(cell >= 0) || !std::isfinite(cell)) InvalidArgument("point_grid.cell", cell, "must be finite and >= 0 [m] (0 = auto)");
  index_.resize(n);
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
  h_ = cell > 0 ? cell : AutoCell(ext, std::max(1.0, kCellsPerPoint * n));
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
    xyz_[3 * s] = P(0, j), xyz_[3 * s + 1] = P(1, j), xyz_[3 * s + 2] = P(2, j);
  }
}

int PointGrid::Nearest(const Vec3& q, double* dist2, double max_dist) const {
  if (index_.empty()) return -1;
  const double qx = q.x(), qy = q.y(), qz = q.z();
  const int c[3] = {CellCoord(qx, 0), CellCoord(qy, 1), CellCoord(qz, 2)};
  double best = max_dist > 0 ? max_dist * max_dist : std::numeric_limits<double>::infinity();
  int bi = -1;
  auto scan = [&](int s0, int s1) {
    for (int s = s0; s < s1; ++s) {
      const double dx = xyz_[3 * s] - qx, dy = xyz_[3 * s + 1] - qy, dz = xyz_[3 * s + 2] - qz;
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 < best || (d2 == best && (bi < 0 || index_[s] < bi))) best = d2, bi = index_[s];
    }
  };
  const int nx = n_[0], ny = n_[1], nz = n_[2];
  const double qa[3] = {qx, qy, qz};
  // Cube of Chebyshev radius k searched: can anything outside it be nearer than `best`?
  auto done = [&](int k) {
    double bound = std::numeric_limits<double>::infinity();
    bool open = false;
    for (int a = 0; a < 3; ++a) {
      // Faces at the grid's edge are closed: nothing lies beyond them.
      if (c[a] - k > 0) open = true, bound = std::min(bound, qa[a] - (origin_[a] + (c[a] - k) * h_));
      if (c[a] + k < n_[a] - 1) open = true, bound = std::min(bound, origin_[a] + (c[a] + k + 1) * h_ - qa[a]);
    }
    if (!open) return true;
    bound -= 1e-9 * h_;  // the rounding of the cell coordinate
    return bound > 0 && best <= bound * bound;
  };
  // First the 3×3×3 cells around q (one contiguous x-run per y, z): with cells about as big
  // as the point spacing this is the whole search for almost every query.
  {
    const int x0 = std::max(0, c[0] - 1), x1 = std::min(nx - 1, c[0] + 1);
    const int y0 = std::max(0, c[1] - 1), y1 = std::min(ny - 1, c[1] + 1);
    const int z0 = std::max(0, c[2] - 1), z1 = std::min(nz - 1, c[2] + 1);
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y) {
        const int row = nx * (y + ny * z);
        scan(start_[row + x0], start_[row + x1 + 1]);
      }
  }
  if (done(1)) return Finish(bi, best, dist2);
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
    if (done(k)) return Finish(bi, best, dist2);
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

void PointGrid::NearestBatch(const Points& Q, int count, int* out, double* dist2, double max_dist) const {
  const int m = count < 0 ? static_cast<int>(Q.cols()) : count;
  SB_CHECK(m <= Q.cols());
  if (m > 0) SB_CHECK(out);
  // In the given order: bucketing the queries by cell (or 2×2×2 block) and scanning each
  // bucket's gathered neighbourhood once was measured slower on the tracker's workloads
  // (about 3 cloud points per visible point's cell, 1 visible point per cloud cell: the sort
  // costs more than the shared row lookups save; controller/tracking/README.md, session 5b).
  for (int j = 0; j < m; ++j) out[j] = Nearest(Q.col(j), dist2 ? dist2 + j : nullptr, max_dist);
}

int PointGrid::Finish(int bi, double best, double* dist2) {
  if (bi >= 0 && dist2) *dist2 = best;
  return bi;
}

}  // namespace sb::tracking
