#pragma once
/// Step 3 of the tracking pipeline (paper §IV-C, after Petit et al. 2015): correspondences
/// between the visible object points p_v and the filtered cloud d_f, both ways:
///   1. for each cloud point, its nearest visible point; average, per visible point i, the
///      cloud points whose nearest visible point is i  ->  a_i (if any);
///   2. the target of i is the average of a_i and i's own nearest cloud point q_i
///      (q_i alone if no cloud point chose i);
///   3. pairs whose target is farther than max_distance from p_i are rejected.
/// The kept pairs are p_a^c (indices into p^c) and p'_a^c (targets).
#include <string>
#include <vector>

#include "softbench/common/geometry.h"
#include "softbench/tracking/neighbour_index.h"

namespace sb::tracking {

struct CorrespondenceOptions {
  double max_distance = 0.01;  ///< reject a pair whose target is farther from p_i [m]
  bool two_way = true;         ///< false: the target is i's nearest cloud point only (ablation)
  void Validate(const std::string& prefix = "correspondences") const;
};

/// Scratch buffers (grow to the working size once).
struct CorrespondenceScratch {
  Points pv;             ///< gathered visible points
  Points sum;            ///< per visible point: sum of the cloud points that chose it
  std::vector<int> cnt;  ///< per visible point: how many chose it
  std::vector<int> nn_d;  ///< per cloud point: its nearest visible point
  std::vector<int> nn_v;  ///< per visible point: its nearest cloud point
  MutualScratch mutual;   ///< NearestMutual's work space (its grid over pv is built only for the cloud points it cannot certify)
  int fallback = 0;       ///< last call: how many cloud points searched that grid
};

/// p: the object points p^c (3×n); visible: indices into p (p_v); d: the filtered cloud
/// (first d_count columns) with d_tree built over it.
/// Outputs: matched (indices into p, size n_a) and targets (3×n_a, leading columns; resized
/// only when too small). Returns n_a.
int FindCorrespondences(const Points& p, const std::vector<int>& visible, const Points& d, int d_count,
                        const NeighbourIndex& d_tree, const CorrespondenceOptions& options, std::vector<int>* matched,
                        Points* targets, CorrespondenceScratch* scratch);

}  // namespace sb::tracking
