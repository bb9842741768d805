#pragma once
/// Deformation Jacobians (paper §V-A) behind one interface, selectable by name.
///   J_sg = ∂(servoed node positions)/∂(gripped node positions) at quasi-static equilibrium
///          (3 n_s × 3 n_g, index conventions in partition.h), dimensionless;
///   J_sp = J_sg · G (3 n_s × 6 m; translation columns [m/m], rotation columns [m/rad]).
/// Variants (MakeJacobian names; the list and their properties are registered once in
/// softbench/controller/jacobian_variants.h):
///   "paper"                eq. (9)–(24) literally (A_i on absolute coordinates, three identical
///                          rows of Q, Schur complement of eq. 24). Not translation invariant.
///   "exact"                implicit-function Jacobian with the exact derivative of the polar
///                          rotations (arap_hessian.h); symmetric H; supernodal Cholesky of H_rr
///                          (LDLᵀ where H_rr is indefinite; ExactFactorization), r = servoed ∪
///                          free, ordered by AMD on the node graph, symbolic analysis reused
///                          between calls; refactored every call unless ExactSolver::kRefine.
///   "numeric"              central differences through the nonlinear ArapSolver (ARAP-SS).
///   "laplacian"            rotations frozen: H = L ⊗ I.
///   "diminishing-rigidity" Berenson et al. 2013 heuristic (J_sp is the primary output there).
///   "sim"                  runner-provided: the bench registers it (RegisterJacobian or a
///                          provider handed to ShapeServo).
#include <Eigen/Core>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "softbench/common/geometry.h"
#include "softbench/controller/jacobian_variants.h"
#include "softbench/lattice/arap.h"
#include "softbench/servo/hrr_factorization.h"
#include "softbench/servo/partition.h"
#include "softbench/servo/residual_solver.h"

namespace sb::servo {

/// kNotConverged: "numeric" only — an ARAP solve hit its iteration cap (matrix still filled).
/// ("exact" kRefine never returns an unconverged solve: it refactors instead.)
enum class JacobianStatus { kOk, kSingular, kNonFinite, kNotConverged };
const char* ToString(JacobianStatus s);

/// Per-frame input. s: current lattice s^c (3×nl) [m]; R: optimal rotations at s (the
/// tracker's R^o_i; nullptr = computed here); X_WG: gripper poses (only origins are used by
/// the ARAP variants; the sim provider may use the full pose).
struct JacobianInput {
  const Points* s = nullptr;
  const lattice::Rotations* R = nullptr;
  std::vector<Isometry3> X_WG;
};

struct JacobianResult {
  JacobianStatus status = JacobianStatus::kOk;
  Eigen::MatrixXd J_sg;     ///< 3 n_s × 3 n_g (empty when the variant cannot provide it).
  Eigen::MatrixXd J_sp;     ///< 3 n_s × 6 m.
  double cost_ms = 0.0;     ///< wall time of Compute() [ms].
  double sigma_min = 0.0;   ///< smallest singular value of J_sp.
  double sigma_max = 0.0;   ///< largest singular value of J_sp.
  std::string Report() const;  ///< one line, e.g. "exact: ok, 0.42 ms, sigma 3.1e-02..1.8e+00"
};

/// The interface. Instances hold per-partition precomputation (factorisation patterns,
/// solvers) and are therefore not thread-safe; one instance per controller.
class JacobianProvider {
 public:
  virtual ~JacobianProvider() = default;
  virtual std::string Name() const = 0;
  /// Never throws for numerical trouble (status instead); throws std::invalid_argument for
  /// inputs of the wrong shape (s columns != nl, X_WG size != grippers).
  virtual JacobianResult Compute(const JacobianInput& in) = 0;
};

/// How "exact" solves H_rr X = H_rg (·G).
///   kDirect  refactor H_rr numerically on every call (symbolic analysis reused). Default:
///            on servo_bench's 30 Hz closed-loop trajectories it is the faster of the two.
///   kRefine  keep the LDLᵀ factors of an earlier call's H_rr and iterate
///            X ← X + M⁻¹(B − H_rr X) with the current H_rr, warm-started from the previous
///            call's solution; converged when the correction is ≤ `tolerance` relative to X.
///            When the observed contraction says `max_refinements` steps cannot get there, H_rr
///            is refactored at the current shape and solved directly (and the stale attempt is
///            skipped for the next 1, 2, 4 … 16 calls while it keeps failing), so the result is
///            the exact Jacobian either way. Pays off only when H_rr changes very little
///            between calls: one step costs ≈ 1/3 of a factorisation on the 8×8×3 sheet.
enum class ExactSolver { kDirect, kRefine };
const char* ToString(ExactSolver s);
/// "direct" | "refine"; throws std::invalid_argument naming `field` otherwise.
ExactSolver ExactSolverFromString(const std::string& s, const std::string& field = "jacobian.exact.solver");

struct ExactJacobianOptions {
  /// Also form J_sg (3 n_g right-hand sides). false: solve only the 6 m right-hand sides
  /// H_rg·G for J_sp (J_sg left empty) — the fast path for the control loop.
  bool compute_jsg = true;
  ExactSolver solver = ExactSolver::kDirect;
  ExactFactorization factorization = ExactFactorization::kSupernodal;
  /// kRefine: stop when ‖ΔX‖_F ≤ tolerance·‖X‖_F (the remaining error is then ≈ ρ·tolerance,
  /// ρ < 1 the contraction of the stale factorisation). In (0, 1e-3].
  double tolerance = 1e-10;
  /// kRefine: refinement steps allowed before refactoring at the current shape (>= 1). Each
  /// step costs one H_rr product and one triangular solve pair, so more than ~2 cannot beat a
  /// refactorisation.
  int max_refinements = 2;
  void Validate(const std::string& prefix = "jacobian.exact") const;
};

/// What the "numeric" solves keep fixed while the gripped nodes are perturbed.
///   kFlipFlop       ARAP-SS: each solve is the nonlinear ArapSolver started from s, so the
///                   result is the Jacobian at the ARAP equilibrium the gripped positions imply
///                   (s itself only if s is an equilibrium).
///   kFixedResidual  each solve keeps the non-gripped nodes' ARAP gradient at its value at s
///                   (g_r(s') = g_r(s), ResidualSolver, stopped on the residual): the derivative
///                   of the same linearisation "exact" uses at s, equilibrium or not.
enum class NumericMethod { kFlipFlop, kFixedResidual };

struct NumericJacobianOptions {
  /// Central-difference step [m] (for gripper rotations [rad] times the lattice scale, see
  /// below). Truncation error ~ h²/ℓ² (ℓ ≈ edge length) vs solver error tol/h: with
  /// tol = 1e-13 m, h = 1e-5 m gives both < 1e-7 relative on lattices with ℓ ≳ 1 cm.
  double step = 1e-5;
  /// Per-gripper rotations are perturbed by step / ℓ_g rad, ℓ_g = max distance of the
  /// gripper's nodes from its origin (so node displacements are also ~ step).
  lattice::ArapSolveOptions solve{20000, 1e-13};
  /// true: J_sg by perturbing each gripped node DOF (3 n_g pairs of solves) and J_sp = J_sg·G;
  /// false: only J_sp, by perturbing each gripper twist DOF on SE(3) (6 m pairs of solves).
  bool per_node = true;
  NumericMethod method = NumericMethod::kFlipFlop;
  /// kFixedResidual: the residual solve's cap and tolerance on max |g_r − g_r(s)| [m].
  ResidualSolveOptions residual;
  void Validate(const std::string& prefix = "jacobian.numeric") const;
};

struct DiminishingRigidityOptions {
  double k_translation = 10.0;  ///< translational deformability k_t [1/m].
  double k_rotation = 10.0;     ///< rotational deformability k_r [1/m].
  void Validate(const std::string& prefix = "jacobian.diminishing_rigidity") const;
};

struct JacobianOptions {
  ExactJacobianOptions exact;
  NumericJacobianOptions numeric;
  DiminishingRigidityOptions diminishing_rigidity;
};

std::unique_ptr<JacobianProvider> MakePaperJacobian(const lattice::LatticeModel& model, const NodePartition& p);
std::unique_ptr<JacobianProvider> MakeExactJacobian(const lattice::LatticeModel& model, const NodePartition& p,
                                                    const ExactJacobianOptions& o = {});
/// Diagnostics of the last Compute() of an "exact" provider (for benchmarks and tests).
struct ExactSolveStats {
  int refinements = 0;           ///< refinement steps with stale factors (kRefine).
  bool refactored = false;       ///< H_rr was factored in this call (always, for kDirect).
  double last_correction = 0.0;  ///< ‖ΔX‖_F/‖X‖_F of the last refinement step.
  /// Of the last refactorisation: "supernodal_llt", or "simplicial_ldlt" where H_rr was not
  /// positive definite (empty if this call did not factor).
  const char* factorization = "";
};
/// Fills *out for a provider made by MakeExactJacobian; returns false for any other provider.
bool GetExactSolveStats(const JacobianProvider& J, ExactSolveStats* out);
std::unique_ptr<JacobianProvider> MakeNumericJacobian(const lattice::LatticeModel& model, const NodePartition& p,
                                                      const NumericJacobianOptions& o = {});
std::unique_ptr<JacobianProvider> MakeLaplacianJacobian(const lattice::LatticeModel& model, const NodePartition& p);
std::unique_ptr<JacobianProvider> MakeDiminishingRigidityJacobian(const lattice::LatticeModel& model,
                                                                  const NodePartition& p,
                                                                  const DiminishingRigidityOptions& o = {});

/// Factory by name. The model must outlive the provider.
using JacobianFactory = std::function<std::unique_ptr<JacobianProvider>(
    const lattice::LatticeModel&, const NodePartition&, const JacobianOptions&)>;
/// The registered variants' factories (the factory column of SB_JACOBIAN_VARIANTS in
/// softbench/controller/jacobian_variants.h), each defined in its variant's source file.
namespace variants {
#define SB_JACOBIAN_FACTORY_DECL(name, factory, traits, description)                                  \
  std::unique_ptr<JacobianProvider> factory(const lattice::LatticeModel&, const NodePartition&, \
                                            const JacobianOptions&);
SB_JACOBIAN_VARIANTS(SB_JACOBIAN_FACTORY_DECL)
#undef SB_JACOBIAN_FACTORY_DECL
}  // namespace variants
/// Registers (or replaces) a factory at run time, e.g. a test's variant or the bench's "sim";
/// it takes precedence over the registered list's. Not thread-safe.
void RegisterJacobian(const std::string& name, JacobianFactory factory);
/// Throws std::invalid_argument "servo.jacobian = <name>: must be one of ..." for unknown names,
/// and for a runner-provided variant ("sim") that no RegisterJacobian call supplied.
std::unique_ptr<JacobianProvider> MakeJacobian(const std::string& name, const lattice::LatticeModel& model,
                                               const NodePartition& p, const JacobianOptions& o = {});
/// The registered variants (jacobian_variants.h order), then names added by RegisterJacobian.
std::vector<std::string> JacobianNames();

// ---- hooks for Jacobians computed outside the controller (the bench's "sim") ----

/// Wraps a callable as a provider (cost and conditioning are filled in around the call).
using JacobianFunction = std::function<JacobianResult(const JacobianInput&)>;
std::unique_ptr<JacobianProvider> MakeFunctionJacobian(std::string name, JacobianFunction fn);

/// Settled servoed-node positions (3 × n_s, servoed order) for the given gripper poses; the
/// caller does whatever it takes (e.g. perturb a copy of the Bullet world and settle).
using MeasureServoed = std::function<Points(const std::vector<Isometry3>& X_WG)>;

/// J_sp by central differences per gripper DOF on SE(3): each gripper's pose is moved by
/// IntegrateTwist with a unit twist along one DOF for ±step (linear, [m]) or ±rot_step
/// (angular, [rad]), all other grippers held. 12·m calls of `measure`. Non-finite
/// measurements give status kNonFinite (and a zero matrix).
JacobianResult GripperFiniteDifferences(const std::vector<Isometry3>& X_WG, int num_servoed, double step,
                                        double rot_step, const MeasureServoed& measure);

// ---- functions shared by the variants (and useful to providers outside this module) ----

/// Fills sigma_min/max of J_sp and sets kNonFinite / kSingular (sigma_min <= 1e-10·sigma_max
/// or sigma_max == 0) on an kOk result.
void FinishJacobian(JacobianResult* r);
/// The same, then cost_ms = wall time since t0 (the variant's start), so the reported cost
/// includes the conditioning check.
void FinishJacobian(JacobianResult* r, std::chrono::steady_clock::time_point t0);
/// Gripper origins from poses, with the size checked against the partition.
std::vector<Vec3> GripperOrigins(const JacobianInput& in, const NodePartition& p);
/// Checks shapes of `in`; returns s (and fills R with the given or computed rotations).
const Points& CheckInput(const JacobianInput& in, const lattice::LatticeModel& model, const NodePartition& p,
                         lattice::Rotations* R);

}  // namespace sb::servo
