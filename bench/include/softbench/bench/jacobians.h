#pragma once
/// `softbench jacobians` (Jacobian comparison): run one episode and, at chosen servo
/// frames, compute every Jacobian variant (paper, exact, numeric, laplacian,
/// diminishing-rigidity, sim) on the same tracked state, and compare them:
///   rel_err_vs_numeric / _vs_sim  ‖J − J_ref‖_F / ‖J_ref‖_F (J_sp, all 6 m columns);
///   mean_cos_vs_sim               mean over K random gripper twists ξ (action-masked) of
///                                 cos(J ξ, true settled servoed-node motion of the Bullet
///                                 world, by central differences on clones, sim_jacobian.h);
///   mean_cos_vs_numeric           the same against J_numeric ξ;
///   sigma_min, ms                 smallest singular value of J_sp, cost of Compute [ms];
///   rel_err_vs_exact              ‖J − J_exact‖_F / ‖J_exact‖_F.
/// Per frame, `arap_equilibrium` {reference, long}: RMS displacement of the servoed nodes [m]
/// when the ARAP solve with s's own gripped positions starts from s (reference options, and
/// 20000 it / 1e-13 m), its status and iterations. "numeric" differentiates solves started
/// from s, so it is the Jacobian at that equilibrium, while "exact" linearises at s: a large
/// drift means the two answer different questions (not a step or tolerance problem).
/// "numeric" perturbs the 6 m gripper DOFs like the control loop's, but as a reference: step
/// 0.1 mm, ARAP solve {1000 it, 1e-10} (the loop's {60 it, 1e-7} does not converge);
/// "sim" uses servo.sim_stiffness_scale.
///
/// Outputs in out_dir: jacobians.json, jacobians.csv, jacobians_*.png, episode/ (the episode's
/// own results), with --dump matrices/step<N>_<variant>.mtx (Matrix Market, dense array).
///
/// A study file (YAML with a top-level `study:` key, assets/jacobians/) lists runs
/// {name, scenario, set: [k=v ...]} plus common `set`, `frames`, `twists`; each run writes
/// out_dir/<name>/ and the study writes study.csv / study.md (median per run × variant).
/// Optional `numeric_checks: [{step, max_iterations, tolerance}, ...]` adds one "numeric"
/// variant per entry (named numeric_h<step>_it<N>_tol<tol>; unset keys = the reference's),
/// to see whether the reference's distance from exact/sim depends on its step or tolerance.
/// Optional `hessian_check: true` adds per frame `exact_hessian` {status, min_eig, max_eig,
/// negative_eigs, size, rel_err_dense_vs_exact} of exact's H_rr at s (dense; 3 n_r ≤ 3000)
/// and a variant "exact_abs" (−H_rr⁻¹H_rg with |λ| for λ: a saddle-free exact), because
/// exact is a minimiser's response only where H_rr ≻ 0.
#include <string>
#include <vector>

namespace sb::bench {

struct JacobiansCommandOptions {
  std::string scenario;          ///< scenario path / shipped name, or a study file
  std::string out_dir;           ///< "" = results/jacobians_<name>
  /// "N": every N-th servo frame (0, N, 2N, ...); "a,b,c": those servo frames. "" = the study
  /// file's value, else "15".
  std::string frames;
  int twists = -1;               ///< K random twists per frame (< 0: study value, else 8)
  bool dump = false;             ///< write each J_sp as Matrix Market
  std::vector<std::string> set;  ///< scenario overrides (applied after the study's)
  long long seed = -1;           ///< < 0: the scenario's seed
  bool plots = true;
};

/// 0 when every evaluated frame produced a finite result for every variant, 3 otherwise.
/// Throws std::invalid_argument for bad options (e.g. "--frames = x: ...").
int JacobiansCommand(const JacobiansCommandOptions& o);

/// Parses --frames: returns (every, list); every > 0 xor list non-empty.
/// Throws std::invalid_argument "--frames = <text>: ...".
void ParseFrameSpec(const std::string& text, int* every, std::vector<int>* list);

}  // namespace sb::bench
