#pragma once
/// The bench-side "sim" Jacobian: J_sp of the servoed LATTICE nodes w.r.t. the
/// gripper twists (3 n_s × 6 m; translation columns [m/m], rotation columns [m/rad]), by
/// central differences on clones of the ground-truth Bullet world. It is the model-based
/// baseline of the stiffness-mismatch study: the clone carries the model stiffness
/// k_model = stiffness_scale · k_true (E for tet kinds, stretch and bend for mass-spring
/// kinds); the ground-truth world is never modified.
///
/// One Compute(): clone the world with the model material and Settle it (the model's
/// equilibrium at the current gripper poses), then for each gripper DOF k and sign ±:
/// clone that settled base, Command the gripper with a constant twist ±h_k·e_k / T for T
/// (so the pose moves by exactly IntegrateTwist(X, ±h_k·e_k, 1)), Settle, Evaluate the
/// object points p and map them to lattice nodes. 1 + 12·m settles.
///
/// Points → nodes: s = s_rest + M (p − p^u), M = (BᵀB + λ L)⁻¹ Bᵀ (per coordinate), with B
/// the lattice binding matrix (eq. 2) and L the lattice graph Laplacian (PSD). The
/// Dirichlet term makes nodes that bind no object point (lattice margin) the harmonic
/// interpolation of their neighbours instead of undefined; λ = regularisation ·
/// trace(BᵀB)/trace(L) keeps it small against the data term on bound nodes. Because the map
/// is affine, the rest reference cancels exactly in the central differences.
///
/// Statuses (never NaN): a clone that diverges or gives non-finite points → kNonFinite (zero
/// matrix); a settle that does not finish within settle.max_time → kNotConverged (matrix
/// filled from the unsettled states); otherwise FinishJacobian's kOk / kSingular.
#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <memory>
#include <string>
#include <vector>

#include "softbench/lattice/lattice.h"
#include "softbench/servo/control.h"
#include "softbench/servo/jacobian.h"
#include "softbench/sim/world.h"

namespace sb::bench {

struct ServoSpec;  // softbench/bench/scenario.h

struct SimJacobianOptions {
  double step = 2e-3;             ///< gripper translation step h [m]
  double rot_step = 0.02;         ///< gripper rotation step [rad]
  double stiffness_scale = 1.0;   ///< k_model / k_true (> 0)
  double command_time = 0.05;     ///< time over which a step is commanded [s] (≥ 1 sim step)
  double regularisation = 1e-3;   ///< relative λ of the Laplacian term (> 0)
  /// Settle of every clone. Tighter than the engine default (window_tol 5e-5 m would be 2.5 %
  /// of a 2 mm step); max_time caps the cost of a clone that will not settle.
  sim::SettleOptions settle{.speed_tol = 5e-4, .hold_steps = 5, .window = 0.1, .window_tol = 1e-5, .max_time = 4.0};
  void Validate(const std::string& prefix = "servo.sim") const;
};

/// The options a scenario asks for (servo.sim_stiffness_scale, servo.sim_settle_tolerance,
/// servo.sim_settle_max_time); the rest at their defaults.
SimJacobianOptions SimJacobianOptionsFor(const ServoSpec& servo);

/// The model material: the true one with its stiffness scaled (E for tet kinds; stretch and
/// bend for mass-spring kinds). Throws std::invalid_argument for scale <= 0.
sim::Material ScaledMaterial(const sim::Material& m, sim::ObjectKind kind, double scale);

/// Object points (3×n) → lattice nodes (3×nl) by the regularised least squares above.
class NodeFit {
 public:
  NodeFit(const lattice::LatticeModel& model, const Points& p_u, double regularisation);
  Points Nodes(const Points& p) const;

 private:
  const lattice::LatticeModel* model_;
  Points p_u_;
  Eigen::SparseMatrix<double> Bt_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
};

/// Result of one settled response (central difference along one twist direction).
struct Response {
  Eigen::VectorXd d;        ///< 3 n_s, servoed order: Δs / h
  servo::JacobianStatus status = servo::JacobianStatus::kOk;
  int sim_steps = 0;        ///< Bullet steps spent
};

class SimJacobian {
 public:
  /// model, samples and p_u (rest-surface samples and their rest positions) must outlive this.
  SimJacobian(const lattice::LatticeModel& model, std::vector<int> servoed, const std::vector<sim::SurfaceSample>& samples,
              const Points& p_u, SimJacobianOptions options);

  /// J_sp at the world's current state, with the model stiffness. Never throws for numerical
  /// trouble (status); cost_ms, sigma filled by FinishJacobian.
  servo::JacobianResult Compute(const sim::SimWorld& truth);

  /// Settled servoed-node motion per unit of the twist direction xi (6 m, [v; w] per
  /// gripper), by central differences ±h·xi on clones with material scale `scale` (1 = the
  /// true material). h is chosen so the largest gripper move is `step` / `rot_step`.
  Response TrueMotion(const sim::SimWorld& truth, const Eigen::VectorXd& xi, double scale = 1.0) const;
  /// The same for several directions, settling the base clone once.
  std::vector<Response> TrueMotions(const sim::SimWorld& truth, const std::vector<Eigen::VectorXd>& xis,
                                    double scale = 1.0) const;

  const SimJacobianOptions& Options() const { return opt_; }
  int LastSimSteps() const { return last_steps_; }

 private:
  std::unique_ptr<sim::SimWorld> SettledBase(const sim::SimWorld& truth, double scale, Response* r) const;
  Eigen::VectorXd Measure(const sim::SimWorld& base, const Eigen::VectorXd& xi, double h, Response* r) const;

  std::vector<int> servoed_;
  const std::vector<sim::SurfaceSample>* samples_;
  NodeFit fit_;
  SimJacobianOptions opt_;
  int last_steps_ = 0;
};

/// The Jacobian options the episode's control loop uses (ARAP-SS-style "numeric": 6 m
/// gripper DOFs, step 1 mm, solver {60 it, 1e-7}); shared with `softbench jacobians` so the
/// study measures the same providers the episodes run.
servo::JacobianOptions ControlLoopJacobianOptions();

}  // namespace sb::bench
