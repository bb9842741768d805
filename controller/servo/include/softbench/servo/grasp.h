#pragma once
/// Grasp matrix G_gp of paper eq. (26)–(28): v_g = G v_p maps the stacked gripper twists
/// v_p (6m, [v; w] per gripper, world frame) to the velocities of the gripped nodes
/// (3 n_g, "gripped order" of NodePartition::AllGripped()).
/// Rows per gripped node j of gripper l: [I, −[r_lj]×], r_lj = s_j − o_l, because a point
/// held by the gripper moves ṗ = v + w × r = v − [r]× w.
#include <Eigen/Core>
#include <vector>

#include "softbench/common/geometry.h"
#include "softbench/servo/partition.h"

namespace sb::servo {

/// s: current lattice (3×nl) [m]; gripper_origins: o_l per gripper in W [m].
/// Returns 3 n_g × 6 m (block diagonal). Precondition: one origin per gripper.
Eigen::MatrixXd GraspMatrix(const NodePartition& partition, const Points& s,
                            const std::vector<Vec3>& gripper_origins);

}  // namespace sb::servo
