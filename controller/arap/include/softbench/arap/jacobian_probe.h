// Diagnostics only: Jacobian variants other than the one the control law uses, evaluated at
// the same state every servo step, so that one episode shows how each variant sees the path
// (conditioning, and whether the command actually sent reduces the error by its prediction).
// Its cost shows in the bench's ms_act column, not in the controller's ms_control.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "softbench/controller/controller.h"
#include "softbench/servo/jacobian.h"
#include "softbench/servo/servo.h"

namespace sb::arap {

class JacobianProbe {
 public:
  /// `names`: MakeJacobian names (not "sim": it needs the bench's world). Builds each provider
  /// with the control loop's Jacobian options and action mask.
  JacobianProbe(const std::vector<std::string>& names, const lattice::LatticeModel& model,
                const servo::NodePartition& partition, const servo::ServoOptions& options);

  /// Per variant v, adds the steps.csv columns
  ///   sigma_min_<v>, sigma_max_<v>  singular values of the action-masked J_sp at `in` (the
  ///                                 same matrix the control law would invert; translation
  ///                                 columns [m/m], rotation columns [m/rad]),
  ///   descent_<v>                   cos(J_sp,v · ξ, −e_s): whether the twist ξ actually sent
  ///                                 moves the servoed nodes towards the target according to v
  ///                                 (1: straight at it, 0: sideways, < 0: away) [-].
  /// `e_s`: s^c_s − s*_s in servoed order (3 n_s); `twists`: the command, one per gripper.
  void Evaluate(const servo::JacobianInput& in, const Eigen::VectorXd& e_s, const std::vector<Twist>& twists,
                ctrl::Diagnostics* d);

 private:
  std::vector<std::string> names_;
  std::vector<std::unique_ptr<servo::JacobianProvider>> providers_;
  Eigen::MatrixXd T_;  // 6 m × k m action-mask basis
};

}  // namespace sb::arap
