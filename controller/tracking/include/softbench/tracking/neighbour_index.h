#pragma once
/// The tracker's nearest-neighbour index over the columns of a Points matrix, built once per
/// frame and queried many times (ICP, both directions of the correspondences). It holds up to
/// three structures, each built explicitly for the queries it answers (Build / Prepare), so
/// that a frame pays only for the ones it uses and the queries are const and never build:
///  - kNearest → Nearest: exact, on a uniform grid (point_grid.h). Measured on the micro sheet
///    frame (softbench_micro, controller/tracking/README.md) faster than nanoflann's k-d tree
///    both to build and to query, for the same answers (ties aside: the grid returns the
///    lowest index).
///  - kMutual → NearestMutual: both directions of the correspondences on a coarser grid of its
///    own (kMutualCellsPerPoint), see PointGrid::NearestMutual.
///  - kKNearest → KNearest: a nanoflann k-d tree behind a PIMPL (nanoflann stays a private
///    dependency); only the rest-normal estimation uses it. nanoflann rather than PCL's
///    KdTreeFLANN: Debian's PCL build pays a few µs of OpenMP overhead per query.
/// Queries write only the caller's scratch; Build/Prepare must not run while another thread queries.
#include <memory>

#include "softbench/common/check.h"
#include "softbench/common/geometry.h"
#include "softbench/tracking/point_grid.h"

namespace sb::tracking {

class NeighbourIndex {
 public:
  /// The structures to build (a bit set).
  enum Query : unsigned { kNearest = 1u, kMutual = 2u, kKNearest = 4u };

  NeighbourIndex();
  ~NeighbourIndex();
  NeighbourIndex(NeighbourIndex&&) noexcept;
  NeighbourIndex& operator=(NeighbourIndex&&) noexcept;

  /// (Re)builds over the first `count` columns of P (all if count < 0) the structures for
  /// `queries`. P must outlive the queries and must not change until the next Build (the
  /// structures reference it). Columns must be finite (std::invalid_argument names the column).
  void Build(const Points& P, int count = -1, unsigned queries = kNearest);
  /// Builds the structures for `queries` not built yet over the same points.
  void Prepare(unsigned queries);
  int Size() const { return size_; }

  /// Index of the nearest column to q and its squared distance [m²]; -1 if the index is
  /// empty. max_dist > 0: only columns within max_dist [m] count (-1 if none; cheaper).
  /// Precondition: kNearest prepared.
  int Nearest(const Vec3& q, double* dist2 = nullptr, double max_dist = 0.0) const {
    SB_CHECK(built_ & kNearest);
    return grid_.Nearest(q, dist2, max_dist);
  }
  /// Both directions against the first `count` columns of Q at once (PointGrid::NearestMutual):
  /// q_nn[j] = Nearest(Q.col(j)), p_nn[i] = the nearest column of Q to column i of the indexed
  /// set, exactly as two separate indexes answer; *scratch: the caller's work space. Returns the
  /// fallback count.
  /// Precondition: kMutual prepared.
  int NearestMutual(const Points& Q, int count, int* q_nn, int* p_nn, MutualScratch* scratch) const {
    SB_CHECK(built_ & kMutual);
    return mutual_.NearestMutual(Q, count, q_nn, p_nn, scratch);
  }
  /// Cells per point of the NearestMutual grid: coarser than Nearest's (kCellsPerPoint = 8,
  /// the one-query optimum) because here a point's own 3×3×3 cube must contain its nearest
  /// query, and wider cells certify more points (micro sheet: 5 of 3899 points fall back
  /// at about 1 cell per point, 1457 at 8) at the price of more points read per query.
  static constexpr double kMutualCellsPerPoint = 1.0;
  /// Up to k nearest (sorted by distance); returns how many were found. idx/dist2 hold k slots.
  /// Precondition: kKNearest prepared.
  int KNearest(const Vec3& q, int k, int* idx, double* dist2) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PointGrid grid_, mutual_;
  unsigned built_ = 0;  // the Query bits whose structures match the current points
  int size_ = 0;
};

}  // namespace sb::tracking
