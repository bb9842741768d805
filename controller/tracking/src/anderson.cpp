#include "softbench/tracking/anderson.h"

#include <Eigen/Cholesky>
#include <algorithm>

#include "softbench/common/check.h"

namespace sb::tracking {

void AndersonAcceleration::Start(int dim, int depth) {
  SB_CHECK(dim >= 0 && depth >= 1);
  depth_ = depth;
  dg_.resize(dim, depth);
  df_.resize(dim, depth);
  g_.resize(dim);
  f_.resize(dim);
  has_last_ = false;
  Restart();
}

bool AndersonAcceleration::Extrapolate(const Eigen::VectorXd& g, const Eigen::VectorXd& f, Eigen::VectorXd* x_next) {
  SB_CHECK(depth_ > 0 && g.size() == g_.size() && f.size() == f_.size());
  if (has_last_) {
    dg_.col(slot_) = g - g_;
    df_.col(slot_) = f - f_;
    hist_ = std::min(hist_ + 1, depth_);
    slot_ = (slot_ + 1) % depth_;
  }
  g_ = g;
  f_ = f;
  has_last_ = true;
  if (hist_ == 0) return false;
  const auto dF = df_.leftCols(hist_), dG = dg_.leftCols(hist_);
  Eigen::MatrixXd M = dF.transpose() * dF;
  // A tiny Tikhonov term keeps M definite when the differences are (nearly) dependent.
  M.diagonal().array() += 1e-10 * (M.trace() / hist_ + 1e-300);
  const Eigen::VectorXd th = M.ldlt().solve(dF.transpose() * f_);
  if (!th.allFinite()) return false;
  *x_next = g_ - dG * th;
  return true;
}

}  // namespace sb::tracking
