#pragma once
/// `softbench jacobians`: run one episode and, at chosen servo frames, compute every registered
/// Jacobian variant (softbench/controller/jacobian_variants.h) on the same tracked state, and
/// compare them:
///   rel_err_at_equilibrium /     at the ARAP equilibrium s_eq reached from s^c (flip-flop, then
///   col_cos_at_equilibrium       the residual solve of residual_solver.h to max |g_r| < 1e-12 m):
///                                the variant at (s_eq, R(s_eq)) vs the numeric derivative there
///                                (‖J − J_ref‖_F / ‖J_ref‖_F; mean over J_sp's columns of their
///                                cosine). Like with like: for "exact" this is ~1e-8.
///   rel_err_fixed_residual /     at s^c itself: the variant vs the numeric derivative that keeps
///   col_cos_fixed_residual       the non-gripped nodes' ARAP gradient at its value at s^c
///                                (NumericMethod::kFixedResidual: the linearisation "exact" uses).
///   rel_err_vs_numeric / _vs_sim ‖J − J_ref‖_F / ‖J_ref‖_F (J_sp, all 6 m columns); "numeric" is
///                                the flip-flop ARAP-SS numeric started from s^c, i.e. the
///                                Jacobian at the equilibrium s^c's gripped positions imply,
///                                compared with variants evaluated at s^c (not like with like
///                                where s^c is not an equilibrium: see arap_equilibrium);
///   mean_cos_vs_sim               mean over K random gripper twists ξ (action-masked) of
///                                 cos(J ξ, true settled servoed-node motion of the Bullet
///                                 world, by central differences on clones, sim_jacobian.h);
///   mean_cos_vs_numeric           the same against J_numeric ξ;
///   sigma_min, ms                 smallest singular value of J_sp, cost of Compute [ms];
///   rel_err_vs_exact              ‖J − J_exact‖_F / ‖J_exact‖_F.
/// A reference that did not converge is never used: a frame where "numeric" stopped at its cap
/// (numeric_status not_converged), where the equilibrium's residual test failed, or where the
/// fixed-residual solve failed has the metrics against that reference left null, out of the
/// medians, and counted in jacobians.json "references" and the summary table's last column.
/// Per frame, `arap_equilibrium` {reference, long}: RMS displacement of the servoed nodes [m]
/// when the ARAP solve with s's own gripped positions starts from s (reference options, and
/// 20000 it / 1e-13 m), its status and iterations; `same_point` the equilibrium's status,
/// drift, residual and iterations.
/// "numeric" perturbs the 6 m gripper DOFs like the control loop's, but as a reference: step
/// 0.1 mm, ARAP solve {20000 it, 1e-12 m} (--reference-max-iterations overrides the cap);
/// "sim" uses servo.sim_stiffness_scale.
///
/// Outputs in out_dir: jacobians.json, jacobians.csv, jacobians_*.png, episode/ (the episode's
/// own results). With --dump, per evaluated frame N:
///   matrices/step<N>_<variant>.mtx   J_sp (Matrix Market, dense array, column-major), 3 n_s × 6 m:
///                                    row 3a + k = axis k of the a-th servoed node (partition
///                                    order), column 6 l + d = twist DOF d of gripper l
///                                    (vx, vy, vz, ωx, ωy, ωz in W about the gripper origin);
///   matrices/step<N>_inputs/         everything J_sp is computed from, in W [m]:
///     rest_points.csv   point,x,y,z  the rest cloud p^u the lattice was built around
///     lattice.json      nodes, margin, weights, prune_empty_cells (LatticeOptions), num_nodes
///     rest_nodes.csv    node,x,y,z   s^u
///     tets.csv          tet,a,b,c,d  tetrahedra (node indices)
///     edges.csv         i,j,w_ij     neighbour lists N_i with weights (both directions)
///     current_nodes.csv node,x,y,z   the tracked lattice s^c
///     rotations.csv     node,r00..r22 the tracker's rotations R^o_i (row-major)
///     partition.json    {gripped: [[nodes of gripper 0], ...], servoed: [...], free: [...]}
///     grippers.csv      gripper,origin_x,origin_y,origin_z,r00..r22  X_WG (the origins are the
///                       grasp matrix's: gripped node velocity = v + ω × (s_n − origin))
///     camera.json       {X_WC: 4×4} the camera pose (for the frame readings)
/// Numbers are written with 17 significant digits (they read back bit-exactly).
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
/// Optional `paper_readings: true` adds per frame `paper_readings`: the paper's Jacobian under
/// every coordinates × rows × frame reading (jacobian_same_point.h, docs/paper-jacobian.md) at
/// the equilibrium vs the derivative there, and their medians ("paper_readings", study.md).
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
  /// > 0: the flip-flop cap of the "numeric" reference (default 20000), e.g. 10 to see a
  /// reference that does not converge flagged and left out.
  int reference_max_iterations = 0;
};

/// 0 when every evaluated frame produced a finite result for every variant, 3 otherwise.
/// Throws std::invalid_argument for bad options (e.g. "--frames = x: ...").
int JacobiansCommand(const JacobiansCommandOptions& o);

/// Parses --frames: returns (every, list); every > 0 xor list non-empty.
/// Throws std::invalid_argument "--frames = <text>: ...".
void ParseFrameSpec(const std::string& text, int* every, std::vector<int>* list);

}  // namespace sb::bench
