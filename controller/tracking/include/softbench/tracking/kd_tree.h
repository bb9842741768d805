#pragma once
/// The tracker's nearest-neighbour index over the columns of a Points matrix, built once per
/// frame and queried many times (ICP, both directions of the correspondences).
///  - Nearest: exact, on a uniform grid (point_grid.h). Measured on the micro sheet frame
///    (softbench_micro, controller/tracking/README.md) faster than nanoflann's k-d tree both
///    to build and to query, for the same answers (ties aside: the grid returns the lowest index).
///  - NearestMutual: both directions of the correspondences on a coarser grid of its own
///    (kMutualCellsPerPoint), see PointGrid::NearestMutual.
///  Each grid is built on its first query after a Build (a frame that only needs one pays
///  for one).
///  - KNearest: nanoflann k-d tree behind a PIMPL (nanoflann stays a private dependency),
///    built on the first KNearest after a Build (only the rest-normal estimation uses it).
/// The name is historical (the whole index was a k-d tree). nanoflann, not PCL's KdTreeFLANN:
/// Debian's PCL build pays ~3 µs of OpenMP overhead per query, nanoflann does not. Not thread-safe (the grids and KNearest
/// build lazily, in const queries).
#include <memory>

#include "softbench/common/geometry.h"
#include "softbench/tracking/point_grid.h"

namespace sb::tracking {

class PointKdTree {
 public:
  PointKdTree();
  ~PointKdTree();
  PointKdTree(PointKdTree&&) noexcept;
  PointKdTree& operator=(PointKdTree&&) noexcept;

  /// (Re)builds over the first `count` columns of P (all if count < 0). P must outlive the
  /// queries and must not change until the next Build (the k-d tree references it).
  /// Columns must be finite (checked here: std::invalid_argument names the column).
  void Build(const Points& P, int count = -1);
  int Size() const { return size_; }

  /// Index of the nearest column to q and its squared distance [m²]; -1 if the index is
  /// empty. max_dist > 0: only columns within max_dist [m] count (-1 if none; cheaper).
  int Nearest(const Vec3& q, double* dist2 = nullptr, double max_dist = 0.0) const {
    if (!grid_built_) BuildGrid(&grid_, PointGrid::kCellsPerPoint), grid_built_ = true;
    return grid_.Nearest(q, dist2, max_dist);
  }
  /// Both directions against the first `count` columns of Q at once (PointGrid::NearestMutual):
  /// q_nn[j] = Nearest(Q.col(j)), p_nn[i] = the nearest column of Q to column i of the indexed
  /// set, exactly as two separate indexes answer; q_grid: scratch. Returns the fallback count.
  int NearestMutual(const Points& Q, int count, int* q_nn, int* p_nn, PointGrid* q_grid) const {
    if (!mutual_built_) BuildGrid(&mutual_, kMutualCellsPerPoint), mutual_built_ = true;
    return mutual_.NearestMutual(Q, count, q_nn, p_nn, q_grid);
  }
  /// Cells per point of the NearestMutual grid: coarser than Nearest's (kCellsPerPoint = 8,
  /// the one-query optimum) because here a point's own 3×3×3 cube must contain its nearest
  /// query, and wider cells certify more points (micro sheet: 5 of 3899 points fall back
  /// at about 1 cell per point, 1457 at 8) at the price of more points read per query.
  static constexpr double kMutualCellsPerPoint = 1.0;
  /// Up to k nearest (sorted by distance); returns how many were found. idx/dist2 hold k slots.
  int KNearest(const Vec3& q, int k, int* idx, double* dist2) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  void BuildGrid(PointGrid* g, double cells_per_point) const;
  mutable PointGrid grid_, mutual_;
  mutable bool grid_built_ = false, mutual_built_ = false;
  int size_ = 0;
};

}  // namespace sb::tracking
