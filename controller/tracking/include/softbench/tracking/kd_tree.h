#pragma once
/// A 3D k-d tree over the columns of a Points matrix (nanoflann behind a PIMPL, so that
/// nanoflann stays a private dependency). Built once per frame, queried many times.
/// Measured in ../shared/notes/render-pcl-solvers.md §2.2: Debian's PCL KdTreeFLANN pays
/// ~3 µs of OpenMP overhead per query; nanoflann does not.
#include <memory>

#include "softbench/common/geometry.h"

namespace sb::tracking {

class PointKdTree {
 public:
  PointKdTree();
  ~PointKdTree();
  PointKdTree(PointKdTree&&) noexcept;
  PointKdTree& operator=(PointKdTree&&) noexcept;

  /// (Re)builds over the first `count` columns of P (all if count < 0). P must outlive the
  /// queries and must not change until the next Build (the tree references it, no copy).
  /// Columns must be finite.
  void Build(const Points& P, int count = -1);
  int Size() const { return size_; }

  /// Index of the nearest column to q and its squared distance [m²]; -1 if the tree is empty.
  int Nearest(const Vec3& q, double* dist2 = nullptr) const;
  /// Up to k nearest (sorted by distance); returns how many were found. idx/dist2 hold k slots.
  int KNearest(const Vec3& q, int k, int* idx, double* dist2) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int size_ = 0;
};

}  // namespace sb::tracking
