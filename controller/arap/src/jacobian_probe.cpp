#include "softbench/arap/jacobian_probe.h"
#include "softbench/controller/jacobian_variants.h"

#include <cmath>
#include <limits>

#include <Eigen/SVD>

#include "softbench/servo/control.h"

namespace sb::arap {

JacobianProbe::JacobianProbe(const std::vector<std::string>& names, const lattice::LatticeModel& model,
                             const servo::NodePartition& partition, const servo::ServoOptions& options)
    : names_(names) {
  for (const auto& n : names_) {
    if (servo::JacobianHas(n, servo::kRunnerProvided))
      throw std::invalid_argument("servo.probe_jacobians = sim: not available as a probe (needs the simulator)");
    providers_.push_back(servo::MakeJacobian(n, model, partition, options.jacobian_options));
  }
  const Eigen::MatrixXd T1 = servo::MaskBasis(options.control.mask, options.control.plane_normal);
  const int m = partition.NumGrippers();
  const Eigen::Index k = T1.cols();
  T_ = Eigen::MatrixXd::Zero(6 * m, k * m);
  for (int l = 0; l < m; ++l) T_.block(6 * l, k * l, 6, k) = T1;
}

void JacobianProbe::Evaluate(const servo::JacobianInput& in, const Eigen::VectorXd& e_s,
                             const std::vector<Twist>& twists, ctrl::Diagnostics* d) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd xi(6 * static_cast<Eigen::Index>(twists.size()));
  for (size_t g = 0; g < twists.size(); ++g) {
    xi.segment<3>(6 * static_cast<Eigen::Index>(g)) = twists[g].v;
    xi.segment<3>(6 * static_cast<Eigen::Index>(g) + 3) = twists[g].w;
  }
  for (size_t v = 0; v < providers_.size(); ++v) {
    const servo::JacobianResult J = providers_[v]->Compute(in);
    double smin = kNaN, smax = kNaN, descent = kNaN;
    const bool ok = J.status != servo::JacobianStatus::kNonFinite && J.J_sp.size() > 0 && J.J_sp.allFinite() &&
                    J.J_sp.rows() == e_s.size() && J.J_sp.cols() == xi.size();
    if (ok) {
      const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(J.J_sp * T_).singularValues();
      smax = sv.size() ? sv(0) : kNaN;
      smin = sv.size() ? sv(sv.size() - 1) : kNaN;
      const Eigen::VectorXd ds = J.J_sp * xi;
      const double den = ds.norm() * e_s.norm();
      if (den > 0.0) descent = -ds.dot(e_s) / den;
    }
    // A results file never holds NaN: a missing value is written as an empty cell by the bench.
    d->Set("sigma_min_" + names_[v], smin);
    d->Set("sigma_max_" + names_[v], smax);
    d->Set("descent_" + names_[v], descent);
  }
}

}  // namespace sb::arap
