#pragma once
/// The seam between the bench and a controller. A controller receives what a real robot has —
/// the noisy camera cloud (and the depth image with the camera model), the gripper poses, the
/// time, once the object's rest point cloud and the grasp assignment — and returns one
/// world-frame twist per gripper in the servo phase. It never sees the simulator; the bench
/// scores the episode from the ground truth, never from a controller's own estimate.
///
/// Call order within one episode (the bench guarantees it; tests/bench/test_controller_contract.cpp):
///   Begin(info)
///   OnGrasp({regrasp = false})           grippers closed on the object at rest
///   Observe(frame)  × n                  phases "grasp", "desired", "desired_settle"
///   OnDesiredShape()                     the last observed shape is the target: record it
///   [OnGrasp({regrasp = true})           fresh object at rest, grasped again (initial_path.from = rest)
///    Observe(frame) × n]                 phase "regrasp"
///   Observe(frame)  × n                  phases "initial", "initial_settle"
///   OnServoStart()
///   repeat: Act(t) → twists; the bench steps the world and renders; Observe(frame)   phase "servo"
/// Observe is called after every simulated frame of every phase, Act only in the servo phase,
/// always after at least one Observe. Exceptions thrown by any method end the episode with
/// status `error` and a message naming the controller.
///
/// Frames/units: world W (z up), [m], [rad], [s]; twists as softbench/common/geometry.h (v of the gripper
/// origin and ω, both in W). This header depends on softbench::common only.
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "softbench/common/camera.h"
#include "softbench/common/geometry.h"

namespace sb::ctrl {

/// Named per-frame numbers and labels a controller reports; the bench writes each name as a
/// column of steps.csv (empty where a frame did not report it). Names: [a-z0-9_], not one of
/// the bench's own columns.
struct Diagnostics {
  std::vector<std::pair<std::string, double>> values;
  std::vector<std::pair<std::string, std::string>> labels;
  void Set(std::string name, double v) { values.emplace_back(std::move(name), v); }
  void Label(std::string name, std::string v) { labels.emplace_back(std::move(name), std::move(v)); }
};

/// The camera as calibrated: intrinsics and its pose in W (OpenCV axes, softbench/common/camera.h).
struct CameraModel {
  CameraIntrinsics K;
  Isometry3 X_WC = Isometry3::Identity();
};

/// Given once, before the first frame.
struct EpisodeInfo {
  std::string object_kind;     ///< what the robot handles ("rope", "paper", ...; scenario object.kind)
  /// p^u: the object's rest surface points in W before the grasp (3×N) [m]. The task's
  /// desired-shape error is measured on these points.
  Points rest_cloud;
  /// Indices into rest_cloud of the task's servoed region (the points that are scored).
  std::vector<int> region;
  CameraModel camera;
  int num_grippers = 0;
  std::vector<std::string> gripper_names;
  double dt = 1.0 / 30.0;      ///< control period = time between frames [s]
  /// Allowed twist components [vx vy vz wx wy wz] (the task's action mask); the bench zeroes
  /// the others before they reach the grippers.
  std::vector<bool> allowed = std::vector<bool>(6, true);
  /// The task's success threshold on the true shape RMSE [m] (for a controller's own stop rule).
  double threshold = 0.005;
  unsigned seed = 1;           ///< the episode seed (for controllers that explore at random)
};

/// The grasp: gripper poses and, per gripper, the rest_cloud points within its grasp.
struct Grasp {
  bool regrasp = false;                 ///< true for the initial phase's second grasp
  std::vector<Isometry3> X_WG;          ///< gripper poses at the grasp (world) [m]
  std::vector<std::vector<int>> held;   ///< per gripper: indices into rest_cloud it holds
};

/// An organised depth image: z[v·width + u] is the depth along the optical axis [m]; 0 = no return.
struct DepthView {
  int width = 0, height = 0;
  const float* z = nullptr;
};

/// One camera frame with the gripper poses at the same instant. Pointers are valid during
/// the call only.
struct Observation {
  double time = 0.0;            ///< simulated time since the episode began [s]
  double phase_time = 0.0;      ///< time since the current phase began (path frames only for paths) [s]
  std::string phase;            ///< grasp | desired | desired_settle | regrasp | initial | initial_settle | servo
  /// Noisy object points in W (finite, unorganised; the camera's segmentation of the object).
  /// Empty when the camera saw no object pixel.
  const PointCloud* cloud = nullptr;
  DepthView depth;              ///< the whole noisy depth image (object, grippers, table)
  std::vector<Isometry3> X_WG;  ///< gripper poses (world) [m]
};

/// What a controller says after observing a frame.
struct Report {
  std::string status = "ok";    ///< its one-word state (steps.csv `controller_status`)
  /// True when the controller lost the object this frame; 16 lost frames in a row end the
  /// episode with status tracking_lost and `reason`.
  bool lost = false;
  std::string reason;
  /// Its own estimate of the error to the desired shape [m]; NaN before OnDesiredShape or
  /// when it has none. Recorded (steps.csv `estimate_rmse_m`), never used to decide success.
  double estimate = std::numeric_limits<double>::quiet_NaN();
  Diagnostics diagnostics;
};

/// The servo-phase command.
struct Action {
  std::vector<Twist> twists;    ///< one per gripper, world frame; must be finite
  /// The controller stops (its own criterion, e.g. its estimate below the threshold, or no
  /// progress). The bench then holds the grippers still and scores the true shape.
  bool done = false;
  std::string reason;           ///< why it stopped (kept in summary.json "message")
  Diagnostics diagnostics;
};

/// A controller's picture of the object for figures: nodes (3×n, W) and edges (node pairs).
struct Drawing {
  Points nodes;
  Eigen::Matrix2Xi edges;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual void Begin(const EpisodeInfo& info) = 0;
  virtual void OnGrasp(const Grasp& grasp) = 0;
  virtual Report Observe(const Observation& frame) = 0;
  virtual void OnDesiredShape() = 0;
  virtual void OnServoStart() = 0;
  /// time: since the servo phase began [s] (0 at the first call).
  virtual Action Act(double time) = 0;

  /// Optional: its estimate of where the rest_cloud points are now (3×N, W), for the
  /// bench's tracking-error metric; nullptr when it has none.
  virtual const Points* ObjectEstimate() const { return nullptr; }
  /// Optional: what to draw over the true surfaces in the shape figures.
  virtual Drawing Draw() const { return {}; }
};

}  // namespace sb::ctrl
