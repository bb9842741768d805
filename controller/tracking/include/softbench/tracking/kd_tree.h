#pragma once
/// The tracker's nearest-neighbour index over the columns of a Points matrix, built once per
/// frame and queried many times (ICP, both directions of the correspondences).
///  - Nearest: exact, on a uniform grid (point_grid.h). Measured on the micro sheet frame
///    (softbench_micro, controller/tracking/README.md) faster than nanoflann's k-d tree both
///    to build and to query, for the same answers (ties aside: the grid returns the lowest index).
///  - KNearest: nanoflann k-d tree behind a PIMPL (nanoflann stays a private dependency),
///    built on the first KNearest after a Build (only the rest-normal estimation uses it).
/// The name is historical (the whole index was a k-d tree). Notes on k-d trees:
/// ../shared/notes/render-pcl-solvers.md §2.2 (Debian's PCL KdTreeFLANN pays ~3 µs of
/// OpenMP overhead per query; nanoflann does not). Not thread-safe (KNearest builds lazily).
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
  /// Columns must be finite.
  void Build(const Points& P, int count = -1);
  int Size() const { return size_; }

  /// Index of the nearest column to q and its squared distance [m²]; -1 if the index is
  /// empty. max_dist > 0: only columns within max_dist [m] count (-1 if none; cheaper).
  int Nearest(const Vec3& q, double* dist2 = nullptr, double max_dist = 0.0) const { return grid_.Nearest(q, dist2, max_dist); }
  /// Nearest for the first `count` columns of Q (all if count < 0) at once: out[j] (and
  /// dist2[j] if dist2) exactly as Nearest(Q.col(j), ...) gives them, faster (see
  /// PointGrid::NearestBatch). out (and dist2) hold count slots.
  void NearestBatch(const Points& Q, int count, int* out, double* dist2 = nullptr, double max_dist = 0.0) const {
    grid_.NearestBatch(Q, count, out, dist2, max_dist);
  }
  /// Up to k nearest (sorted by distance); returns how many were found. idx/dist2 hold k slots.
  int KNearest(const Vec3& q, int k, int* idx, double* dist2) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PointGrid grid_;
  int size_ = 0;
};

}  // namespace sb::tracking
