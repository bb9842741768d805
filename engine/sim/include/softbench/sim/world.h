#pragma once
/// SimWorld: one Bullet deformable world (btDeformableMultiBodyDynamicsWorld, implicit
/// Euler + projection, double precision) holding ONE deformable object, any number of
/// kinematic grippers and an optional table. This is the ground truth of softbench.
///
/// Bullet stays behind a pimpl: this header does not include Bullet.
///
/// Grippers hold nodes rigidly: grasped nodes get zero inverse mass, are driven by the
/// velocity that lands them on X_WG·p_GN at the end of each step, and are snapped exactly
/// there after the step (error ≡ 0 up to rounding). Gripper kinematics use
/// sb::IntegrateTwist (the controller's own model of a twist).
///
/// Determinism: no global RNG; identical inputs → bit-identical states. Build a fresh
/// world per episode.
///
/// Errors: bad options/arguments → std::invalid_argument naming the field and value;
/// numerical failure (NaN, runaway, inverted tets) → SimStatus::kDiverged in the returned
/// StepResult, after which the world keeps the last finite state and refuses to step.
#include <memory>
#include <string>
#include <vector>

#include "softbench/common/geometry.h"
#include "softbench/sim/object.h"
#include "softbench/sim/object_mesh.h"
#include "softbench/sim/surface_sampler.h"

namespace sb::sim {

/// The table: the plane z = height, acting on free nodes as an implicit penalty force
/// (normal stiffness per node, smoothed over 0.1 mm; regularised Coulomb friction). Bullet's own rigid-soft SDF
/// contact was measured to explode as soon as a gripper dragged the rope across a table
/// (free-node speeds of 1e3–1e5 m/s within 10 steps), so it is not used. Grasped nodes
/// ignore the table (they are kinematic).
struct TableOptions {
  bool enabled = false;
  double height = 0.0;       ///< z of the table top in W [m]
  double friction = 0.5;     ///< Coulomb coefficient μ [-]
  double margin = 0.001;     ///< contact offset: nodes rest ≈ margin above `height` [m]
  double stiffness = 1e4;    ///< normal penalty per node [N/m] (35 g rope: µm penetration)
  double slip_speed = 1e-3;  ///< friction regularisation ε: below it friction is viscous [m/s]
  void Validate(const std::string& prefix = "table") const;
};

struct DivergenceOptions {
  double max_speed = 50.0;          ///< any free node faster than this [m/s] → diverged
  double max_extent_factor = 5.0;   ///< node farther from the body centroid than
                                    ///< factor × rest radius + 0.1 m → diverged
  double max_inverted_fraction = 0.05;  ///< fraction of tets with det F ≤ 0 beyond this → diverged
  void Validate(const std::string& prefix = "divergence") const;
};

/// Preconditioner of Bullet's CG (the Krylov solve of each implicit step).
///  - kNone: Bullet's own, which is the identity (its mass preconditioner is never set up).
///    The rope and the paper then ran into the 300-iteration cap every step.
///  - kStepCholesky: the step's matrix M + dt·D + dt²·K assembled from the same forces and
///    factored (sparse LDLᵀ); the factor is kept while it still solves in a few iterations
///    and rebuilt when it does not. Bullet's CG, operator and tolerance are unchanged, so
///    the step solves the same equations; it needs 1–4 iterations to reach the tolerance
///    instead of stopping at the cap short of it.
enum class CgPreconditioner { kNone, kStepCholesky };

struct WorldOptions {
  double dt = 1.0 / 120.0;              ///< step [s]; equilibria do not depend on it (docs/engine.md)
  Vec3 gravity_W = Vec3(0, 0, -9.81);   ///< [m/s²]
  /// Krylov (CG) tolerance [-], relative: Bullet stops when rᵀP⁻¹r < tol·min(1, bᵀP⁻¹b)
  /// (P the preconditioner, b the right-hand side).
  double cg_tolerance = 1e-6;
  /// CG iterations per step; 0 = per object: 300 for the thin tet bodies (rope, paper),
  /// 100 otherwise. These caps were set for the unpreconditioned CG (kNone), which stops at
  /// them short of the tolerance: with 100, the rope (two ends, E = 1e7) "settled" 6 % short
  /// of its equilibrium (sag 8.68 vs 9.23 mm) and the paper cantilever 4 % off; 300 was
  /// within 0.3 % of 600, but the rope still hit it on every step, and a settle then stops
  /// early on a slow creep (cantilever rope: 0.12 mm from the converged equilibrium). With
  /// kStepCholesky they are a safety bound only (no solve reached them in the tests).
  int cg_max_iterations = 0;
  CgPreconditioner cg_preconditioner = CgPreconditioner::kStepCholesky;
  TableOptions table;
  DivergenceOptions divergence;
  void Validate(const std::string& prefix = "world") const;
  /// The CG cap actually used for `kind` (resolves 0).
  int CgIterationsFor(ObjectKind kind) const;
};

/// Quasi-static settle criterion: max free-node speed < speed_tol for hold_steps
/// consecutive steps AND max node displacement over the last `window` seconds < window_tol
/// (catches slow creep that a speed test misses), within max_time of simulated time.
struct SettleOptions {
  double speed_tol = 1e-3;   ///< [m/s]
  int hold_steps = 10;       ///< consecutive steps
  double window = 0.1;       ///< [s] (also the minimum settle time)
  double window_tol = 5e-5;  ///< [m] (0.5 mm/s mean: catches creep a speed test misses)
  double max_time = 20.0;    ///< simulated-time cap [s] → kNotSettled
  void Validate(const std::string& prefix = "settle") const;
};

/// CG work of this world since construction (not copied by Clone). Diagnostics only.
struct SolverStats {
  long steps = 0;          ///< steps taken
  long cg_solves = 0;      ///< Krylov solves (one per step with one Newton iteration)
  long cg_iterations = 0;  ///< summed over the solves
  long cg_capped = 0;      ///< solves that stopped at the iteration cap (not converged)
  long factorizations = 0; ///< step-matrix factorisations (kStepCholesky)
  int cg_cap = 0;          ///< the cap in use (WorldOptions::CgIterationsFor)
  double IterationsPerSolve() const { return cg_solves > 0 ? double(cg_iterations) / double(cg_solves) : 0.0; }
};

enum class SimStatus { kOk, kNotSettled, kDiverged };
std::string ToString(SimStatus s);

struct StepResult {
  SimStatus status = SimStatus::kOk;
  int steps = 0;              ///< steps taken by this call
  double sim_time = 0.0;      ///< simulated time of this call [s]
  double max_speed = 0.0;     ///< max free-node speed after the last step [m/s]
  double window_motion = 0.0; ///< settle only: max node displacement over the window [m]
  std::string message;        ///< why diverged / not settled
  bool ok() const { return status == SimStatus::kOk; }
  /// e.g. "ok: 87 steps (0.725 s), v_max 8.1e-04 m/s".
  std::string BriefReport() const;
};

/// Which nodes a gripper grasps (first non-empty rule wins): explicit `node_ids`, else
/// the `k_nearest` nodes to the gripper origin, else every node within `radius` of it.
struct GraspSelector {
  std::vector<int> node_ids;
  int k_nearest = 0;
  double radius = 0.0;  ///< [m]
  void Validate(const std::string& prefix = "grasp") const;
};

struct GripperSpec {
  std::string name = "gripper";
  Isometry3 X_WG = Isometry3::Identity();  ///< initial gripper pose [m]
  GraspSelector grasp;                     ///< empty selector → starts released
};

class SimWorld {
 public:
  /// Builds the object at its rest pose and the world. Throws std::invalid_argument.
  SimWorld(const ObjectSpec& object, const WorldOptions& options = {});
  ~SimWorld();
  SimWorld(SimWorld&&) noexcept;
  SimWorld& operator=(SimWorld&&) noexcept;
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  /// A fresh world from the same spec with this world's node positions/velocities,
  /// gripper poses, twists and grasp sets (and status). Stepping the clone and the
  /// original identically gives identical states.
  std::unique_ptr<SimWorld> Clone() const;
  /// Same, but with a different material (stiffness-mismatch studies); the geometry
  /// (and so the node count) is unchanged.
  std::unique_ptr<SimWorld> CloneWithMaterial(const Material& material) const;

  // ---- grippers --------------------------------------------------------------------
  /// Adds a gripper and grasps per spec.grasp. Returns its id (0, 1, ...). Throws
  /// std::invalid_argument "gripper 'left': grasps no node ..." if a non-empty selector
  /// selects nothing, or if it selects a node another gripper holds.
  int AddGripper(const GripperSpec& spec);
  /// Grasps (again) at the current gripper pose; releases what it held before.
  void Grasp(int gripper, const GraspSelector& selector);
  /// Frees the held nodes (masses restored, velocities kept). The gripper keeps moving.
  void Release(int gripper);
  /// Teleports a gripper; only allowed while it holds no node (throws otherwise).
  void SetGripperPose(int gripper, const Isometry3& X_WG);
  /// World-frame twist applied from now on, every step (zero = hold still).
  void SetGripperTwist(int gripper, const Twist& V_WG);
  void SetAllGripperTwists(const std::vector<Twist>& V_WG);  ///< one per gripper
  int NumGrippers() const;
  const std::string& GripperName(int gripper) const;
  Isometry3 GripperPose(int gripper) const;
  Twist GripperTwist(int gripper) const;
  const std::vector<int>& GraspedNodes(int gripper) const;
  /// Grasped node positions in the gripper frame G (constant while grasped).
  const Points& GraspOffsets(int gripper) const;

  // ---- stepping --------------------------------------------------------------------
  /// Steps round(duration/dt) steps (at least 1) with the current gripper twists.
  StepResult Advance(double duration);
  /// Holds the grippers still (twists unchanged but not applied) and steps until settled.
  StepResult Settle(const SettleOptions& settle = {});
  /// One quasi-static command: the given twists for `duration`, then Settle, then the
  /// twists are reset to zero. result.steps/sim_time include both parts.
  StepResult Command(const std::vector<Twist>& V_WG, double duration, const SettleOptions& settle = {});

  // ---- truth -----------------------------------------------------------------------
  SimStatus status() const;
  double time() const;   ///< simulated time since construction [s]
  long steps() const;
  int NumNodes() const;
  const ObjectSpec& spec() const;
  const WorldOptions& options() const;
  const ObjectMesh& mesh() const;      ///< immutable rest model
  const Points& NodePositions() const;  ///< 3×N in W [m]; last finite state
  const Points& NodeVelocities() const; ///< 3×N [m/s]
  /// Current visible surface: same faces as mesh().rest_surface_W, current vertices.
  TriangleMesh SurfaceMesh() const;
  /// Samples the REST surface (see surface_sampler.h).
  std::vector<SurfaceSample> SampleRestSurface(const SurfaceSampleOptions& opt) const;
  /// Current true positions of the samples (3×M) [m].
  Points Evaluate(const std::vector<SurfaceSample>& samples) const;
  /// Max free-node speed [m/s] (grasped nodes excluded).
  double MaxFreeSpeed() const;
  SolverStats solver_stats() const;
  /// Overwrites node positions and velocities (e.g. perturbing for finite differences).
  /// Grasped nodes are left on their grippers. The new state is checked like a step
  /// result: if it is runaway or has too many inverted tets, status() becomes kDiverged
  /// and the previous state is kept.
  void SetNodeState(const Points& x_W, const Points& v_W);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  explicit SimWorld(std::unique_ptr<Impl> impl);
};

}  // namespace sb::sim
