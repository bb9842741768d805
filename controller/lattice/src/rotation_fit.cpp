// Best-fit rotations (rotation_fit.h).
#include "softbench/lattice/rotation_fit.h"

#include <Eigen/SVD>
#include <cmath>

#include "softbench/common/sse2.h"

namespace sb::lattice {

namespace {

using sse2::V2;

// Refines R towards the rotation maximising f(R) = tr(Rᵀ F) by Newton steps on SO(3),
// R <- C(θ) R. With M = F Rᵀ: gradient v = (M₃₂ − M₂₃, M₁₃ − M₃₁, M₂₁ − M₁₂), Hessian
// −(tr M · I − sym M), so θ = (tr M · I − sym M)⁻¹ v; quadratic convergence from a warm
// start. f has a single local maximum on SO(3) (its other critical points are saddles or
// the minimum, where the Hessian is not definite), so a definite Hessian on every step
// means the iteration climbs to the same rotation the SVD gives. Returns false (R
// unspecified) when the start is too far: the caller then takes the cold polar.
// The step is mapped to SO(3) by the Cayley transform C(θ) (exactly orthogonal, equal to
// exp([θ]×) up to O(θ³), so convergence stays quadratic) and the 3×3 system is solved by its
// adjugate: no trigonometry, no library calls in the per-node hot loop.
// One Newton step of RefineRotation from R (3×3 arrays, column-major), written once for a
// scalar and for a 2-lane vector (two nodes at a time): each lane does the same IEEE
// operations in the same order, so both give the same bits. H = tr M · I − sym M is solved
// by its adjugate (one division, no dependent chain of divisions and square roots as in a
// Cholesky); h00, c22 (= h00 h11 − h10²) and det H are its leading minors (Sylvester).
template <class T>
struct NewtonStepOut {
  T h00, c22, det, a2;  // H positive definite iff h00, c22, det > 0; a2 = |θ|²
  T Rn[9];              // C(θ) R
};

template <class T>
inline void NewtonStep(const T* F, const T* R, NewtonStepOut<T>* o) {
  T M[9];  // F Rᵀ, column-major: M(r, c) = Σ_k F(r, k) R(c, k)
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M[r + 3 * c] = F[r] * R[c] + F[r + 3] * R[c + 3] + F[r + 6] * R[c + 6];
  const T v0 = M[2 + 3] - M[1 + 6], v1 = M[0 + 6] - M[2], v2 = M[1] - M[0 + 3];
  const T tr = M[0] + M[4] + M[8];
  const T h00 = tr - M[0], h11 = tr - M[4], h22 = tr - M[8];
  const T h10 = -0.5 * (M[1] + M[3]), h20 = -0.5 * (M[2] + M[6]), h21 = -0.5 * (M[5] + M[7]);
  const T c00 = h11 * h22 - h21 * h21, c01 = h20 * h21 - h10 * h22, c02 = h10 * h21 - h11 * h20;
  const T c11 = h00 * h22 - h20 * h20, c12 = h10 * h20 - h00 * h21, c22 = h00 * h11 - h10 * h10;
  const T det = h00 * c00 + h10 * c01 + h20 * c02;
  const T inv = 1.0 / det;
  const T t0 = (c00 * v0 + c01 * v1 + c02 * v2) * inv;
  const T t1 = (c01 * v0 + c11 * v1 + c12 * v2) * inv;
  const T t2 = (c02 * v0 + c12 * v1 + c22 * v2) * inv;
  o->h00 = h00, o->c22 = c22, o->det = det;
  o->a2 = t0 * t0 + t1 * t1 + t2 * t2;
  // Cayley: C = I + 2/(1 + |u|²) ([u]× + [u]×²), u = θ/2, [u]×² = u uᵀ − |u|² I written out.
  const T u0 = 0.5 * t0, u1 = 0.5 * t1, u2 = 0.5 * t2, uu = u0 * u0 + u1 * u1 + u2 * u2;
  const T k = 2.0 / (1.0 + uu);
  const T C[3][3] = {{1.0 + k * (u0 * u0 - uu), k * (u0 * u1 - u2), k * (u0 * u2 + u1)},
                     {k * (u1 * u0 + u2), 1.0 + k * (u1 * u1 - uu), k * (u1 * u2 - u0)},
                     {k * (u2 * u0 - u1), k * (u2 * u1 + u0), 1.0 + k * (u2 * u2 - uu)}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) o->Rn[r + 3 * c] = C[r][0] * R[3 * c] + C[r][1] * R[1 + 3 * c] + C[r][2] * R[2 + 3 * c];
}

// Step outcome of one lane: 0 = go on, 1 = converged, −1 = too far (caller: cold polar).
// Accepts Rn into R unless too far. |θ| >= 0.5 is beyond where one Newton step is
// trustworthy (also NaN). Quadratic convergence: after a step of |θ| < 1e-5 rad the
// remaining error is O(|θ|²) ~ 1e-10 rad, far below what the fit can see (an edge of a few
// cm moves by < 1e-11 m); stopping there saves the confirming iteration on most nodes.
inline int AcceptStep(double h00, double c22, double det, double a2, const double* Rn, double* R) {
  if (!(h00 > 0 && c22 > 0 && det > 0)) return -1;
  if (!(a2 < 0.25)) return -1;
  if (a2 > 0)
    for (int q = 0; q < 9; ++q) R[q] = Rn[q];
  return a2 < 1e-10 ? 1 : 0;
}

}  // namespace

Mat3 PolarRotation(const Mat3& F) {
  if (!F.allFinite()) return Mat3::Identity();
  Eigen::JacobiSVD<Mat3> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 U = svd.matrixU();
  const Mat3& V = svd.matrixV();
  if ((U * V.transpose()).determinant() < 0.0) U.col(2) = -U.col(2);
  return U * V.transpose();
}

// Polar rotation by Higham's scaled Newton iteration X <- (γX + X^{-T}/γ)/2, quadratically
// convergent (5–8 iterations of a 3×3 inverse, ~10× cheaper than a 3×3 JacobiSVD). Only valid
// for det F > 0 (else the orthogonal factor is a reflection): those, and any non-convergence,
// fall back to the SVD.
Mat3 PolarRotationNewton(const Mat3& F) {
  const double det = F.determinant();
  if (!(det > 1e-12 * std::pow(F.norm(), 3))) return PolarRotation(F);
  Mat3 X = F;
  for (int it = 0; it < 20; ++it) {
    const Mat3 Yt = X.inverse().transpose();
    const double g = std::sqrt(Yt.norm() / X.norm());
    const Mat3 Xn = 0.5 * (g * X + Yt / g);
    const double d = (Xn - X).cwiseAbs().maxCoeff();
    X = Xn;
    if (d < 1e-13) return X;
  }
  return PolarRotation(F);
}

bool RefineRotation(const Mat3& F, Mat3* R) {
  NewtonStepOut<double> o;
  for (int it = 0; it < 8; ++it) {
    NewtonStep(F.data(), R->data(), &o);
    const int r = AcceptStep(o.h00, o.c22, o.det, o.a2, o.Rn, R->data());
    if (r != 0) return r > 0;
  }
  return false;
}

// RefineRotation for two nodes at once, one per lane: the refine is a long dependent chain
// (products, adjugate, two divisions, Cayley), so a single node leaves the FP units mostly
// idle. ok[l] as RefineRotation's result for lane l; a lane that has stopped is carried
// along but no longer written.

void RefineRotationPair(const Mat3& Fa, const Mat3& Fb, Mat3* Ra, Mat3* Rb, bool ok[2]) {
  V2 F[9], R[9];
  for (int q = 0; q < 9; ++q) F[q] = V2{Fa.data()[q], Fb.data()[q]}, R[q] = V2{Ra->data()[q], Rb->data()[q]};
  double* out[2] = {Ra->data(), Rb->data()};
  bool active[2] = {true, true};
  ok[0] = ok[1] = false;
  NewtonStepOut<V2> o;
  for (int it = 0; it < 8 && (active[0] || active[1]); ++it) {
    NewtonStep(F, R, &o);
    for (int l = 0; l < 2; ++l) {
      if (!active[l]) continue;
      double Rn[9];
      for (int q = 0; q < 9; ++q) Rn[q] = o.Rn[q][l];
      const int r = AcceptStep(o.h00[l], o.c22[l], o.det[l], o.a2[l], Rn, out[l]);
      if (r != 0) active[l] = false, ok[l] = r > 0;
    }
    for (int q = 0; q < 9; ++q) R[q] = V2{out[0][q], out[1][q]};
  }
}

Mat3 KabschRotation(const Mat3& H) {
  Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 V = svd.matrixV();
  if ((V * svd.matrixU().transpose()).determinant() < 0) V.col(2) = -V.col(2);
  return V * svd.matrixU().transpose();
}

}  // namespace sb::lattice
