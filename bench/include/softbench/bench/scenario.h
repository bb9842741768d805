#pragma once
/// A scenario is data: one YAML file in assets/scenarios/ per task, with an
/// explicit seed. Every field has an in-class default; `LoadScenario` fills in the defaults,
/// validates every key (unknown keys and bad values -> std::invalid_argument naming the file,
/// the key path and the value, with a did-you-mean for misspelt keys), and `ToYaml` writes the
/// resolved scenario (every default filled in) so that a results folder can be rerun alone.
///
/// Frames/units: world W is z-up, gravity −z; positions [m], angles [rad], times [s].
/// Object-relative grasp points are in the object's rest frame O (centred on the object,
/// x along its longest side, z up for flat objects).
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace sb::bench {

using Vec3d = std::array<double, 3>;
using Vec6d = std::array<double, 6>;

/// Stiffness of the ground-truth object. 0 = the engine's default for the kind (the resolved
/// scenario holds the actual value).
struct StiffnessSpec {
  double youngs_modulus = 0.0;  ///< E [Pa] (tet kinds: rope, paper, volumes).
  double poisson = 0.0;         ///< ν [-] in [0, 0.5); 0 = kind default.
  double stretch = 0.0;         ///< ks per link [N/m] (mass-spring kinds: string, cloth).
  double bending = -1.0;        ///< kb per bending link [N/m] (mass-spring); < 0 = kind default.
  bool operator==(const StiffnessSpec&) const = default;
};

struct ObjectSpec {
  /// rope | string | cloth | paper | foam_block | shoe_sole | foam_cylinder | convoluted_foam
  std::string kind = "rope";
  StiffnessSpec stiffness;
  double density = 0.0;            ///< tet kinds [kg/m³]; 0 = kind default.
  double mass = 0.0;               ///< mass-spring kinds: total mass [kg]; 0 = kind default.
  double mass_damping = -1.0;      ///< c in f = −c·m·v [1/s]; < 0 = engine default.
  std::array<int, 3> resolution = {0, 0, 0};  ///< mesh nodes per axis (meaning per kind); 0 = default.
  Vec3d size = {0, 0, 0};          ///< extent [m] (meaning per kind); 0 = kind default.
  /// Rest placement: `position` = where the centre of the rest bounding box goes in W [m]
  /// (null = the engine's default placement of the kind), `rpy` = extra roll/pitch/yaw about
  /// that centre [rad]. Independent of where the engine puts the origin of O.
  std::optional<Vec3d> position;
  Vec3d rpy = {0, 0, 0};
  int surface_samples = 1000;      ///< rest-surface samples = the controller's p^u (and the truth).
  /// Which rest faces p^u samples: "all", or "up" (faces whose rest normal points to +z: the
  /// paper's semi-cylinder for the rope, the visible side for sheets).
  std::string surface_facing = "all";
  bool operator==(const ObjectSpec&) const = default;
};

struct LatticeSpec {
  std::array<int, 3> nodes = {8, 8, 3};
  double margin = 0.01;            ///< [m]
  std::string weights = "uniform";  ///< uniform | cotangent
  bool prune_empty_cells = false;
  bool operator==(const LatticeSpec&) const = default;
};

struct GripperSpec {
  std::string name = "g";
  /// Grasp point [m] (desired phase), along the object frame O axes, relative to the centre of
  /// the object's rest bounding box (so "[-0.35, 0, 0]" is one end of a 0.7 m rope).
  Vec3d grasp = {0, 0, 0};
  /// Grasp point used from the initial phase on (T2.4). Absent = same as `grasp`.
  std::optional<Vec3d> regrasp;
  double radius = 0.02;            ///< nodes within this distance are held [m].
  int k_nearest = 0;               ///< if > 0: hold the k nearest nodes instead of a radius.
  bool operator==(const GripperSpec&) const = default;
};

/// One gripper's motion in one path segment: a constant world twist that makes the gripper
/// translate by `translate` [m] and rotate by the rotation vector `rotate` [rad] (world frame,
/// about the gripper origin) over the segment's duration.
struct GripperMove {
  Vec3d translate = {0, 0, 0};
  Vec3d rotate = {0, 0, 0};
  bool operator==(const GripperMove&) const = default;
};

struct PathSegment {
  double duration = 1.0;                 ///< [s]
  std::vector<GripperMove> grippers;     ///< one per gripper (missing ones stay still).
  bool operator==(const PathSegment&) const = default;
};

struct PathSpec {
  /// Where this path starts: "rest" (fresh object at rest, grasped with the phase's grasp
  /// points) or "previous" (continue from the previous phase's end). The desired path always
  /// starts from rest.
  std::string from = "previous";
  std::vector<PathSegment> segments;
  double settle = 0.5;                   ///< still time after the last segment [s].
  bool operator==(const PathSpec&) const = default;
};

struct RegionSpec {
  /// full | sections | quarter | outer_surface | nodes
  std::string kind = "full";
  int axis = 0;                      ///< lattice axis for sections/quarter (0 = longest).
  int of = 5;                        ///< number of sections.
  std::vector<int> sections;         ///< 1-based sections (e.g. [2, 4] of 5).
  std::vector<int> nodes;            ///< explicit lattice node ids (kind = nodes).
  /// For T2.6: keep only the half of each section on one side of the centre line along
  /// `half_axis` (−1 = off, otherwise 0/1/2), `half_side` = −1 or +1.
  int half_axis = -1;
  int half_side = 1;
  bool operator==(const RegionSpec&) const = default;
};

struct ServoSpec {
  RegionSpec region;
  std::string action_mask = "full";     ///< full | translation | planar
  std::string jacobian = "exact";       ///< a name of softbench/controller/jacobian_variants.h
  double gain = 0.1;                    ///< k_p [1/s]
  /// Per-component scale of k_p, (vx, vy, vz, ωx, ωy, ωz) in the world frame, every gripper:
  /// the paper's diagonal gain matrix (§V-B; servo::ControlOptions::axis_gains) [-].
  Vec6d axis_gains = {1, 1, 1, 1, 1, 1};
  double ramp = 2.0;                    ///< gain ramp from 0 [s]
  double max_linear_speed = 0.05;       ///< per gripper [m/s]
  double max_angular_speed = 0.5;       ///< per gripper [rad/s]
  double damping = 1e-4;                ///< damped pseudo-inverse [-]
  /// Control frames between Jacobian recomputations (servo::ServoOptions::jacobian_every;
  /// the last J_sp is reused in between). 0 = auto: 1 for the ARAP variants, 20 for `sim`
  /// (1 + 12·m Bullet settles per recomputation); the resolved scenario states the value.
  int jacobian_every = 0;
  /// `sim` only: model stiffness of the Jacobian's Bullet clone = this × the true stiffness
  /// (E for tet kinds, stretch and bend for mass-spring kinds) [-]; the stiffness-mismatch
  /// baseline. The ground truth is never changed.
  double sim_stiffness_scale = 1.0;
  /// `sim` only: each clone counts as settled once no node moved more than this over the last
  /// 0.1 s (and every free node is slower than 5e-4 m/s for 5 steps) [m]; the default is 1/200
  /// of the 2 mm gripper step (bench/src/sim_jacobian.h).
  double sim_settle_tolerance = 1e-5;
  /// `sim` only: simulated-time cap of one clone's settle [s]; a clone that has not settled
  /// by then makes the Jacobian `not_converged`.
  double sim_settle_max_time = 4.0;
  /// arap controller, diagnostics only: these Jacobian variants are evaluated at the same
  /// state every servo step beside `jacobian` (steps.csv columns sigma_min_<v>, sigma_max_<v>,
  /// descent_<v>; controller/arap/include/softbench/arap/jacobian_probe.h). Not `sim`.
  std::vector<std::string> probe_jacobians;
  bool operator==(const ServoSpec&) const = default;
};

struct NoiseSpec {
  bool enabled = true;
  double scale = 1.0;         ///< multiplies every D435 noise term [-]
  double dropout = 0.01;      ///< random invalid-pixel rate [-]
  bool operator==(const NoiseSpec&) const = default;
};

struct IntrinsicsSpec {
  int width = 424, height = 240;
  double fx = 212.115, fy = 212.115, cx = 211.465, cy = 117.930;
  double near = 0.1, far = 10.0;
  bool operator==(const IntrinsicsSpec&) const = default;
};

struct CameraSpec {
  Vec3d eye = {0, 0, 1.0};
  Vec3d target = {0, 0, 0.3};
  Vec3d up = {0, 1, 0};
  IntrinsicsSpec intrinsics;
  NoiseSpec noise;
  bool operator==(const CameraSpec&) const = default;
};

struct TableSpec {
  bool enabled = false;
  double height = 0.0;        ///< table top z [m]
  double friction = 0.5;      ///< [-]
  bool operator==(const TableSpec&) const = default;
};

struct SimSpec {
  std::string mode = "dynamic";       ///< dynamic (fixed sim time per frame) | quasi_static (settle per frame)
  double control_rate = 30.0;         ///< control frames per second [Hz]
  double dt = 0.0;                    ///< sim step [s]; 0 = engine default
  double gravity = 9.81;              ///< |g| along −z [m/s²]
  bool operator==(const SimSpec&) const = default;
};

struct StopSpec {
  double duration = 20.0;        ///< servo-phase cap [s]
  int max_steps = 0;             ///< servo-phase cap [frames]; 0 = duration·rate
  double threshold = 0.005;      ///< converged when lattice RMSE < threshold [m]
  /// The arap controller's no-progress rule (servo::ServoOptions): stalled when its RMSE
  /// estimate improved by < stall_ratio over max(stall_window, stall_time_constants / gain),
  /// the window opening at the end of the gain ramp.
  double stall_window = 3.0;     ///< lower bound of the stall window [s]
  double stall_time_constants = 3.0;  ///< stall window in control time constants 1/gain [-]
  double stall_ratio = 0.01;     ///< relative improvement counted as progress [-]
  double diverge_factor = 3.0;   ///< diverged when RMSE > factor · initial (and > 2·threshold)
  /// Converged = the true shape RMSE stayed below `threshold` for this long [s] (a first
  /// crossing of a swinging object is not convergence).
  double hold = 1.0;
  bool operator==(const StopSpec&) const = default;
};

struct PlannerSpec {
  std::string mode = "none";     ///< none | targets | auto
  /// mode = targets: intermediate targets recorded at these times along the initial path [s],
  /// servoed in reverse order before s* (the paper's §VII-E by hand).
  std::vector<double> targets;
  double switch_threshold = 0.015;  ///< switch to the next target below this lattice RMSE [m]
  bool operator==(const PlannerSpec&) const = default;
};

/// The tracker's lattice fit (tracking::LatticeFitOptions); null = the `weights` preset's value.
struct TrackingFitSpec {
  std::optional<double> gamma_matched;     ///< Γ at nodes of tets holding a matched point [-]
  std::optional<double> gamma_other;       ///< Γ elsewhere [-]
  std::optional<double> data_weight;       ///< λ on the data term [-]
  std::optional<int> max_iterations;       ///< flip-flop cap
  std::optional<double> tolerance;         ///< estimated distance to the fixed point [m]
  std::optional<double> energy_tolerance;  ///< relative energy decrease stop [-]; 0 = off
  std::optional<int> anderson_depth;       ///< Anderson acceleration depth; 0 = off
  bool operator==(const TrackingFitSpec&) const = default;
};
/// The tracker's rigid ICP on frames without gripper pre-alignment (tracking::IcpOptions).
struct TrackingIcpSpec {
  std::optional<std::string> metric;       ///< point_to_plane | point_to_point
  std::optional<double> point_weight;      ///< point-to-plane: weight of the point-to-point term [-]
  std::optional<int> max_iterations;
  std::optional<double> tolerance;         ///< step size stop [m, rad]
  std::optional<bool> with_known_nodes;    ///< also run ICP when >= 3 held nodes pre-align the shape
  bool operator==(const TrackingIcpSpec&) const = default;
};
/// Two-way correspondences (tracking::CorrespondenceOptions).
struct TrackingMatchSpec {
  std::optional<bool> two_way;             ///< false: each visible point's nearest cloud point only
  std::optional<double> max_distance;      ///< rejection radius [m]
  bool operator==(const TrackingMatchSpec&) const = default;
};
/// The start-offset recovery (tracking::RecoveryOptions; runs only on frames that take the
/// ICP with fewer than 3 held nodes, so never in a gripper-held episode).
struct TrackingRecoverySpec {
  std::optional<bool> enabled;
  std::optional<int> max_frames;           ///< start phase ends after this many frames
  std::optional<int> min_frames;           ///< ... and lasts at least this many
  std::optional<int> max_passes;           ///< re-crop + ICP passes per frame
  std::optional<int> icp_iterations;       ///< ICP iterations per pass
  std::optional<double> icp_point_weight;  ///< [-]
  std::optional<bool> rigid_only;          ///< skip the deformation while the passes still move the shape
  std::optional<double> crop_margin;       ///< crop margin of the passes [m]
  std::optional<double> fit_margin;        ///< crop margin of the deformation after the passes [m]
  std::optional<double> min_motion;        ///< a pass moving no node more than this ends the passes [m]
  std::optional<double> settle_motion;     ///< passes moving a node more than this: rigid only, phase goes on [m]
  bool operator==(const TrackingRecoverySpec&) const = default;
};

/// Tracker settings of the arap controller (its lattice/ARAP tracker, controller/tracking):
/// `weights` and the rounds pick tracking::TrackerOptionsFor's preset for the object kind,
/// every other key overrides one option of it. null = the preset's value; the resolved
/// scenario (softbench resolve, scenario.resolved.yaml) states every value.
struct TrackingSpec {
  /// ARAP weights (Γ at matched nodes, λ on the data term): "auto" = "linear" for ropes and
  /// strings, "paper" otherwise; "paper" (Γ 0.1, λ 1), "camera"
  /// (tracking::LatticeFitOptions::CameraTuned(): Γ 1, λ 0.5), "linear"
  /// (tracking::LinearObjectFit(): Γ 1, λ 2).
  std::string weights = "auto";
  /// Match-then-fit rounds per frame for ropes and strings (other kinds: the paper's 1).
  int linear_correspondence_rounds = 3;
  std::optional<int> correspondence_rounds;  ///< rounds for this object, whatever its kind
  std::optional<double> crop_margin;         ///< step 1's crop-box enlargement per side [m]
  TrackingFitSpec fit;
  TrackingIcpSpec icp;
  TrackingMatchSpec correspondences;
  TrackingRecoverySpec recovery;
  bool operator==(const TrackingSpec&) const = default;
};

/// Which controller runs the episode (bench/include/softbench/bench/controllers.h lists them:
/// `softbench list`). The `arap` controller's options are the scenario's lattice, servo,
/// tracking and planner keys; the others take theirs under `options` (scalars, checked
/// against the controller's option list, defaults filled in the resolved scenario).
struct ControllerSpec {
  std::string name = "arap";
  std::string script;                          ///< python: path of the .py file (relative to the working directory)
  std::string class_name = "Controller";       ///< python: the class in `script` (YAML key `class`)
  std::map<std::string, std::string> options;  ///< controller-specific scalars (YAML scalar text)
  bool operator==(const ControllerSpec&) const = default;
};

struct Scenario {
  std::string name = "unnamed";
  std::string description;
  unsigned seed = 1;
  ObjectSpec object;
  LatticeSpec lattice;
  std::vector<GripperSpec> grippers;
  PathSpec desired_path{.from = "rest", .segments = {}, .settle = 0.5};
  PathSpec initial_path;
  ServoSpec servo;
  CameraSpec camera;
  TableSpec table;
  SimSpec sim;
  StopSpec stop;
  PlannerSpec planner;
  TrackingSpec tracking;
  ControllerSpec controller;
  bool operator==(const Scenario&) const = default;

  /// Cross-field rules; throws std::invalid_argument naming the key path (prefix "<file>: ").
  void Validate(const std::string& file = "<scenario>") const;
  /// The controller keys: a registered name, its option keys and numeric ranges.
  void ValidateController(const std::string& file) const;
  /// Servo-phase frame cap (max_steps, or duration·control_rate).
  int MaxServoSteps() const;
};

/// Writes every option default of the scenario's controller that is not set (the resolved
/// scenario states them).
void FillControllerDefaults(Scenario* s);

/// One `--set key.path=value` override; `value` is YAML scalar/flow text ("0.5", "[1,2,3]").
struct Override {
  std::string path;
  std::string value;
};
/// Parses "a.b.c=v"; throws std::invalid_argument on a missing '='.
Override ParseOverride(const std::string& text);

/// Loads, applies overrides (in order), fills defaults and validates.
/// Throws std::invalid_argument "<file>: <key.path> = <value>: <expected>" for bad values,
/// "<file>: unknown key 'servo.gian' (did you mean 'servo.gain'?)" for unknown keys,
/// "<file>:<line>:<col>: malformed YAML: ..." for syntax errors, "<file>: cannot open" if missing.
Scenario LoadScenario(const std::string& file, const std::vector<Override>& overrides = {});

/// Same, from YAML text (`file` only names it in messages).
Scenario ParseScenario(const std::string& yaml_text, const std::string& file,
                       const std::vector<Override>& overrides = {});

/// One scenario override and where it came from, for messages ("--set", "episodes[2].set[0]").
struct SourcedOverride {
  std::string text;    ///< "key.path=value"
  std::string source;
};
/// LoadScenario with the overrides in order; when they make it fail (and the file alone loads),
/// the message names the first failing override and its source instead of the file:
/// "--set servo.gain=-1: servo.gain = -1: must be > 0 (scenario FILE)".
Scenario LoadScenarioWithSources(const std::string& path, const std::vector<SourcedOverride>& overrides);

/// The resolved scenario as YAML text (every field, defaults included).
std::string ToYaml(const Scenario& scenario);

/// Levenshtein distance (for did-you-mean).
int EditDistance(const std::string& a, const std::string& b);

}  // namespace sb::bench
