#include "softbench/servo/control.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>

#include "softbench/common/check.h"

namespace sb::servo {

const char* ToString(ActionMask m) {
  switch (m) {
    case ActionMask::kFull: return "full";
    case ActionMask::kTranslation: return "translation";
    case ActionMask::kPlanar: return "planar";
  }
  return "unknown";
}

ActionMask ActionMaskFromString(const std::string& s) {
  if (s == "full") return ActionMask::kFull;
  if (s == "translation") return ActionMask::kTranslation;
  if (s == "planar") return ActionMask::kPlanar;
  InvalidArgument("servo.control.mask", s, "must be one of full, translation, planar");
}

void ControlOptions::Validate(const std::string& prefix) const {
  auto finite = [&](const char* f, double v) {
    if (!std::isfinite(v)) InvalidArgument(prefix + "." + f, v, "must be finite");
  };
  finite("gain", gain);
  finite("gain_rotation", gain_rotation);
  finite("ramp_time", ramp_time);
  finite("damping", damping);
  finite("rcond", rcond);
  finite("singular_rcond", singular_rcond);
  finite("max_linear_speed", max_linear_speed);
  finite("max_angular_speed", max_angular_speed);
  if (!(gain > 0.0)) InvalidArgument(prefix + ".gain", gain, "must be > 0");
  if (gain_rotation == 0.0) InvalidArgument(prefix + ".gain_rotation", gain_rotation, "must be > 0 (or < 0 for 'same as gain')");
  if (ramp_time < 0.0) InvalidArgument(prefix + ".ramp_time", ramp_time, "must be >= 0");
  if (damping < 0.0) InvalidArgument(prefix + ".damping", damping, "must be >= 0");
  if (rcond < 0.0 || rcond >= 1.0) InvalidArgument(prefix + ".rcond", rcond, "must be in [0, 1)");
  if (singular_rcond < 0.0 || singular_rcond >= 1.0)
    InvalidArgument(prefix + ".singular_rcond", singular_rcond, "must be in [0, 1)");
  if (mask == ActionMask::kPlanar && !(plane_normal.norm() > 1e-9) )
    InvalidArgument(prefix + ".plane_normal.norm", plane_normal.norm(), "must be > 0 for the planar mask");
  if (!plane_normal.allFinite()) InvalidArgument(prefix + ".plane_normal", "non-finite", "must be finite");
  bool any = false;
  for (int i = 0; i < 6; ++i) {
    const double a = axis_gains[static_cast<size_t>(i)];
    if (!(a >= 0.0 && a <= 100.0))
      InvalidArgument(prefix + ".axis_gains[" + std::to_string(i) + "]", a, "must be in [0, 100]");
    any = any || a > 0.0;
  }
  if (!any) InvalidArgument(prefix + ".axis_gains", "[0, 0, 0, 0, 0, 0]", "at least one axis gain must be > 0");
}

Eigen::MatrixXd MaskBasis(ActionMask mask, const Vec3& plane_normal) {
  switch (mask) {
    case ActionMask::kFull: return Eigen::MatrixXd::Identity(6, 6);
    case ActionMask::kTranslation: {
      Eigen::MatrixXd T = Eigen::MatrixXd::Zero(6, 3);
      T.topRows<3>().setIdentity();
      return T;
    }
    case ActionMask::kPlanar: {
      const Vec3 n = plane_normal.normalized();
      // In-plane axes from the world axis least aligned with n, so that n = ±z gives exactly
      // x and y (masked DOFs exactly zero, not just 1e-17).
      Eigen::Index k;
      n.cwiseAbs().minCoeff(&k);
      Vec3 a = Vec3::Zero();
      a[k] = 1.0;
      if (n.cwiseAbs().maxCoeff() == 1.0) a = (std::abs(n.z()) == 1.0) ? Vec3::UnitX() : (std::abs(n.x()) == 1.0 ? Vec3::UnitY() : Vec3::UnitZ());
      const Vec3 t1 = (a - a.dot(n) * n).normalized();
      const Vec3 t2 = n.cross(t1);
      Eigen::MatrixXd T = Eigen::MatrixXd::Zero(6, 3);
      T.block<3, 1>(0, 0) = t1;
      T.block<3, 1>(0, 1) = t2;
      T.block<3, 1>(3, 2) = n;
      return T;
    }
  }
  return Eigen::MatrixXd::Identity(6, 6);
}

Eigen::MatrixXd DampedPseudoInverse(const Eigen::MatrixXd& A, double damping, double rcond) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double smax = sv.size() ? sv(0) : 0.0;
  Eigen::VectorXd inv(sv.size());
  for (Eigen::Index k = 0; k < sv.size(); ++k) {
    const double s = sv(k);
    inv(k) = (s > rcond * smax && s > 0.0) ? s / (s * s + damping * damping) : 0.0;
  }
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

ControlCommand ComputeCommand(const Eigen::MatrixXd& J_sp, const Eigen::VectorXd& e_s, double t,
                              const ControlOptions& o) {
  o.Validate();
  SB_CHECK(J_sp.cols() % 6 == 0);
  const int m = static_cast<int>(J_sp.cols() / 6);
  if (J_sp.rows() != e_s.size())
    InvalidArgument("servo.control.e_s.size", e_s.size(), "must equal J_sp rows " + std::to_string(J_sp.rows()));
  ControlCommand cmd;
  cmd.twists.assign(m, Twist{});
  if (!J_sp.allFinite() || !e_s.allFinite()) {
    cmd.singular = true;
    return cmd;
  }
  const Eigen::MatrixXd T1 = MaskBasis(o.mask, o.plane_normal);
  const int k = static_cast<int>(T1.cols());
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(6 * m, k * m);
  for (int l = 0; l < m; ++l) T.block(6 * l, k * l, 6, k) = T1;
  // Full mask: T = I, so J_sp T = J_sp exactly; skip the (3 n_s × 6m × 6m) product.
  const bool full = o.mask == ActionMask::kFull;
  const Eigen::MatrixXd Jr = full ? J_sp : Eigen::MatrixXd(J_sp * T);
  // Tall J (3 n_s >> 6 m): a Householder QR first, then the SVD of the small R factor
  // (J = Q R, R = U_R Σ Vᵀ), so the SVD costs O(k³) instead of JacobiSVD's sweeps over 3 n_s rows.
  Eigen::VectorXd rhs;
  Eigen::MatrixXd small;
  if (Jr.rows() > Jr.cols()) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Jr);
    small = qr.matrixQR().topRows(Jr.cols()).triangularView<Eigen::Upper>();
    rhs = (qr.householderQ().transpose() * e_s).head(Jr.cols());
  } else {
    small = Jr;
    rhs = e_s;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(small, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  cmd.sigma_max = sv.size() ? sv(0) : 0.0;
  cmd.sigma_min = sv.size() ? sv(sv.size() - 1) : 0.0;
  cmd.singular = cmd.sigma_max == 0.0 || cmd.sigma_min < o.singular_rcond * cmd.sigma_max ||
                 Jr.rows() < Jr.cols();
  Eigen::VectorXd inv(sv.size());
  for (Eigen::Index a = 0; a < sv.size(); ++a) {
    const double s = sv(a);
    inv(a) = (s > o.rcond * cmd.sigma_max && s > 0.0) ? s / (s * s + o.damping * o.damping) : 0.0;
  }
  const Eigen::VectorXd x = svd.matrixV() * (inv.asDiagonal() * (svd.matrixU().transpose() * rhs));
  const Eigen::VectorXd v = full ? x : Eigen::VectorXd(T * x);
  const double ramp = o.ramp_time > 0.0 ? std::clamp(t / o.ramp_time, 0.0, 1.0) : 1.0;
  const double kv = o.gain * ramp;
  const double kw = (o.gain_rotation > 0.0 ? o.gain_rotation : o.gain) * ramp;
  const Eigen::Vector3d av(o.axis_gains[0], o.axis_gains[1], o.axis_gains[2]);
  const Eigen::Vector3d aw(o.axis_gains[3], o.axis_gains[4], o.axis_gains[5]);
  const bool unit_gains = (av.array() == 1.0).all() && (aw.array() == 1.0).all();
  for (int l = 0; l < m; ++l) {
    Twist& tw = cmd.twists[l];
    tw.v = (-kv * v.segment<3>(6 * l)).cwiseProduct(av);
    tw.w = (-kw * v.segment<3>(6 * l + 3)).cwiseProduct(aw);
    if (!full && !unit_gains) {  // keep the masked DOFs exactly zero (T1 has orthonormal columns)
      Eigen::Matrix<double, 6, 1> t6;
      t6 << tw.v, tw.w;
      t6 = T1 * (T1.transpose() * t6);
      tw.v = t6.head<3>();
      tw.w = t6.tail<3>();
    }
    if (o.max_linear_speed > 0.0 && tw.v.norm() > o.max_linear_speed) {
      tw.v *= o.max_linear_speed / tw.v.norm();
      cmd.saturated = true;
    }
    if (o.max_angular_speed > 0.0 && tw.w.norm() > o.max_angular_speed) {
      tw.w *= o.max_angular_speed / tw.w.norm();
      cmd.saturated = true;
    }
    if (!tw.IsFinite()) tw = Twist{};
  }
  return cmd;
}

}  // namespace sb::servo
