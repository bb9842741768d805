#pragma once
/// Anderson acceleration (type II, Walker & Ni 2011; for local-global ARAP: Peng et al. 2018)
/// of a fixed-point iteration x ← g(x): from the last `depth` differences of g and of the
/// residual f = g(x) − x, the next iterate is x' = g_k − ΔG θ with θ = argmin ‖f_k − ΔF θ‖.
/// The caller guards it (LatticeFitter keeps x' only when it lowers the fit energy, else it takes
/// g_k and calls Restart()).
#include <Eigen/Core>

namespace sb::tracking {

class AndersonAcceleration {
 public:
  /// Sizes the history for vectors of `dim` entries and forgets it. depth >= 1.
  void Start(int dim, int depth);
  /// Forgets the differences (the next Extrapolate still differences against the last g, f).
  void Restart() { hist_ = 0, slot_ = 0; }
  /// Records this iteration's g = g(x_k) and f = g − x_k (dim entries each). Returns false
  /// when there is no history yet or θ is not finite; else true with *x_next = g − ΔG θ.
  bool Extrapolate(const Eigen::VectorXd& g, const Eigen::VectorXd& f, Eigen::VectorXd* x_next);

 private:
  int depth_ = 0, hist_ = 0, slot_ = 0;
  bool has_last_ = false;
  Eigen::MatrixXd dg_, df_;  // dim × depth: differences of g and of f (a ring of `depth` columns)
  Eigen::VectorXd g_, f_;    // the last g and f
};

}  // namespace sb::tracking
