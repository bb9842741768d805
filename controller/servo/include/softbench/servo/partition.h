#pragma once
/// Node partition of the lattice for servoing (paper §V-A, eq. 22): gripped nodes per
/// gripper, servoed nodes (any set, disjoint regions allowed), free = the rest.
/// Index conventions used by every Jacobian:
///   J_sg rows: servoed nodes in `servoed` order, 3 rows (x, y, z) each;
///   J_sg cols: gripped nodes, gripper 0's nodes first, 3 cols each ("gripped order");
///   J_sp cols: 6 per gripper, [v; w] (world frame, Twist convention).
#include <string>
#include <vector>

#include "softbench/common/geometry.h"
#include "softbench/lattice/lattice.h"

namespace sb::servo {

struct NodePartition {
  std::vector<std::vector<int>> gripped;  ///< per gripper, lattice node indices.
  std::vector<int> servoed;
  std::vector<int> free;  ///< filled by MakePartition: every node neither gripped nor servoed.

  int NumGrippers() const { return static_cast<int>(gripped.size()); }
  int NumGripped() const;
  /// Gripped nodes concatenated in gripper order (the J_sg column order).
  std::vector<int> AllGripped() const;
};

/// Validates and completes a partition (fills `free`). Throws std::invalid_argument naming
/// field and value for: zero grippers, a gripper with no nodes, a node index out of range,
/// a node gripped twice, servoed empty, a servoed node repeated or also gripped.
/// servoed empty on input with `servo_all_if_empty` = true means full servoing (n_f = 0).
NodePartition MakePartition(const lattice::LatticeModel& model, std::vector<std::vector<int>> gripped,
                            std::vector<int> servoed, bool servo_all_if_empty = false);

/// The k lattice nodes of s (3×nl) nearest each gripper origin (paper: k = 8). A node near
/// two grippers goes to the nearer one (sets stay disjoint). Throws for k < 1, no grippers,
/// or k·m > nl.
std::vector<std::vector<int>> NearestNodes(const Points& s, const std::vector<Vec3>& gripper_origins, int k = 8);

/// Nodes whose grid index along lattice `axis` falls in the given 1-based sections of
/// `num_sections` equal sections (T2.2: axis 0, 5 sections, {2, 4}; "middle 3 of 5": {2,3,4};
/// "one quarter": 4 sections, {1}). Section of grid index ix: floor(ix·num_sections / n_axis).
std::vector<int> NodesInSections(const lattice::LatticeModel& model, int axis, int num_sections,
                                 const std::vector<int>& sections);

/// Nodes on the outer surface of the lattice box (grid index 0 or n−1 along some axis).
std::vector<int> OuterSurfaceNodes(const lattice::LatticeModel& model);

/// `nodes` minus `remove` (keeps order). Handy for "servo a region except the gripped nodes".
std::vector<int> Without(const std::vector<int>& nodes, const std::vector<std::vector<int>>& remove);

}  // namespace sb::servo
