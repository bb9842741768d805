#pragma once
/// The model-free deformation Jacobian of the adaptive baseline: J (3K × 6G) maps the stacked
/// gripper twists q̇ = [v_0; ω_0; v_1; ω_1; ...] (world frame, Twist convention) to the
/// velocities ṡ of K feature points (rows 3i..3i+2 = x, y, z of feature i).
///
///  - initial guess: the diminishing-rigidity model (Berenson, IROS 2013): a feature follows
///    a gripper rigidly, with a weight that decays with its rest distance to the points the
///    gripper holds;
///  - online: Broyden's rank-one secant update from observed (Δs, Δq) pairs, the adaptive
///    deformation Jacobian of Navarro-Alarcon et al. (IEEE T-RO 2016);
///  - control: a damped least-squares step restricted to the allowed twist components.
#include <Eigen/Core>
#include <vector>

#include "softbench/common/geometry.h"

namespace sb::ctrl {

/// Diminishing-rigidity Jacobian. For feature i (current position s_i, rest position r_i)
/// and gripper g (origin o_g, holding rest points H_g):
///   d_ig = min_{h ∈ H_g} |r_i − r_h|   (H_g empty: |r_i − o_g at the grasp|, given as held_rest),
///   w_ig = exp(−rigidity · d_ig),
///   J block (i, g) = w_ig [ I₃ ,  −[s_i − o_g]× ]      (the motion of a point rigidly held by g).
/// The rest distance stands in for the geodesic one: at rest the objects here are straight
/// or flat, where the two agree.
/// features_now / features_rest: 3×K [m]; held_rest[g]: 3×n_g rest points gripper g holds
/// (at least one column); origins: G gripper origins now [m]; rigidity [1/m] >= 0.
Eigen::MatrixXd DiminishingRigidityJacobian(const Points& features_now, const Points& features_rest,
                                            const std::vector<Points>& held_rest, const std::vector<Vec3>& origins,
                                            double rigidity);

/// Broyden's update  J += rate (Δs − J Δq) Δqᵀ / (Δqᵀ Δq + eps):  after it (rate 1) J maps
/// Δq exactly to Δs, and J is unchanged on directions orthogonal to Δq. Skipped (returns
/// false, J unchanged) when |Δq| < min_step: a tiny step's secant is the feature noise
/// divided by almost nothing. Δs: 3K [m]; Δq: 6G [m, rad] (twist·dt over the same interval).
bool BroydenUpdate(Eigen::MatrixXd* J, const Eigen::VectorXd& ds, const Eigen::VectorXd& dq, double rate,
                   double min_step, double eps = 1e-18);

/// The damped least-squares step q̇ = −J_a⁺ e over the allowed components: J_a = the columns
/// of J whose component c = col % 6 is allowed[c] (size 6), J_a⁺ = (J_aᵀJ_a + λ²I)⁻¹J_aᵀ with
/// λ = damping [units of J]. Forbidden components of the result are exactly 0. Optionally
/// the smallest / largest singular values of J_a. Non-finite J or e: zero step.
Eigen::VectorXd DampedStep(const Eigen::MatrixXd& J, const Eigen::VectorXd& e, const std::vector<bool>& allowed,
                           double damping, double* sigma_min = nullptr, double* sigma_max = nullptr);

}  // namespace sb::ctrl
