#include "softbench/arap/arap_region.h"

#include <algorithm>

#include "softbench/servo/partition.h"

namespace sb::arap {
namespace {
std::vector<int> Intersect(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> out;
  for (int x : a)
    if (std::find(b.begin(), b.end(), x) != b.end()) out.push_back(x);
  return out;
}
}  // namespace

std::vector<int> RegionNodes(const lattice::LatticeModel& model, const RegionOptions& r) {
  std::vector<int> nodes;
  const int nl = model.NumNodes();
  if (r.kind == "full") {
    for (int i = 0; i < nl; ++i) nodes.push_back(i);
  } else if (r.kind == "sections") {
    nodes = servo::NodesInSections(model, r.axis, r.of, r.sections);
  } else if (r.kind == "quarter") {
    const int other = r.axis == 0 ? 1 : 0;
    nodes = Intersect(servo::NodesInSections(model, r.axis, 2, {1}), servo::NodesInSections(model, other, 2, {1}));
  } else if (r.kind == "outer_surface") {
    nodes = servo::OuterSurfaceNodes(model);
  } else {
    nodes = r.nodes;
  }
  if (r.half_axis >= 0)
    nodes = Intersect(nodes, servo::NodesInSections(model, r.half_axis, 2, {r.half_side < 0 ? 1 : 2}));
  return nodes;
}

std::vector<int> PointsOfNodes(const lattice::LatticeModel& model, const std::vector<int>& nodes, bool full) {
  std::vector<char> in(model.NumNodes(), 0);
  for (int i : nodes) in[i] = 1;
  std::vector<int> points;
  const auto& B = model.Bindings();
  for (int j = 0; j < static_cast<int>(B.size()); ++j) {
    int k;
    B[j].bary.maxCoeff(&k);
    if (full || in[B[j].nodes[k]]) points.push_back(j);
  }
  if (points.empty())
    for (int j = 0; j < static_cast<int>(B.size()); ++j) points.push_back(j);
  return points;
}

}  // namespace sb::arap
