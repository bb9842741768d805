#pragma once
// Private (includes Bullet). The matrix of Bullet's implicit step, assembled, and a sparse
// Cholesky preconditioner built from it.
//
// Bullet's implicit Euler step (one Newton iteration, projection) solves, by CG,
//   A·Δv = r,   A = M + dt·D + dt²·K   (free nodes; held nodes are projected out)
// with M the lumped masses [kg], D the damping Jacobian [N·s/m] and K the stiffness [N/m]
// at the predicted positions q = x + dt·v. Bullet only applies A matrix-free, and its CG is
// unpreconditioned (the mass preconditioner it installs is never initialised): on the thin,
// stiff tet bodies (rope, paper) that ran into the 300-iteration cap every step, i.e. the
// step was not solved to its tolerance.
//
// StepMatrix assembles the same A as 3×3 node blocks on the fixed node-adjacency pattern,
// from the same data Bullet's forces use (corotation, Dm⁻¹ and volume per tet; our springs,
// damping and table). StepCholeskyPreconditioner factors it (Eigen simplicial LDLᵀ, AMD
// order, pattern analysed once) and applies P⁻¹ inside Bullet's CG. Bullet's own operator
// and tolerance still define the solution; the preconditioner only changes how many
// iterations reach it. A term assembled only approximately (Neo-Hookean, approximated by
// its small-strain corotated linearisation) costs iterations, never accuracy.
//
// The factor is reused across steps while it stays good: A changes slowly (rotations,
// spring directions), and a factor from a few steps back still solves in a few iterations,
// while factoring costs ~15 iterations' worth on the 3-D foam bodies. The solver (see
// bullet_solver.h) first tries the kept factor with a small iteration budget; if that does
// not reach the tolerance it refactors at the current state and finishes the solve from
// where it got. The factor is also rebuilt when the held node set changes. The kept factor
// is state: Snapshot/CopyFrom carry it to a clone (refactored from the same matrix values,
// hence bit-identical), so clones continue bit-identically.
#include <BulletSoftBody/btSoftBody.h>
// btPreconditioner.h is not self-contained: it needs these three
#include <BulletSoftBody/btDeformableContactProjection.h>
#include <BulletSoftBody/btDeformableLagrangianForce.h>
#include <BulletSoftBody/btPreconditioner.h>

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <array>
#include <utility>
#include <vector>

namespace sb::sim::detail {

using Mat3d = Eigen::Matrix3d;

/// Symmetric block-sparse 3N×3N matrix on a fixed pattern (node pairs that share a tet or a
/// spring, plus the diagonal). Blocks are addressed by id (see BlockId), assembled, then
/// copied into a scalar CSC matrix whose pattern never changes.
class StepMatrix {
 public:
  /// `pairs`: node pairs (i ≠ j, either order, duplicates allowed) coupled by some force.
  StepMatrix(int num_nodes, const std::vector<std::pair<int, int>>& pairs);

  int NumNodes() const { return n_; }
  /// Id of block (i, j); the pair must be in the pattern (or i == j).
  int BlockId(int i, int j) const;
  void SetZero();
  Mat3d& Block(int id) { return blocks_[static_cast<size_t>(id)]; }
  const Mat3d& Block(int id) const { return blocks_[static_cast<size_t>(id)]; }
  void AddToDiagonal(int i, const Eigen::Vector3d& d) { Block(diag_[static_cast<size_t>(i)]).diagonal() += d; }

  /// The scalar matrix with rows/columns of `held` nodes replaced by the identity.
  const Eigen::SparseMatrix<double>& Scalar(const std::vector<char>& held);
  /// y = A·x over all nodes (held rows/columns not removed): for tests.
  Eigen::VectorXd Multiply(const Eigen::VectorXd& x) const;

 private:
  int n_;
  std::vector<int> row_start_;  // CSR over nodes: blocks of node i are [row_start_[i], row_start_[i+1])
  std::vector<int> col_;        // neighbour node of each block, sorted within a row
  std::vector<int> diag_;       // block id of (i, i)
  std::vector<Mat3d> blocks_;
  Eigen::SparseMatrix<double> scalar_;
};

/// Bullet-side inputs of the assembly: which forces exist and their parameters (the world
/// builds them; see world.cpp). Units as in object.h.
struct StepMatrixTerms {
  // corotated linear elasticity on the tets (Bullet's LE, or NH by its linearisation)
  bool tets = false;
  double mu = 0, lambda = 0;       ///< Lamé [Pa] of the elastic differential
  double damping_alpha = 0;        ///< LE mass damping α [1/s]
  double damping_beta = 0;         ///< LE stiffness damping β [s]
};

/// Per-step assembly of A for one soft body, plus the preconditioner Bullet's CG calls.
class StepCholeskyPreconditioner : public Preconditioner {
 public:
  /// Adds a force's contribution dt·D + dt²·K to the matrix (custom forces implement it).
  class Contributor {
   public:
    virtual ~Contributor() = default;
    virtual void AddToStepMatrix(btScalar dt, StepMatrix& A) const = 0;
  };

  StepCholeskyPreconditioner(btSoftBody* body, const StepMatrixTerms& terms,
                             const std::vector<std::pair<int, int>>& extra_pairs);

  void AddContributor(const Contributor* c) { contributors_.push_back(c); }
  /// Before a solve: refactors if there is no factor yet, it was made for another held
  /// node set or dt, or kept factors have recently failed one step after being made (the
  /// body changes too fast for keeping them: the hanging cloth). Returns true if the factor
  /// is of the current state.
  bool Prepare(btScalar dt);
  /// After a solve that tried the kept factor: whether it reached the tolerance in budget.
  void KeptFactorResult(bool ok);
  /// Assembles A at the body's current state (q, corotations, masses) and factors it.
  /// Returns false (and acts as the identity) if the factorisation fails.
  bool Refactor(btScalar dt);
  /// Makes this factor the one `o` holds (same matrix values → bit-identical factor).
  void CopyFrom(const StepCholeskyPreconditioner& o);
  long factorizations() const { return factorizations_; }

  // Preconditioner
  void operator()(const TVStack& x, TVStack& b) override;
  void reinitialize(bool) override {}

  const StepMatrix& matrix() const { return A_; }

 private:
  void AddTets(btScalar dt);
  void Factor();

  btSoftBody* body_;
  StepMatrixTerms terms_;
  StepMatrix A_;
  std::vector<std::array<Eigen::Vector3d, 4>> grad_;  // per tet: rest shape-function gradients [1/m]
  std::vector<std::array<int, 16>> tet_blocks_;        // per tet: block ids (a, c), a-major
  std::vector<const Contributor*> contributors_;
  std::vector<char> held_;
  // the matrix the factor was made from, and for which held set and dt
  Eigen::SparseMatrix<double> factored_;
  std::vector<char> factored_held_;
  btScalar factored_dt_ = 0;
  long factorizations_ = 0;
  int age_ = 0;         // solves since the factor was made
  int fresh_only_ = 0;  // solves left that refactor without trying the kept factor
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;
  bool analysed_ = false, ok_ = false;
  Eigen::VectorXd rhs_, sol_;
  Eigen::VectorXd solved_rhs_;  // the last input solved with this factor (sol_ is its solution)
  bool solved_ = false;
};

}  // namespace sb::sim::detail
