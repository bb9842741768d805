#pragma once
/// The tracking pipeline of paper §IV: per frame, from the camera's cloud (world frame W),
/// the camera centre and the gripper poses, update the lattice shape s^c, the object shape
/// p^c = B s^c and the optimal node rotations R_i.
///
///   1. crop to the bounding box of the previous p^c + margin, voxel grid   (cloud_filter.h)
///   2. visible points p_v of p^c: normals vs sightline                      (surface_normals.h)
///   3. rigid ICP p_v -> cloud, applied to p^c and s^c                       (rigid_icp.h)
///   4. two-way correspondences, rejection                                   (correspondences.h)
///   5. ARAP deformation with Γ, known gripper nodes eliminated              (lattice_fit.h)
///
/// Model immutable (copied in), per-frame state and scratch preallocated. On failure the
/// state is left as it was and the status says why; s^c never holds NaN.
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "softbench/common/camera.h"
#include "softbench/lattice/arap.h"
#include "softbench/lattice/lattice.h"
#include "softbench/tracking/cloud_filter.h"
#include "softbench/tracking/correspondences.h"
#include "softbench/tracking/lattice_fit.h"
#include "softbench/tracking/rigid_icp.h"
#include "softbench/tracking/surface_normals.h"

namespace sb::tracking {

/// The start-offset recovery of step 3 (a start shape a few cm and ~10° off). The
/// normal path fails there twice: the crop box (previous p^c + 1 cm) cuts off the far end of
/// the cloud — the only part that shows a slide along a rope or within a sheet's plane — and
/// the ARAP fit turns the rigid offset it is given into a deformation. No per-frame residual
/// tells a slid start from an aligned frame (measured): the ICP RMS (3–5 mm either
/// way), the uncovered object points, the cloud–model centroid gap (biased 5–20 mm when
/// aligned) and the fraction of the cloud outside the model's box (σ-level depth noise on a
/// sheet: 4–8 % at 4 mm, a bending free rope leaves its box every frame) all overlap. So the
/// recovery is a start phase: armed by the constructor and Reset, on frames that run the
/// step-3 ICP it runs up to `max_passes` re-crops with `crop_margin` + rigid ICP `icp`
/// (strong point-to-point term, many iterations, all visible points: the normal path's
/// strided subsample drops the sheet's +x edge column and left it 6.4 mm off in-plane,
/// controller/tracking/README.md), then crops with `fit_margin` for the
/// deformation and skips it (`rigid_only`) while the passes moved a node by more than
/// `settle_motion`. The phase ends on the first frame whose passes move no node by more than
/// `settle_motion` (an aligned start: frame 0), after `max_frames` frames, or on a frame the
/// grippers pre-align (>= 3 known nodes, no ICP: bench episodes and the ground-truth scenes
/// never run it). After the phase a frame pays nothing; disabled, the path is the old one.
/// A mid-run loss (a slide after the start) is not detected.
struct RecoveryOptions {
  bool enabled = true;
  double crop_margin = 0.05;  ///< crop-box enlargement per side during recovery [m]
  /// Crop margin (at least filter.margin) for the deformation step of a recovery frame and
  /// for step 1 of the frame after one [m].
  double fit_margin = 0.02;
  int max_passes = 4;         ///< re-crop + ICP passes per frame
  /// The passes of a frame moved a node by more than this: no deformation this frame
  /// (`rigid_only`) and the start phase goes on; else the phase ends [m].
  double settle_motion = 0.002;
  bool rigid_only = true;
  int max_frames = 10;        ///< the start phase ends after this many frames regardless
  int min_frames = 1;         ///< ... and lasts at least this many (passes + deformation)
  /// A pass that moves no node by more than this ends the passes [m] (0: always max_passes).
  double min_motion = 0.0;
  IcpOptions icp = [] {
    IcpOptions o;
    o.max_iterations = 60;
    o.point_weight = 1.0;
    o.max_distance = 0.04;
    o.max_points = 0;  // all visible points (see above): ~2.5-5x the ICP cost, only in the phase
    return o;
  }();
  void Validate(const std::string& prefix = "recovery") const;
};

struct TrackerOptions {
  CloudFilterOptions filter;
  IcpOptions icp;
  CorrespondenceOptions correspondences;
  LatticeFitOptions fit;
  bool run_icp = true;               ///< step 3 on/off (ablation)
  /// Also run ICP when >= 3 known nodes pre-align the shape. Off: the grippers' rigid fit
  /// replaces ICP (measured better on the gripper-held Bullet rope/paper, see tests).
  bool icp_with_known_nodes = false;
  /// Steps 4–5 repeated this many times per frame (1 = the paper): later rounds re-match
  /// from the deformed shape, which lets tangential corrections (a rope sliding along its
  /// axis) propagate from the ends instead of being held by the interior matches.
  int correspondence_rounds = 1;
  RecoveryOptions recovery;          ///< large-residual recovery of step 3 (see RecoveryOptions)
  int min_cloud_points = 10;         ///< fewer filtered cloud points: tracking_lost
  /// Step 1 also drops cloud points within this distance of a gripper origin in this frame's
  /// poses (the gripper's own points, paper §IV-A) [m]; 0 = off. Only grippers with known
  /// nodes are passed to Track, so only their neighbourhoods are cleared.
  double gripper_exclusion_radius = 0.0;
  int min_matched_points = 10;       ///< fewer matched points: tracking_lost
  /// Rest-normal estimation when the caller gives none (see EstimateRestNormals).
  int normals_k = 10;
  double normals_probe_radius = 0.015;  ///< [m]
  void Validate(const std::string& prefix = "tracker") const;
};

/// ARAP weights for gripper-held linear objects (ropes) in servo episodes: Γ = 1 everywhere,
/// λ = 2 (prior : data 1 : 2, between the paper's 1 : 10 — nearly every rope lattice node is
/// "matched", so Γ = 0.1 there — and `LatticeFitOptions::CameraTuned()`'s 2 : 1). Rest of the
/// fit options at their defaults. Why between: the paper's weak prior lets the lattice drift in
/// the modes a thin rope's surface barely observes (slide and twist about its axis), and
/// CameraTuned's stiff prior lags a sudden slip on the table (controller/tracking/README.md,
/// tests/bench/test_rope_slip.cpp).
inline LatticeFitOptions LinearObjectFit() {
  LatticeFitOptions o;
  o.gamma_matched = 1.0;
  o.data_weight = 2.0;
  return o;
}

/// Field-by-field overrides of the options TrackerOptionsFor picks (the scenario's `tracking`
/// keys); an unset field keeps the value for the object kind and weights. Units as in the
/// option each one sets.
struct TrackerOverrides {
  std::optional<int> correspondence_rounds;    ///< TrackerOptions::correspondence_rounds
  std::optional<double> crop_margin;           ///< filter.margin [m]
  std::optional<bool> icp_with_known_nodes;    ///< TrackerOptions::icp_with_known_nodes
  // fit (LatticeFitOptions)
  std::optional<double> gamma_matched, gamma_other, data_weight;  ///< Γ, Γ elsewhere, λ [-]
  std::optional<int> fit_max_iterations;       ///< fit.max_iterations
  std::optional<double> fit_tolerance;         ///< fit.tolerance [m]
  std::optional<double> fit_energy_tolerance;  ///< fit.energy_tolerance [-]
  std::optional<int> fit_anderson_depth;       ///< fit.anderson_depth
  // icp (IcpOptions of the normal path)
  std::optional<std::string> icp_metric;       ///< "point_to_plane" | "point_to_point"
  std::optional<double> icp_point_weight;      ///< icp.point_weight [-]
  std::optional<int> icp_max_iterations;       ///< icp.max_iterations
  std::optional<double> icp_tolerance;         ///< icp.tolerance
  // correspondences
  std::optional<bool> two_way;                 ///< correspondences.two_way
  std::optional<double> match_distance;        ///< correspondences.max_distance [m]
  // start-offset recovery (RecoveryOptions)
  std::optional<bool> recovery;                ///< recovery.enabled
  std::optional<int> recovery_max_frames, recovery_min_frames, recovery_max_passes;
  std::optional<int> recovery_icp_iterations;  ///< recovery.icp.max_iterations
  std::optional<double> recovery_icp_point_weight;  ///< recovery.icp.point_weight [-]
  std::optional<bool> recovery_rigid_only;
  std::optional<double> recovery_crop_margin, recovery_fit_margin;  ///< [m]
  std::optional<double> recovery_min_motion, recovery_settle_motion;  ///< [m]

  /// Writes every set field into *o (validation is the tracker's: TrackerOptions::Validate).
  void ApplyTo(TrackerOptions* o) const;
  /// Every field set, from o: what ApplyTo would have to write to give o.
  static TrackerOverrides From(const TrackerOptions& o);
  bool operator==(const TrackerOverrides&) const = default;
};

/// Tracker options for an object of `object_kind` (scenario object.kind): for ropes and
/// strings `linear_rounds` match-then-fit rounds per frame (one round lets the tracked rope
/// slide along its barely observed axis) and, with weights "auto", LinearObjectFit(); other
/// kinds the paper's single round. weights: "auto" | "paper" (the defaults) | "camera"
/// (LatticeFitOptions::CameraTuned) | "linear" (LinearObjectFit). Then `overrides`.
TrackerOptions TrackerOptionsFor(const std::string& object_kind, const std::string& weights = "auto",
                                 int linear_rounds = 3, const TrackerOverrides& overrides = {});

enum class TrackStatus {
  kOk,            ///< tracked, flip-flop converged
  kNotConverged,  ///< tracked, flip-flop hit its cap (state updated, finite)
  kTrackingLost,  ///< too few cloud / visible / matched points, ICP lost: state unchanged
  kSolveFailed,   ///< the sparse factorisation or solve failed: state unchanged
};
const char* ToString(TrackStatus s);

/// Per-step wall times of one frame [ms].
struct StageTimes {
  double filter = 0, visibility = 0, icp = 0, correspondences = 0, deformation = 0, total = 0;
};

struct TrackResult {
  TrackStatus status = TrackStatus::kOk;
  std::string reason;          ///< for kTrackingLost / kSolveFailed: what was missing
  int cloud_points = 0;        ///< filtered cloud points d_f
  int visible_points = 0;      ///< |p_v|
  int matched_points = 0;      ///< n_a
  double matched_fraction = 0; ///< n_a / |p_v|
  int icp_iterations = 0;
  double icp_rmse = 0;         ///< [m]
  bool icp_converged = false;
  double icp_uncovered = 0;    ///< step-3 ICP: fraction of visible object points with no cloud point within 1 cm
  /// Recovery passes run this frame (0: a normal frame); icp_rmse is then the last pass's.
  int recovery_passes = 0;
  double recovery_motion = 0;  ///< max node motion of this frame's recovery passes [m]
  bool deformation_skipped = false;  ///< recovery left a large residual: rigid update only
  int flipflop_iterations = 0;
  double flipflop_change = 0;  ///< last max node change [m]
  StageTimes ms;
  /// One line, e.g. "ok: 812 pts, 95% of 430 visible matched, icp 4 it 1.2 mm, ff 6 it, 0.41 ms".
  std::string Report() const;
};

struct GripperPose {
  int id = 0;
  Isometry3 X_WG = Isometry3::Identity();
};

/// Optional: the camera model, lets step 1 visit only the pixels of the projected crop box
/// of an organised cloud instead of the whole frame.
struct CameraView {
  CameraIntrinsics K;
  Isometry3 X_WC = Isometry3::Identity();
};

class Tracker {
 public:
  /// model: built from p^u (frame O); the reference shape is p^c = X_WO p^u, s^c = X_WO s^u.
  /// rest_normals: optional outward normals of p^u (3×n), else estimated from p^u
  /// (TrackerOptions::normals_*). Throws std::invalid_argument for bad options.
  Tracker(lattice::LatticeModel model, const TrackerOptions& options, const Isometry3& X_WO = Isometry3::Identity(),
          const RestNormals* rest_normals = nullptr);
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  /// Resets the state to the given lattice shape (3×nl, finite) with R from it.
  void Reset(const Points& s_c);

  /// At grasp time: nodes (lattice indices) become rigidly attached to gripper `gripper_id`
  /// at pose X_WG; their current offsets in the gripper frame are saved. Replaces that
  /// gripper's previous set. Nodes held by another gripper are rejected (invalid_argument).
  void SetKnownNodes(int gripper_id, const std::vector<int>& nodes, const Isometry3& X_WG);
  void ClearKnownNodes(int gripper_id);
  /// The k lattice nodes of the current s^c nearest to p_W (the paper uses k = 8).
  std::vector<int> NearestNodes(const Vec3& p_W, int k = 8) const;

  /// One frame. cloud_W: organised or not, NaN = invalid. p_WC: camera centre in W.
  /// grippers: this frame's poses; a gripper with known nodes that is missing here leaves its
  /// nodes free for this frame.
  TrackResult Track(const PointCloud& cloud_W, const Vec3& p_WC, std::span<const GripperPose> grippers = {},
                    const CameraView* view = nullptr);

  const lattice::LatticeModel& Model() const { return model_; }
  const TrackerOptions& Options() const { return options_; }
  const Points& LatticeShape() const { return s_c_; }          ///< s^c, 3×nl [m], W
  const Points& ObjectShape() const { return p_c_; }           ///< p^c, 3×n [m], W
  const lattice::Rotations& NodeRotations() const { return R_; }  ///< R_i at s^c
  const RestNormals& Normals() const { return normals_; }
  /// The last frame's intermediate sets (for plots and tests).
  const Points& FilteredCloud() const { return d_f_; }         ///< first result.cloud_points columns
  const std::vector<int>& VisiblePoints() const { return visible_; }
  const std::vector<int>& MatchedPoints() const { return matched_; }

 private:
  struct Grip {
    std::vector<int> nodes;
    Points p_G;  // node offsets in the gripper frame
  };
  // Step 1 around `p` with `margin`: fills d_f_ and cloud_tree_, returns the point count.
  int CropAndIndex(const PointCloud& cloud_W, const Points& p, double margin, std::span<const GripperPose> grippers,
                   const CameraView* view);
  // Visible points of `p` (normals n_c_) into visible_, p_vis_, n_vis_; returns the count.
  int GatherVisible(const Points& p, const Vec3& p_WC);
  // Applies a rigid X to the working state (s_work_, p_work_, R_work_, n_c_).
  void ApplyRigid(const Isometry3& X);
  // Start-offset recovery (RecoveryOptions, the start phase without held grippers, nk < 3
  // known nodes): rigid ICP passes on a wide crop around the working estimate until a pass no
  // longer moves it, then the crop for the deformation (*nd, d_f_, cloud_tree_). Sets the
  // recovery and ICP fields of *r and *skip_deformation (rigid-only while the pose still moves).
  // Returns why tracking is lost, or an empty string.
  std::string RecoverStartOffset(const PointCloud& cloud_W, const Vec3& p_WC, std::span<const GripperPose> grippers,
                                 const CameraView* view, int nk, TrackResult* r, int* nd, bool* skip_deformation);

  lattice::LatticeModel model_;
  TrackerOptions options_;
  RestNormals normals_;
  NormalTransfer normal_transfer_;
  LatticeFitter fitter_;
  CloudFilter filter_;
  std::map<int, Grip> grips_;

  // State.
  Points s_c_, p_c_;
  lattice::Rotations R_;
  bool recovering_ = false;  // the last tracked frame ran a recovery: crop with recovery.fit_margin
  bool starting_ = true;     // the recovery start phase is armed (RecoveryOptions)
  int start_frames_ = 0;     // frames tracked in the start phase
  // Scratch.
  Points d_f_, n_c_, p_vis_, n_vis_, p_work_, targets_, s_work_, known_pos_;
  Points s_before_, s_pass_;  // recovery: s_work_ before the frame's passes / before this pass
  lattice::Rotations R_work_;
  std::vector<int> visible_, matched_, known_nodes_;
  NeighbourIndex cloud_tree_;
  IcpScratch icp_scratch_;
  CorrespondenceScratch corr_scratch_;
};

}  // namespace sb::tracking
