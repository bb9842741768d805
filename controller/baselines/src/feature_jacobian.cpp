#include "softbench/baselines/feature_jacobian.h"

#include <Eigen/SVD>
#include <cmath>
#include <limits>

#include "softbench/common/check.h"
#include "softbench/servo/control.h"

namespace sb::ctrl {

Eigen::MatrixXd DiminishingRigidityJacobian(const Points& features_now, const Points& features_rest,
                                            const std::vector<Points>& held_rest, const std::vector<Vec3>& origins,
                                            double rigidity) {
  SB_CHECK(features_now.cols() == features_rest.cols());
  SB_CHECK(held_rest.size() == origins.size());
  const int K = static_cast<int>(features_now.cols());
  const int G = static_cast<int>(origins.size());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3 * K, 6 * G);
  for (int g = 0; g < G; ++g) {
    SB_CHECK(held_rest[g].cols() > 0);
    for (int i = 0; i < K; ++i) {
      const double d = (held_rest[g].colwise() - features_rest.col(i)).colwise().norm().minCoeff();
      const double w = std::exp(-rigidity * d);
      J.block<3, 3>(3 * i, 6 * g) = w * Mat3::Identity();
      J.block<3, 3>(3 * i, 6 * g + 3) = -w * Skew(features_now.col(i) - origins[g]);
    }
  }
  return J;
}

bool BroydenUpdate(Eigen::MatrixXd* J, const Eigen::VectorXd& ds, const Eigen::VectorXd& dq, double rate,
                   double min_step, double eps) {
  SB_CHECK(J->rows() == ds.size() && J->cols() == dq.size());
  if (!ds.allFinite() || !dq.allFinite() || dq.norm() < min_step) return false;
  const Eigen::VectorXd r = ds - *J * dq;
  *J += (rate / (dq.squaredNorm() + eps)) * r * dq.transpose();
  return true;
}

Eigen::VectorXd DampedStep(const Eigen::MatrixXd& J, const Eigen::VectorXd& e, const std::vector<bool>& allowed,
                           double damping, double* sigma_min, double* sigma_max) {
  SB_CHECK(allowed.size() == 6 && J.rows() == e.size() && J.cols() % 6 == 0);
  std::vector<int> cols;
  for (int c = 0; c < J.cols(); ++c)
    if (allowed[c % 6]) cols.push_back(c);
  Eigen::VectorXd step = Eigen::VectorXd::Zero(J.cols());
  if (sigma_min) *sigma_min = 0.0;
  if (sigma_max) *sigma_max = 0.0;
  if (cols.empty() || !J.allFinite() || !e.allFinite()) return step;
  Eigen::MatrixXd Ja(J.rows(), static_cast<Eigen::Index>(cols.size()));
  for (size_t k = 0; k < cols.size(); ++k) Ja.col(static_cast<Eigen::Index>(k)) = J.col(cols[k]);
  if (sigma_min || sigma_max) {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Ja);
    const auto& sv = svd.singularValues();
    if (sigma_max) *sigma_max = sv.size() ? sv(0) : 0.0;
    // Fewer rows than allowed columns: the missing singular values are 0.
    if (sigma_min) *sigma_min = Ja.rows() < Ja.cols() || !sv.size() ? 0.0 : sv(sv.size() - 1);
  }
  // rcond 0: the damping alone regularises; dropping small σ would hide unexcited columns.
  const Eigen::VectorXd qa = -servo::DampedPseudoInverse(Ja, damping, 0.0) * e;
  for (size_t k = 0; k < cols.size(); ++k) step(cols[k]) = qa(static_cast<Eigen::Index>(k));
  return step;
}

}  // namespace sb::ctrl
