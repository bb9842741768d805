// Finite-difference tests of the exact rotation derivative and ARAP Hessian (docs/math.md).
#include <catch2/catch.hpp>
#include <stdexcept>

#include "servo_fixtures.h"
#include "softbench/servo/arap_hessian.h"

using namespace sb;
using namespace sb::lattice;
using namespace sb::servo;
using namespace sb::servo::testing;

namespace {

Vec3 LogSO3(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Points RandomField(int nl, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Points d(3, nl);
  for (int k = 0; k < d.size(); ++k) d.data()[k] = n(rng);
  return d;
}

Vec3 Axial(const Mat3& S) { return Vec3(S(2, 1), S(0, 2), S(1, 0)); }

}  // namespace

TEST_CASE("Rotation derivative omega matches finite differences on SO(3); the documented constant checked", "[arap_hessian]") {
  for (Shape sh : {Shape::kRope, Shape::kSheet, Shape::kVolume}) {
    const LatticeModel m = MakeLattice(sh);
    const Equilibrium eq = MakeEquilibrium(m, MakeGrippers(m), Deform::kTwisted);
    const Points ds = RandomField(m.NumNodes(), 11);
    Points omega;
    REQUIRE(RotationVelocity(m, eq.s, eq.R, ds, &omega));
    // h = 1e-7 (ds ~ 1 per coordinate): truncation O(h²) ~ 1e-14 rad, rounding ~ eps/h ~ 1e-9.
    const double h = 1e-7;
    Rotations Rp, Rm;
    ComputeRotations(m, eq.s + h * ds, &Rp);
    ComputeRotations(m, eq.s - h * ds, &Rm);
    double err = 0.0, err_design = 0.0, err_design_wrong = 0.0, scale = 0.0;
    const auto& off = m.NeighbourOffsets();
    const auto& idx = m.NeighbourIndices();
    const auto& w = m.NeighbourWeights();
    for (int i = 0; i < m.NumNodes(); ++i) {
      // Perturbation on the manifold: R(s ± h ds) = R(s) exp(±h [ω]×).
      const Vec3 fd = (LogSO3(eq.R[i].transpose() * Rp[i]) - LogSO3(eq.R[i].transpose() * Rm[i])) / (2 * h);
      err = std::max(err, (fd - omega.col(i)).norm());
      scale = std::max(scale, fd.norm());
      // docs/math.md's formula evaluated literally (independent of the library code):
      // ω = 2 (tr(P) I − P)⁻¹ axial(skew(Rᵀ dF)), skew(X) = (X − Xᵀ)/2.
      Mat3 F = Mat3::Zero(), dF = Mat3::Zero();
      for (int e = off[i]; e < off[i + 1]; ++e) {
        const int j = idx[e];
        const Vec3 eu = m.RestNodes().col(i) - m.RestNodes().col(j);
        F += w[e] * (eq.s.col(i) - eq.s.col(j)) * eu.transpose();
        dF += w[e] * (ds.col(i) - ds.col(j)) * eu.transpose();
      }
      const Mat3 P = eq.R[i].transpose() * F;
      const Mat3 X = eq.R[i].transpose() * dF;
      const Vec3 ax = Axial(0.5 * (X - X.transpose()));
      const Vec3 wd = 2.0 * (P.trace() * Mat3::Identity() - P).inverse() * ax;
      err_design = std::max(err_design, (fd - wd).norm());
      // Negative control: skew(X) = X − Xᵀ (a factor 2 off) must fail.
      const Vec3 wd_wrong = 2.0 * (P.trace() * Mat3::Identity() - P).inverse() * Axial(X - X.transpose());
      err_design_wrong = std::max(err_design_wrong, (fd - wd_wrong).norm());
    }
    INFO(Name(sh) << ": |omega - fd| " << err << " design " << err_design << " wrong " << err_design_wrong
                  << " scale " << scale);
    CHECK(err < 1e-6 * scale);
    CHECK(err_design < 1e-6 * scale);
    CHECK(err_design_wrong > 0.1 * scale);
  }
}

TEST_CASE("ARAP Hessian: symmetric and equal to finite differences of the gradient", "[arap_hessian]") {
  for (Shape sh : {Shape::kRope, Shape::kSheet, Shape::kVolume}) {
    for (Deform d : {Deform::kBent, Deform::kTwisted}) {
      const LatticeModel m = MakeLattice(sh);
      const Equilibrium eq = MakeEquilibrium(m, MakeGrippers(m), d);
      ArapHessian H(m);
      REQUIRE(H.Assemble(eq.s, eq.R));
      const Eigen::SparseMatrix<double> Hm = H.H();
      const Eigen::SparseMatrix<double> Ht = Hm.transpose();
      CHECK((Hm - Ht).norm() < 1e-12 * Hm.norm());
      const Points ds = RandomField(m.NumNodes(), 2);
      const Eigen::Map<const Eigen::VectorXd> v(ds.data(), ds.size());
      const Eigen::VectorXd Hv = Hm * v;
      // h = 1e-6 m: truncation ~ h²/ℓ² ~ 1e-9 relative, rounding ~ eps·|g|/h.
      const double h = 1e-6;
      Rotations Rp, Rm;
      ComputeRotations(m, eq.s + h * ds, &Rp);
      ComputeRotations(m, eq.s - h * ds, &Rm);
      const Points fd = (ArapGradient(m, eq.s + h * ds, Rp) - ArapGradient(m, eq.s - h * ds, Rm)) / (2 * h);
      const Eigen::Map<const Eigen::VectorXd> fdv(fd.data(), fd.size());
      const double rel = (Hv - fdv).norm() / fdv.norm();
      // Negative control: rotations frozen (H = L ⊗ I) is not the derivative.
      H.AssembleLaplacian();
      const double rel_lap = (H.H() * v - fdv).norm() / fdv.norm();
      INFO(Name(sh) << " " << Name(d) << ": rel " << rel << ", laplacian rel " << rel_lap);
      CHECK(rel < 1e-6);
      CHECK(rel_lap > 1e-2);
    }
  }
}
