#pragma once
/// Step 4 of the tracking pipeline (paper §IV-D): deform the lattice s^c so that the matched
/// object points p_a^c = B_a s^c reach their targets t = p'_a^c under an ARAP prior, with
/// the gripper-held ("known") nodes eliminated.
///
/// Two systems, both factored once per call and re-solved in every flip-flop iteration
/// (rotations by SVD/polar, then the linear solve):
///  - kPaper (eq. 2 as written):  (Γ L + BᵀB) s = Γ b + Bᵀ t. Γ L is row-scaled, not
///    symmetric -> LU backends only.
///  - kSymmetric (energy consistent): minimises
///        Σ_i γ_i Σ_{j∈N_i} (w_ij/2) ‖e_ij − R_i e^u_ij‖²  +  λ ‖B_a s − t‖²,
///    whose normal equations are (L_Γ + λ BᵀB) s = b_Γ + λ Bᵀt with per-edge weights
///    w_ij (γ_i + γ_j)/2 in L_Γ and b_Γ,i = Σ_j (w_ij/2)(γ_i R_i + γ_j R_j) e^u_ij. SPD as soon
///    as every lattice component holds a matched point or a known node -> Cholesky.
///  With Γ = I both systems coincide.
/// Γ: γ_i = gamma_matched (paper: 0.1) for the nodes of tets that hold a matched point,
/// gamma_other (1) elsewhere.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "softbench/lattice/arap.h"
#include "softbench/lattice/fixed_elimination.h"
#include "softbench/lattice/lattice.h"
#include "softbench/lattice/sparse_backend.h"
#include "softbench/tracking/anderson.h"

namespace sb::tracking {

enum class TrackingSystem { kPaper, kSymmetric };

// The sparse solvers live with the lattice (sparse_backend.h); the fit's `backend` names one.
using lattice::ParseSparseBackend;
using lattice::SparseBackend;
using lattice::SparseSolver;
using lattice::ToString;

const char* ToString(TrackingSystem s);
/// Parses "paper" / "symmetric"; throws std::invalid_argument naming `field` otherwise.
TrackingSystem ParseTrackingSystem(const std::string& name, const std::string& field = "fit.system");

struct LatticeFitOptions {
  TrackingSystem system = TrackingSystem::kSymmetric;
  /// kAuto: the measured fastest for the system, kEigenLdlt (symmetric) or kKlu (paper).
  SparseBackend backend = SparseBackend::kAuto;
  /// Γ at nodes of tets holding matched points [-] (paper: 0.1, the default). 0.1 weakens the
  /// ARAP prior exactly where the nearest-neighbour targets pull, so their tangential bias (a
  /// target is the nearest cloud point, up to half a voxel off along the surface) can bend the
  /// lattice; `CameraTuned()` (Γ 1, λ 0.5) tracks the engine ground truth closer but lags a
  /// sudden slip of a servoed rope. Measurements: controller/tracking/README.md.
  double gamma_matched = 0.1;
  double gamma_other = 1.0;    ///< Γ elsewhere (paper: 1) [-]
  double data_weight = 1.0;    ///< λ on the data term (paper: 1) [-]
  /// Flip-flop cap (paper: converges in 5–8). Frames are warm-started from the previous one,
  /// so most frames stop here close to the fixed point; 5 slowed the start-offset recovery
  /// (controller/tracking/README.md, "Flip-flop convergence").
  int max_iterations = 10;
  /// Converged when the estimated distance of s to the flip-flop's fixed point is below
  /// tolerance [m]: max_i ‖Δs_i‖ of the last iteration times max(1, ρ/(1 − ρ)), ρ the
  /// recent ratio of successive steps (the flip-flop converges linearly, so the remaining
  /// steps form a geometric series); the first iteration's step alone. A bare step test says
  /// "converged" too early when ρ is near 1 (the slow bending modes). 0.1 mm is 1/20 of the
  /// 2 mm accuracy target.
  double tolerance = 1e-4;
  /// Also converged when an iteration lowers the fit energy E (the symmetric system's
  /// objective, see above; also evaluated for kPaper) by less than this fraction of E [-].
  /// 0 disables the test (only `tolerance` then stops the flip-flop). Off by default: it stops
  /// early while slow tangential modes still lag (controller/tracking/README.md).
  double energy_tolerance = 0.0;
  /// Rotations by Higham's scaled Newton polar iteration (SVD fallback when det F <= 0)
  /// instead of a 3×3 SVD per node: the same rotation, a fraction of the cost.
  bool fast_rotations = true;
  /// With fast_rotations: refine each R_i by Newton steps on SO(3) started from the R_i
  /// passed to Fit (the previous frame's, moved by ICP) and then from the previous
  /// flip-flop iteration's; 1–2 steps instead of a cold polar decomposition. Falls back to
  /// the cold polar when the start is too far (Newton's Hessian not definite). Converges to
  /// the same maximiser of tr(Rᵀ F_i) to ~1e-12.
  bool warm_rotations = true;
  /// Anderson acceleration of the flip-flop (symmetric system only; ignored for kPaper):
  /// extrapolate from the last `anderson_depth` iterates, energy-guarded (a step that does
  /// not lower E falls back to the plain one). 0 = off. Same fixed point in fewer iterations,
  /// but off by default: at the cap of 10 it costs as much per frame as it saves
  /// (controller/tracking/README.md).
  int anderson_depth = 0;
  void Validate(const std::string& prefix = "fit") const;
  /// Γ = 1 (uniform), λ = 0.5: the weights measured best on the camera ground truth (see
  /// gamma_matched); the other fields at their defaults.
  static LatticeFitOptions CameraTuned() {
    LatticeFitOptions o;
    o.gamma_matched = 1.0;
    o.data_weight = 0.5;
    return o;
  }
};

enum class FitStatus { kConverged, kNotConverged, kSolveFailed };
const char* ToString(FitStatus s);

struct LatticeFitResult {
  FitStatus status = FitStatus::kConverged;
  int iterations = 0;
  double last_change = 0.0;  ///< max node displacement in the last iteration [m]
  double remaining = 0.0;    ///< estimated distance to the fixed point after the last iteration [m] (see tolerance)
  double energy = 0.0;       ///< fit energy E at the returned s and R [m²]
  bool energy_stop = false;  ///< converged by energy_tolerance (not by tolerance)
  double factor_ms = 0.0;    ///< assembly + numeric factorisation [ms]
  double iterate_ms = 0.0;   ///< all flip-flop iterations [ms]
};

class LatticeFitter {
 public:
  /// Throws std::invalid_argument for bad options (incl. a Cholesky backend with kPaper).
  /// The model must outlive the fitter.
  LatticeFitter(const lattice::LatticeModel& model, const LatticeFitOptions& options);
  ~LatticeFitter();
  LatticeFitter(const LatticeFitter&) = delete;
  LatticeFitter& operator=(const LatticeFitter&) = delete;

  /// Nodes whose positions are given at every Fit (gripper-held). Re-runs the symbolic
  /// analysis; a no-op if the set is unchanged. Indices must be distinct and in range.
  void SetKnownNodes(const std::vector<int>& nodes);
  const std::vector<int>& KnownNodes() const { return known_; }

  /// matched: object-point indices (size n_a), targets: 3×(≥ n_a), known_positions: 3×n_k in
  /// the order of KnownNodes(). s: in = the initial guess, out = the fitted lattice (left
  /// unchanged on kSolveFailed, which is also returned when a lattice component holds neither
  /// a matched point nor a known node: its position would be undetermined).
  /// R: in = a warm start for the rotations when warm_rotations (ignored unless of size nl),
  /// out = the optimal rotations at the returned s (resized to nl).
  LatticeFitResult Fit(const std::vector<int>& matched, const Points& targets, const Points& known_positions,
                       Points* s, lattice::Rotations* R);

  const LatticeFitOptions& Options() const { return options_; }

 private:
  /// R_i at s (warm: refined from the R_i given); returns the ARAP part of E at (s, R) if
  /// `energy`, else 0 (the edge lengths are then not summed). Also forms the rotation parts
  /// of the next right-hand side (nb_, own_) from the new R.
  double Rotations(const Points& s, bool warm, bool energy, lattice::Rotations* R);
  double DataEnergy(const std::vector<int>& matched, const Points& targets, const Points& s) const;
  void Analyze();

  const lattice::LatticeModel* model_;
  LatticeFitOptions options_;
  std::vector<int> known_;
  Eigen::SparseMatrix<double> A_;          // full nl×nl, pattern of L
  lattice::FixedElimination elim_;         // the free block of A_ and the known-node coupling
  std::vector<int> edge_pos_, diag_pos_;  // value index in A_ of CSR edge e / diagonal i
  std::vector<std::array<int, 16>> tet_pos_;
  std::unique_ptr<SparseSolver> solver_;
  bool analyzed_ = false;
  std::vector<int> component_;  // connected component of each node (pruned lattices may split)
  int num_components_ = 0;
  // Per-call scratch.
  std::vector<double> gamma_;
  std::vector<char> tet_matched_, anchored_;
  Points data_rhs_, b_, s_new_;
  Points rest_edge_;            // per CSR edge e = (i, j): (w_ij / 2) (s^u_i − s^u_j)
  Points rest_edge_sum_;        // per node: Σ_e rest_edge_ (the R_i-rotated part of b_i)
  Points scat_re_;              // per CSR edge e = (i, j): rest_edge_ of the reverse edge (j, i)
  Points scat_gre_;             // per call: γ_i scat_re_ (symmetric) or scat_re_ (paper)
  Points nb_, own_;             // per node j: Σ_i R_i scat_gre_(i→j), and R_j rest_edge_sum_ (see Rotations)
  AndersonAcceleration anderson_;
  Eigen::VectorXd aa_g_, aa_f_, aa_x_;  // g(s), f = g(s) − s and the extrapolated s, free nodes flattened (x, y, z per node)
  std::vector<double> rest_sq_;  // per node: Σ_j (w_ij / 2) ‖s^u_i − s^u_j‖²
  Eigen::MatrixXd rhs_, x_, rhs_known_;
};

}  // namespace sb::tracking
