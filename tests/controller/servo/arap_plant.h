#pragma once
// The ARAP "plant" for closed-loop tests: the object IS the ARAP model (quasi-static, no noise).
// Grippers rigidly carry their gripped nodes; every step re-solves the equilibrium.
#include <memory>

#include "servo_fixtures.h"

namespace sb::servo::testing {

class ArapPlant {
 public:
  ArapPlant(const lattice::LatticeModel& m, const Scene& sc) : m_(&m), sc_(sc), X_(sc.X_WG) {
    for (const auto& g : sc.gripped) fixed_.insert(fixed_.end(), g.begin(), g.end());
    solver_ = std::make_unique<lattice::ArapSolver>(m, fixed_);
    s_ = m.RestNodes();
    Solve();
  }
  void Apply(const std::vector<Twist>& V, double dt) {
    for (size_t l = 0; l < X_.size(); ++l) X_[l] = IntegrateTwist(X_[l], V[l], dt);
    Solve();
  }
  const Points& s() const { return s_; }
  const lattice::Rotations& R() const { return R_; }
  const std::vector<Isometry3>& X_WG() const { return X_; }
  lattice::ArapSolveResult last;

 private:
  void Solve() {
    Points pos(3, fixed_.size());
    int k = 0;
    for (size_t l = 0; l < X_.size(); ++l) {
      const Isometry3 T = X_[l] * sc_.X_WG[l].inverse();
      for (int n : sc_.gripped[l]) pos.col(k++) = T * Vec3(m_->RestNodes().col(n));
    }
    lattice::ArapSolveOptions o;
    o.max_iterations = 5000;
    o.tolerance = 1e-11;
    last = solver_->Solve(pos, &s_, &R_, o);
  }
  const lattice::LatticeModel* m_;
  Scene sc_;
  std::vector<Isometry3> X_;
  std::vector<int> fixed_;
  std::unique_ptr<lattice::ArapSolver> solver_;
  Points s_;
  lattice::Rotations R_;
};

}  // namespace sb::servo::testing
