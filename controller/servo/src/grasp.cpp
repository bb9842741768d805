#include "softbench/servo/grasp.h"

#include "softbench/common/check.h"

namespace sb::servo {

Eigen::MatrixXd GraspMatrix(const NodePartition& partition, const Points& s,
                            const std::vector<Vec3>& origins) {
  const int m = partition.NumGrippers();
  if (static_cast<int>(origins.size()) != m)
    InvalidArgument("servo.gripper_origins.size", origins.size(), "must equal the gripper count " + std::to_string(m));
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(3 * partition.NumGripped(), 6 * m);
  int row = 0;
  for (int l = 0; l < m; ++l) {
    for (int j : partition.gripped[l]) {
      G.block<3, 3>(row, 6 * l).setIdentity();
      G.block<3, 3>(row, 6 * l + 3) = -Skew(s.col(j) - origins[l]);
      row += 3;
    }
  }
  return G;
}

}  // namespace sb::servo
