#pragma once
/// Best-fit rotations, the one place for the project's polar / Kabsch fits (the ARAP rotations
/// of lattice/arap.h, the tracker's flip-flop, the rigid ICP step).
///
/// All of them maximise tr(Rᵀ F) over SO(3) (not O(3): a reflection is never returned).
///  - PolarRotation: by the 3×3 SVD F = U Σ Vᵀ, R = U D Vᵀ with D = diag(1, 1, det(U Vᵀ)) (the
///    column of the smallest singular value flipped, which costs least in tr(Rᵀ F)).
///  - PolarRotationNewton: Higham's scaled Newton polar iteration, the same rotation ~10×
///    cheaper where det F > 0 (else PolarRotation).
///  - RefineRotation(Pair): Newton steps on SO(3) from a warm start (the fit's fast path).
///  - KabschRotation: the rigid-registration form, R minimising Σ_k ‖R p_k − q_k‖² over
///    centred pairs, from H = Σ_k p_k q_kᵀ (= PolarRotation(Hᵀ) up to round-off).
#include "softbench/common/geometry.h"

namespace sb::lattice {

/// SVD polar rotation of F. A non-finite F gives the identity (the caller's finiteness check,
/// not a crash, reports it); a degenerate F (e.g. zero) some rotation.
Mat3 PolarRotation(const Mat3& F);

/// PolarRotation by X <- (γX + X⁻ᵀ/γ)/2 (quadratic, 5–8 iterations of a 3×3 inverse); falls
/// back to the SVD when det F <= 1e-12 ‖F‖³ or the iteration does not converge.
Mat3 PolarRotationNewton(const Mat3& F);

/// Refines *R towards the maximiser of tr(Rᵀ F) by Newton steps on SO(3) (Cayley-mapped).
/// true: converged (|θ| < 1e-5 rad on the last step); false: the start is too far (Newton's
/// Hessian not definite, or a step of |θ| >= 0.5), *R unspecified: take PolarRotationNewton.
bool RefineRotation(const Mat3& F, Mat3* R);
/// RefineRotation for two nodes at once (one per SSE2 lane, the same bits as two calls);
/// ok[l] is lane l's result.
void RefineRotationPair(const Mat3& Fa, const Mat3& Fb, Mat3* Ra, Mat3* Rb, bool ok[2]);

/// argmin_R Σ_k ‖R p_k − q_k‖² for H = Σ_k p_k q_kᵀ (p, q centred): H = U Σ Vᵀ, R = V D Uᵀ.
Mat3 KabschRotation(const Mat3& H);

}  // namespace sb::lattice
