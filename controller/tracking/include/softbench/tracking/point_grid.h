#pragma once
/// Exact nearest-neighbour queries on a uniform grid of cubic cells over the bounding box of
/// a point set (the columns of a Points matrix). The tracker's point sets are surface samples
/// a few mm apart (the 5 mm voxelised cloud, the visible object points), so with ~2–4 points
/// per occupied cell a query reads the 3×3×3 cells around it and stops: O(1) per query and
/// an O(n + cells) rebuild per frame (counting sort, no allocation once grown). Measured in
/// softbench_micro against nanoflann's k-d tree: see controller/tracking/README.md.
///
/// The search reads the 3×3×3 cells around the query's cell and stops when the best distance
/// found is no larger than the distance from the query to the outside of that cube; else it
/// grows shells until a candidate turns up and then visits every cell that meets the ball of
/// the candidate's radius. So the answer is the exact nearest point (ties: the lowest column
/// index), also for queries outside the box. Units: those of the points [m].
#include <cstdint>
#include <vector>

#include "softbench/common/geometry.h"

namespace sb::tracking {

class PointGrid {
 public:
  /// (Re)builds over the first `count` columns of P (all if count < 0); copies them (P may
  /// change afterwards). cell > 0: the cell edge [m]; 0: automatic, from the box and the
  /// point count (about `kCellsPerPoint` cells per point, flat axes get one cell; measured on
  /// the micro sheet: 98 % of the queries end in the first 3×3×3 cells, 13 points read each).
  /// Precondition: the columns are finite (checked: std::invalid_argument names the column).
  void Build(const Points& P, int count = -1, double cell = 0.0);
  int Size() const { return static_cast<int>(index_.size()); }
  double CellSize() const { return h_; }

  /// Index (column of P) of the nearest point to q and its squared distance [m²]. With
  /// max_dist > 0 only points within max_dist count (cheaper for far queries); -1 when none
  /// (or the grid is empty), *dist2 then unchanged.
  int Nearest(const Vec3& q, double* dist2 = nullptr, double max_dist = 0.0) const;

  /// Nearest(Q.col(j), &dist2[j], max_dist) for j < count (all columns if count < 0), into
  /// out[j] (dist2 may be null; else dist2[j] is left unchanged where out[j] = -1): the SAME
  /// answers (index, ties, squared distance bit for bit).
  /// Queries in the given order (bucketing them by cell measured slower, see the .cpp).
  /// Queries must be finite.
  void NearestBatch(const Points& Q, int count, int* out, double* dist2 = nullptr, double max_dist = 0.0) const;

  static constexpr double kCellsPerPoint = 8.0;

 private:
  /// Clamped: queries outside the box start from the nearest boundary cell. Inline and by
  /// truncation (c ≥ 0 there, so truncation is floor; negatives clamp to 0 either way): the
  /// same cells as std::floor, which GCC -O2 expands to ~10 instructions without SSE4.1.
  int CellCoord(double x, int a) const {
    const double c = (x - origin_[a]) * inv_h_;
    return !(c >= 0) ? 0 : (c >= n_[a] ? n_[a] - 1 : static_cast<int>(c));
  }
  static int Finish(int bi, double best, double* dist2);

  Vec3 origin_ = Vec3::Zero();
  double h_ = 1.0, inv_h_ = 1.0;
  int n_[3] = {0, 0, 0};
  std::vector<int> start_;      // cell c holds sorted points [start_[c], start_[c + 1])
  std::vector<double> xyz_;     // sorted points, 3 per point
  std::vector<int> index_;      // sorted -> column of P
  std::vector<int> cell_of_;    // scratch: cell of each input point
};

}  // namespace sb::tracking
