#include "softbench/tracking/rigid_icp.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "softbench/common/check.h"
#include "softbench/lattice/rotation_fit.h"

namespace sb::tracking {

void IcpOptions::Validate(const std::string& prefix) const {
  if (metric != IcpMetric::kPointToPoint && metric != IcpMetric::kPointToPlane)
    InvalidArgument(prefix + ".metric", static_cast<int>(metric), "must be kPointToPoint or kPointToPlane");
  if (max_iterations < 0) InvalidArgument(prefix + ".max_iterations", max_iterations, "must be >= 0");
  if (!(max_distance > 0) || !std::isfinite(max_distance))
    InvalidArgument(prefix + ".max_distance", max_distance, "must be finite and > 0 [m]");
  if (!(tolerance > 0) || !std::isfinite(tolerance)) InvalidArgument(prefix + ".tolerance", tolerance, "must be finite and > 0 [m]");
  if (!(point_weight >= 0) || !std::isfinite(point_weight))
    InvalidArgument(prefix + ".point_weight", point_weight, "must be finite and >= 0");
  if (!(coverage_distance > 0) || !std::isfinite(coverage_distance))
    InvalidArgument(prefix + ".coverage_distance", coverage_distance, "must be finite and > 0 [m]");
  if (min_pairs < 3) InvalidArgument(prefix + ".min_pairs", min_pairs, "must be >= 3");
  if (max_points < 0) InvalidArgument(prefix + ".max_points", max_points, "must be >= 0 (0 = all)");
}

IcpResult AlignRigid(const Points& src, const Points* src_n, int count, const Points& dst, const NeighbourIndex& dst_tree,
                     const IcpOptions& o, const Isometry3& X_init, IcpScratch* scratch) {
  SB_CHECK(count <= src.cols());
  const bool plane = o.metric == IcpMetric::kPointToPlane;
  SB_CHECK(!plane || (src_n != nullptr && src_n->cols() >= count));
  IcpScratch local;
  IcpScratch& sc = scratch ? *scratch : local;
  sc.pair_src.resize(count);
  sc.pair_dst.resize(count);
  IcpResult res;
  res.X = X_init;
  res.ok = true;
  const double maxd2 = o.max_distance * o.max_distance;
  const double cov2 = o.coverage_distance * o.coverage_distance;
  const int stride = (o.max_points > 0 && count > o.max_points) ? (count + o.max_points - 1) / o.max_points : 1;
  for (int it = 0; it < o.max_iterations; ++it) {
    const Mat3 R = res.X.linear();
    const Vec3 t = res.X.translation();
    int np = 0, ns = 0, nfar = 0;
    double sse = 0.0;
    Vec3 cx = Vec3::Zero(), cq = Vec3::Zero();
    for (int a = 0; a < count; a += stride) {
      const Vec3 x = R * src.col(a) + t;
      double d2;
      // Radius-limited: a pair beyond max_distance is rejected anyway, so its search can stop early.
      const int j = dst_tree.Nearest(x, &d2, o.max_distance);
      ++ns;
      if (j < 0 || d2 > cov2) ++nfar;
      if (j < 0 || d2 > maxd2) continue;
      sc.pair_src[np] = a;
      sc.pair_dst[np] = j;
      ++np;
      sse += d2;
      cx += x;
      cq += dst.col(j);
    }
    res.pairs = np;
    res.uncovered = ns > 0 ? static_cast<double>(nfar) / ns : 0.0;
    if (np < o.min_pairs) {
      res.ok = false;
      break;
    }
    res.rmse = std::sqrt(sse / np);
    cx /= np;
    cq /= np;
    // The step ΔX (acting on already-transformed points).
    Mat3 dR;
    Vec3 dt;
    if (!plane) {
      Mat3 H = Mat3::Zero();
      for (int k = 0; k < np; ++k) H += (R * src.col(sc.pair_src[k]) + t - cx) * (dst.col(sc.pair_dst[k]) - cq).transpose();
      dR = lattice::KabschRotation(H);
      dt = cq - dR * cx;
    } else {
      // Linearised about the centroid c = cx: x' = x + ω × (x − c) + v.
      Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      const double mu = o.point_weight;
      for (int k = 0; k < np; ++k) {
        const Vec3 x = R * src.col(sc.pair_src[k]) + t;
        const Vec3 q = dst.col(sc.pair_dst[k]);
        const Vec3 n = R * src_n->col(sc.pair_src[k]);
        const Vec3 r = x - cx;
        Eigen::Matrix<double, 6, 1> J;
        J << r.cross(n), n;
        A.noalias() += J * J.transpose();
        g.noalias() += J * n.dot(q - x);
        if (mu > 0) {
          // Rows [−[r]×, I] for the residual q − x.
          const Mat3 S = Skew(r);
          A.block<3, 3>(0, 0).noalias() += mu * (S.transpose() * S);
          A.block<3, 3>(0, 3).noalias() -= mu * S.transpose();
          A.block<3, 3>(3, 0).noalias() -= mu * S;
          A.block<3, 3>(3, 3) += mu * Mat3::Identity();
          g.head<3>().noalias() -= mu * (S.transpose() * (q - x));
          g.tail<3>() += mu * (q - x);
        }
      }
      // A tiny Tikhonov term keeps unobservable DOFs (a flat sheet's tangential slide) at 0.
      A.diagonal().array() += 1e-9 * (A.trace() / 6.0 + 1e-12);
      const Eigen::Matrix<double, 6, 1> d = A.ldlt().solve(g);
      const Vec3 w = d.head<3>();
      const double ang = w.norm();
      dR = ang > 0 ? Eigen::AngleAxisd(ang, w / ang).toRotationMatrix() : Mat3::Identity();
      dt = cx + d.tail<3>() - dR * cx;
    }
    if (!dR.allFinite() || !dt.allFinite()) {
      res.ok = false;
      break;
    }
    // Largest displacement of a paired point under the step.
    double step = 0.0;
    for (int k = 0; k < np; ++k) {
      const Vec3 x = R * src.col(sc.pair_src[k]) + t;
      step = std::max(step, ((dR - Mat3::Identity()) * x + dt).squaredNorm());
    }
    Isometry3 dX = Isometry3::Identity();
    dX.linear() = dR;
    dX.translation() = dt;
    res.X = dX * res.X;
    res.iterations = it + 1;
    if (std::sqrt(step) < o.tolerance) {
      res.converged = true;
      break;
    }
  }
  // Re-orthonormalise: many small steps accumulate rounding.
  const Eigen::Quaterniond qn(res.X.linear());
  res.X.linear() = qn.normalized().toRotationMatrix();
  return res;
}

}  // namespace sb::tracking
