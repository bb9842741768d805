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

/// Which vector kernel scans a query's 3×3×3 cells in NearestMutual (Nearest is scalar: its
/// runs are too short): the same answers bit for bit (tests and measurements choose).
/// kBest: AVX2 (no FMA) when the CPU has it (checked at run time), else SSE2.
enum class GridKernel { kBest, kSse2, kAvx2 };
/// Whether this CPU runs the AVX2 kernel.
bool GridAvx2Available();

struct MutualScratch;

class PointGrid {
 public:
  PointGrid();
  /// std::invalid_argument (point_grid.kernel) for kAvx2 on a CPU without AVX2.
  void SetKernel(GridKernel k);
  const char* KernelName() const { return kernel_name_; }  ///< "avx2" or "sse2"

  /// (Re)builds over the first `count` columns of P (all if count < 0); copies them (P may
  /// change afterwards). cell > 0: the cell edge [m]; 0: automatic, from the box and the
  /// point count (about `kCellsPerPoint` cells per point, flat axes get one cell; measured on
  /// the micro sheet: 98 % of the queries end in the first 3×3×3 cells, 13 points read each).
  /// cells_per_point (> 0): the automatic cell's target instead of kCellsPerPoint.
  /// Precondition: the columns are finite (checked: std::invalid_argument names the column).
  void Build(const Points& P, int count = -1, double cell = 0.0, double cells_per_point = kCellsPerPoint);
  int Size() const { return static_cast<int>(index_.size()); }
  double CellSize() const { return h_; }

  /// Index (column of P) of the nearest point to q and its squared distance [m²]. With
  /// max_dist > 0 only points within max_dist count (cheaper for far queries); -1 when none
  /// (or the grid is empty), *dist2 then unchanged.
  int Nearest(const Vec3& q, double* dist2 = nullptr, double max_dist = 0.0) const;

  /// Both directions between this grid's points P and the first `count` columns of Q (all
  /// if count < 0) in one pass, exactly (index, ties = lowest index) what two grids give:
  ///   q_nn[j] = Nearest(Q.col(j))                       (index into P; count slots),
  ///   p_nn[i] = nearest column of Q to P.col(i)        (index into Q; Size() slots).
  /// The second direction comes from the first's reads (each point read by a query keeps its
  /// nearest query), certified per point by the same cube test a query ends with; only the
  /// points no query came near enough to search scratch->q_grid (built over Q then). Returns
  /// how many points did. -1 entries when the other set is empty. Queries must be finite
  /// (std::invalid_argument names the column). Writes only *scratch (the caller's, one per
  /// thread), never this grid.
  int NearestMutual(const Points& Q, int count, int* q_nn, int* p_nn, MutualScratch* scratch) const;

  static constexpr double kCellsPerPoint = 8.0;

  /// The sorted points as structure of arrays, and NearestMutual's per-point scratch
  /// (internal: what the scan kernels read and write).
  struct Soa {
    const double *x, *y, *z, *id;
    double *sb, *sj;
  };
  using ScanFn = void (*)(const Soa&, const int* ranges, int n_ranges, const double* q, double* best,
                          double* best_index, double j);

 private:
  static constexpr int kPad = 4;
  /// Clamped: queries outside the box start from the nearest boundary cell. Inline and by
  /// truncation (c ≥ 0 there, so truncation is floor; negatives clamp to 0 either way): the
  /// same cells as std::floor, which GCC -O2 expands to ~10 instructions without SSE4.1.
  int CellCoord(double x, int a) const {
    const double c = (x - origin_[a]) * inv_h_;
    return !(c >= 0) ? 0 : (c >= n_[a] ? n_[a] - 1 : static_cast<int>(c));
  }
  static int Finish(int bi, double best, double* dist2);
  bool Done(const int* c, const double* qa, int k, double best) const;
  void ScanBlock(const int* c, const double* qa, double* best, int* bi, int j, double* sb, double* sj) const;
  int Beyond(const int* c, const double* qa, double best, int bi, double* dist2) const;

  Vec3 origin_ = Vec3::Zero();
  double h_ = 1.0, inv_h_ = 1.0;
  int n_[3] = {0, 0, 0};
  std::vector<int> start_;      // cell c holds sorted points [start_[c], start_[c + 1])
  std::vector<double> xyz_;     // sorted points, 3 per point (Nearest's scalar scan)
  std::vector<double> xs_, ys_, zs_;  // the same as structure of arrays, + kPad entries (kernels)
  std::vector<double> ids_;     // sorted -> column of P, as a double (for the vector kernels)
  std::vector<int> index_;      // sorted -> column of P
  std::vector<int> cell_of_;    // scratch: cell of each input point
  const char* kernel_name_ = "";
  ScanFn scan_scatter_ = nullptr;
};

/// The caller-owned work space of PointGrid::NearestMutual (reused across frames: no
/// allocation once grown).
struct MutualScratch {
  PointGrid q_grid;            ///< over Q, built only for the points no query certified
  std::vector<double> sb, sj;  ///< per sorted point: the nearest query's d² and its column (as a double)
};

}  // namespace sb::tracking
