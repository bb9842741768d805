#pragma once
/// Where the object's rest_cloud points are now, from each observed frame: the feature source
/// of the adaptive controller (a seam, so tests can feed known feature motion).
///
/// ArapPointTracker is the ARAP tracker of controller/tracking (paper §IV) on a lattice built
/// from EpisodeInfo::rest_cloud, as the bench's own pipeline runs it: the tracker gives every
/// rest point a tracked position (correspondences come from the lattice embedding, not from
/// nearest neighbours in a noisy cloud), and the nodes nearest each gripper at the grasp are
/// known, moving rigidly with it.
#include <array>
#include <memory>
#include <string>

#include "softbench/controller/controller.h"

namespace sb::ctrl {

class PointTracker {
 public:
  virtual ~PointTracker() = default;
  /// Once per episode. Throws std::invalid_argument if it cannot model rest_cloud.
  virtual void Begin(const EpisodeInfo& info) = 0;
  /// At each grasp (the object is at rest): the estimate restarts from rest_cloud.
  virtual void OnGrasp(const Grasp& grasp) = 0;
  /// One frame. False when the object was lost this frame (estimate unchanged), with *reason.
  virtual bool Update(const Observation& frame, std::string* reason) = 0;
  /// The rest_cloud points now (3×N, W) [m]; rest_cloud before the first grasp.
  virtual const Points& Estimate() const = 0;
  /// Its own picture of the object (the tracker's lattice).
  virtual Drawing Draw() const { return {}; }
};

/// The lattice the tracker builds around rest_cloud, nodes per axis (longest first):
/// ropes/strings 15×3×3, paper/cloth 8×8×3, other kinds by the rest cloud's principal
/// extents (second < 0.2 × first: 15×3×3; third < 0.2 × second: 8×8×3; else 8×4×4) —
/// the lattices the shipped scenarios use for those objects.
std::array<int, 3> LatticeNodesFor(const std::string& object_kind, const Points& rest_cloud);

std::unique_ptr<PointTracker> MakeArapPointTracker();

}  // namespace sb::ctrl
