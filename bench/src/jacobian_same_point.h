#pragma once
/// Like-with-like Jacobian comparisons for `softbench jacobians` (jacobians.h): the ARAP
/// equilibrium reached from a tracked shape, numeric references that are converged or
/// flagged, the paper's Jacobian under the readings of docs/paper-jacobian.md, and the dump of
/// a frame's inputs in plain files.
#include <string>
#include <vector>


#include "softbench/lattice/arap.h"
#include "softbench/servo/jacobian.h"
#include "softbench/servo/jacobian_paper.h"

namespace sb::bench {

/// The ARAP equilibrium for s's own gripped positions, reached from s: the flip-flop
/// ArapSolver (up to `flipflop_cap` iterations, 1e-13 m), then ResidualSolver with target 0
/// until max |g_r| < residual_tolerance. converged = that residual test passed.
struct EquilibriumPoint {
  Points s;
  lattice::Rotations R;
  bool converged = false;
  double drift_rms_m = 0.0;  ///< RMS over the servoed nodes of |s_eq − s| [m]
  double residual_m = 0.0;   ///< max |g_r(s_eq)| [m]
  int flipflop_iterations = 0, residual_iterations = 0;
};
EquilibriumPoint EquilibriumFrom(const lattice::LatticeModel& model, const servo::NodePartition& p, const Points& s,
                                 int flipflop_cap = 20000, double residual_tolerance = 1e-12);

/// The numeric reference that differentiates at the given point: per gripper DOF (J_sp),
/// step 1e-7 m, NumericMethod::kFixedResidual with {50 iterations, 1e-13 m}. At an
/// equilibrium it is the equilibrium's derivative; at s^c it is the derivative of the
/// linearisation "exact" uses there.
servo::NumericJacobianOptions FixedResidualOptions();

/// ‖J − ref‖_F / ‖ref‖_F (NaN for empty or mismatched sizes).
double RelErr(const Eigen::MatrixXd& J, const Eigen::MatrixXd& ref);
/// Mean over columns of cos(J_c, ref_c) (columns of zero norm skipped; NaN if none).
double MeanColumnCosine(const Eigen::MatrixXd& J, const Eigen::MatrixXd& ref);

/// One reading of the paper's Jacobian: PaperHessian's reading, evaluated with the lattice
/// expressed in frame `frame` ("world"; "camera": the scenario's camera; "base": a robot base
/// 0.5 m from the lattice's rest centroid along −x, world-aligned axes) and mapped back to W.
struct PaperReadingSpec {
  std::string name;  ///< e.g. "absolute/summed/camera"
  servo::PaperReading reading;
  std::string frame;
};
/// Every coordinates × rows × frame combination (18); the literal reading in the world frame
/// is "absolute/summed/world" (= the "paper" variant).
std::vector<PaperReadingSpec> PaperReadings();
/// X_FW of a reading's frame.
Isometry3 ReadingFrame(const std::string& frame, const Isometry3& X_WC, const lattice::LatticeModel& model);
/// J_sp (in W) of the reading at (s, R, X_WG) [W], computed on the inputs expressed in F:
/// s_F = X_FW s, R_F = R_FW R, J_sg,W = (I ⊗ R_WF) J_sg,F (I ⊗ R_FW), J_sp = J_sg,W · G_W.
servo::JacobianResult PaperReadingJacobian(const lattice::LatticeModel& model, const servo::NodePartition& p,
                                           const Points& s, const lattice::Rotations& R,
                                           const std::vector<Isometry3>& X_WG, const servo::PaperReading& reading,
                                           const Isometry3& X_FW);

/// Writes a frame's Jacobian inputs into dir (created) as plain files, documented in
/// jacobians.h: rest_points.csv, lattice.json, rest_nodes.csv, tets.csv, edges.csv,
/// current_nodes.csv, rotations.csv, partition.json, grippers.csv, camera.json.
void DumpJacobianInputs(const std::string& dir, const lattice::LatticeModel& model, const servo::NodePartition& p,
                        const Points& s, const lattice::Rotations& R, const std::vector<Isometry3>& X_WG,
                        const Isometry3& X_WC);

}  // namespace sb::bench
