#include "softbench/servo/partition.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <tuple>

#include "softbench/common/check.h"

namespace sb::servo {

int NodePartition::NumGripped() const {
  int n = 0;
  for (const auto& g : gripped) n += static_cast<int>(g.size());
  return n;
}

std::vector<int> NodePartition::AllGripped() const {
  std::vector<int> all;
  for (const auto& g : gripped) all.insert(all.end(), g.begin(), g.end());
  return all;
}

NodePartition MakePartition(const lattice::LatticeModel& model, std::vector<std::vector<int>> gripped,
                            std::vector<int> servoed, bool servo_all_if_empty) {
  const int nl = model.NumNodes();
  if (gripped.empty()) InvalidArgument("servo.partition.grippers", 0, "need at least one gripper");
  // role: 0 free, 1 gripped, 2 servoed
  std::vector<int> role(nl, 0);
  for (size_t g = 0; g < gripped.size(); ++g) {
    const std::string f = "servo.partition.gripped[" + std::to_string(g) + "]";
    if (gripped[g].empty()) InvalidArgument(f + ".size", 0, "every gripper needs at least one node");
    for (int n : gripped[g]) {
      if (n < 0 || n >= nl) InvalidArgument(f, n, "node index out of range [0, " + std::to_string(nl) + ")");
      if (role[n] != 0) InvalidArgument(f, n, "node gripped twice");
      role[n] = 1;
    }
  }
  if (servoed.empty() && servo_all_if_empty) {
    for (int i = 0; i < nl; ++i)
      if (role[i] == 0) servoed.push_back(i);
  }
  if (servoed.empty()) InvalidArgument("servo.partition.servoed.size", 0, "need at least one servoed node");
  for (int n : servoed) {
    if (n < 0 || n >= nl)
      InvalidArgument("servo.partition.servoed", n, "node index out of range [0, " + std::to_string(nl) + ")");
    if (role[n] == 1) InvalidArgument("servo.partition.servoed", n, "node is also gripped");
    if (role[n] == 2) InvalidArgument("servo.partition.servoed", n, "node listed twice");
    role[n] = 2;
  }
  NodePartition p;
  p.gripped = std::move(gripped);
  p.servoed = std::move(servoed);
  for (int i = 0; i < nl; ++i)
    if (role[i] == 0) p.free.push_back(i);
  return p;
}

std::vector<std::vector<int>> NearestNodes(const Points& s, const std::vector<Vec3>& origins, int k) {
  const int nl = static_cast<int>(s.cols());
  const int m = static_cast<int>(origins.size());
  if (m == 0) InvalidArgument("servo.grippers", 0, "need at least one gripper");
  if (k < 1) InvalidArgument("servo.gripped_nodes_per_gripper", k, "must be >= 1");
  if (static_cast<long>(k) * m > nl)
    InvalidArgument("servo.gripped_nodes_per_gripper", k,
                    "k * grippers must be <= node count " + std::to_string(nl));
  // Assign each node to its nearest gripper, then take the k nearest of each gripper's own
  // nodes; if a gripper owns fewer than k, it takes the nearest unassigned-to-it nodes that
  // are not in another gripper's chosen set.
  std::vector<std::vector<int>> out(m);
  std::vector<char> taken(nl, 0);
  // Greedy by global distance rank keeps sets disjoint and each node with the nearer gripper.
  std::vector<std::tuple<double, int, int>> cand;
  cand.reserve(static_cast<size_t>(nl) * m);
  for (int g = 0; g < m; ++g)
    for (int i = 0; i < nl; ++i) cand.emplace_back((s.col(i) - origins[g]).squaredNorm(), g, i);
  std::sort(cand.begin(), cand.end());
  for (const auto& [d, g, i] : cand) {
    if (taken[i] || static_cast<int>(out[g].size()) >= k) continue;
    taken[i] = 1;
    out[g].push_back(i);
  }
  return out;
}

std::vector<int> NodesInSections(const lattice::LatticeModel& model, int axis, int num_sections,
                                 const std::vector<int>& sections) {
  if (axis < 0 || axis > 2) InvalidArgument("servo.region.axis", axis, "must be 0, 1 or 2");
  const int n_axis = model.GridSize()[axis];
  if (num_sections < 1 || num_sections > n_axis)
    InvalidArgument("servo.region.num_sections", num_sections,
                    "must be in [1, nodes along the axis = " + std::to_string(n_axis) + "]");
  for (int sec : sections)
    if (sec < 1 || sec > num_sections)
      InvalidArgument("servo.region.sections", sec, "must be in [1, " + std::to_string(num_sections) + "]");
  std::vector<int> out;
  for (int i = 0; i < model.NumNodes(); ++i) {
    const int sec = 1 + (model.GridIndex(i)[axis] * num_sections) / n_axis;
    if (std::find(sections.begin(), sections.end(), sec) != sections.end()) out.push_back(i);
  }
  return out;
}

std::vector<int> OuterSurfaceNodes(const lattice::LatticeModel& model) {
  std::vector<int> out;
  const auto& n = model.GridSize();
  for (int i = 0; i < model.NumNodes(); ++i) {
    const Eigen::Vector3i& g = model.GridIndex(i);
    bool surf = false;
    for (int a = 0; a < 3; ++a) surf = surf || g[a] == 0 || g[a] == n[a] - 1;
    if (surf) out.push_back(i);
  }
  return out;
}

std::vector<int> Without(const std::vector<int>& nodes, const std::vector<std::vector<int>>& remove) {
  std::vector<int> out;
  for (int n : nodes) {
    bool drop = false;
    for (const auto& r : remove) drop = drop || std::find(r.begin(), r.end(), n) != r.end();
    if (!drop) out.push_back(n);
  }
  return out;
}

}  // namespace sb::servo
