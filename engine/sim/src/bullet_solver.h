#pragma once
// Private (includes Bullet). Bullet's deformable body solver with tunable Newton/Krylov
// settings, an optional preconditioner for its CG, and iteration counts.
#include <BulletSoftBody/btDeformableBodySolver.h>

#include <algorithm>

#include "step_matrix.h"

namespace sb::sim::detail {

/// CG work since construction (diagnostics: `softbench perf` sim section, tests).
struct KrylovCounts {
  long solves = 0;      ///< CG solves (one per Newton iteration per step)
  long iterations = 0;  ///< CG iterations summed over the solves
  long capped = 0;      ///< solves that stopped at the iteration cap
  long factorizations = 0;  ///< step-matrix factorisations (preconditioner only)
};

/// Exposes the protected Newton/Krylov settings. Bullet's default CG tolerance
/// (SIMD_EPSILON) is never reached in double precision: every step would run 300 iterations.
///
/// The implicit step is Bullet's own loop (btDeformableBodySolver::solveDeformableConstraints,
/// implicit, no line search: same calls in the same order), with two additions: it counts
/// CG iterations, and, if a preconditioner is set, Bullet's CG uses it instead of the
/// identity it would use; it is prepared (kept or refactored, see step_matrix.h) once the
/// Newton iterate's state (q, corotations) is updated.
class TunableDeformableSolver : public btDeformableBodySolver {
 public:
  void SetNewton(int iterations, btScalar tol) {
    m_maxNewtonIterations = iterations;
    m_newtonTolerance = tol;
  }
  void SetKrylov(int max_iterations, btScalar cg_tol, btScalar cr_tol) {
    m_cg.m_maxIterations = max_iterations;
    m_cg.m_tolerance = cg_tol;
    m_cr.m_maxIterations = max_iterations;
    m_cr.m_tolerance = cr_tol;
  }
  /// nullptr → Bullet's choice (identity in practice).
  void SetPreconditioner(StepCholeskyPreconditioner* p) { preconditioner_ = p; }
  KrylovCounts counts() const {
    KrylovCounts c = counts_;
    if (preconditioner_) c.factorizations = preconditioner_->factorizations();
    return c;
  }

  // Bullet calls this every step (world reinitialize) with its mass preconditioner.
  void setPreconditioner(int opt) override {
    btDeformableBodySolver::setPreconditioner(opt);
    if (preconditioner_) m_objective->m_preconditioner = preconditioner_;
  }

  void solveDeformableConstraints(btScalar dt) override {
    if (!m_implicit || m_lineSearch || !m_useProjection) {
      btDeformableBodySolver::solveDeformableConstraints(dt);
      return;
    }
    for (int i = 0; i < m_maxNewtonIterations; ++i) {
      updateState();
      // the inertia term of the residual
      int counter = 0;
      for (int k = 0; k < m_softBodies.size(); ++k) {
        btSoftBody* psb = m_softBodies[k];
        for (int j = 0; j < psb->m_nodes.size(); ++j) {
          if (psb->m_nodes[j].m_im > 0) m_residual[counter] = (-1. / psb->m_nodes[j].m_im) * m_dv[counter];
          ++counter;
        }
      }
      m_objective->computeResidual(dt, m_residual);
      if (m_objective->computeNorm(m_residual) < m_newtonTolerance && i > 0) break;
      m_objective->applyDynamicFriction(m_residual);
      const int it = Solve(dt);
      ++counts_.solves;
      counts_.iterations += it;
      updateDv();
      for (int j = 0; j < m_numNodes; ++j) {
        m_ddv[j].setZero();
        m_residual[j].setZero();
      }
    }
    updateVelocity();
  }

 private:
  // A kept factor that needs more than this many iterations is replaced (fresh factors
  // solve in 1; kept ones take 2–8). Measured (callgrind, 30 steps of a command at 1/60 s):
  // 8 costs 13 % less than 4 on the rope and 8 % on the foam block (fewer refactors);
  // the cloth refactors every step either way.
  static constexpr int kKeptFactorIterations = 8;

  // One Krylov solve of m_ddv; returns its iterations and counts a capped solve.
  int Solve(btScalar dt) {
    const int cap = m_cg.m_maxIterations;
    int it = 0;
    if (preconditioner_ && !preconditioner_->Prepare(dt)) {  // try the kept factor first
      m_cg.m_maxIterations = std::min(cap, kKeptFactorIterations);
      it = m_cg.solve(*m_objective, m_ddv, m_residual, false);
      m_cg.m_maxIterations = cap;
      const bool ok = it < std::min(cap, kKeptFactorIterations);
      preconditioner_->KeptFactorResult(ok);
      if (ok) return it;
      preconditioner_->Refactor(dt);  // then continue from where it got
    }
    const int more = m_cg.solve(*m_objective, m_ddv, m_residual, false);
    if (more >= cap) ++counts_.capped;
    return it + more;
  }

  StepCholeskyPreconditioner* preconditioner_ = nullptr;
  KrylovCounts counts_;
};

}  // namespace sb::sim::detail
