#pragma once
/// Step 2 of the tracking pipeline (paper §IV-B): rigid ICP of the visible object points
/// p_v onto the filtered cloud d_f.
#include <string>
#include <vector>

#include "softbench/common/geometry.h"
#include "softbench/tracking/neighbour_index.h"

namespace sb::tracking {

enum class IcpMetric {
  kPointToPoint,  ///< closed-form (Umeyama/Kabsch) step; slides slowly along sheets.
  kPointToPlane,  ///< Gauss–Newton on n·(q − x) with the model normals, plus a small
                  ///< point-to-point term (weight `point_weight`) for the tangential DOFs.
};

struct IcpOptions {
  IcpMetric metric = IcpMetric::kPointToPlane;
  int max_iterations = 20;
  double max_distance = 0.03;      ///< reject pairs farther apart [m]
  /// Stop when the step moves every point < tolerance [m]. Measured (tracking_bench): ~12
  /// iterations per frame on the noisy rope/sheet at 1e-5, 6–8 at 1e-4 (ICP ~1.2 -> ~0.56 ms),
  /// but 1e-4 slowed the free objects' and the start offset's recovery in the scripted tests.
  double tolerance = 1e-5;
  /// Use at most this many source points (an even stride over them); 0 = all. The rigid
  /// pre-alignment needs far fewer points than the deformation step.
  int max_points = 300;
  double point_weight = 0.1;       ///< point-to-plane only: weight of the point-to-point term [-]
  /// IcpResult::uncovered counts source points with no target point within this [m].
  double coverage_distance = 0.01;
  int min_pairs = 6;               ///< fewer pairs than this: stop (result.ok = false)
  void Validate(const std::string& prefix = "icp") const;
};

struct IcpResult {
  Isometry3 X = Isometry3::Identity();  ///< maps the source points onto the target
  int iterations = 0;
  int pairs = 0;            ///< pairs used in the last iteration
  double rmse = 0.0;        ///< point-to-point RMS distance of the last pairs [m]
  /// Fraction of the last iteration's source points with no target point within
  /// options.coverage_distance: object points the cloud does not cover (a slid estimate's
  /// overhanging end; ~0 when aligned and unoccluded).
  double uncovered = 0.0;
  bool converged = false;   ///< step below tolerance before max_iterations
  bool ok = false;          ///< false: too few pairs or a non-finite step (X = the last good one)
};

/// Scratch buffers for AlignRigid (sized on first use; reuse across frames).
struct IcpScratch {
  std::vector<int> pair_src, pair_dst;
};

/// Aligns `src` (3×n_s, first `count` columns; normals `src_n` required for point-to-plane)
/// to the points `dst` indexed by `dst_tree` (built over dst), starting from X_init.
IcpResult AlignRigid(const Points& src, const Points* src_n, int count, const Points& dst, const NeighbourIndex& dst_tree,
                     const IcpOptions& options, const Isometry3& X_init = Isometry3::Identity(),
                     IcpScratch* scratch = nullptr);

}  // namespace sb::tracking
