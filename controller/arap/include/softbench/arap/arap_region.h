#pragma once
/// A servoed region on a lattice (the paper states its partial tasks on the lattice: "sections
/// 2 and 4 of 5 along the longest axis", "one quarter", "the outer surface").
#include <string>
#include <vector>

#include "softbench/lattice/lattice.h"

namespace sb::arap {

struct RegionOptions {
  std::string kind = "full";   ///< full | sections | quarter | outer_surface | nodes
  int axis = 0;                ///< lattice axis for sections / quarter
  int of = 5;                  ///< number of equal sections
  std::vector<int> sections;   ///< 1-based sections
  std::vector<int> nodes;      ///< explicit node ids (kind = nodes)
  int half_axis = -1;          ///< -1 = off; else keep the half of the region on side half_side of the centre
  int half_side = 1;           ///< -1 or +1
};

/// The lattice nodes of the region (before removing gripped nodes), in a deterministic order.
std::vector<int> RegionNodes(const lattice::LatticeModel& model, const RegionOptions& r);

/// Object points (indices into the model's bindings = rest cloud columns) whose dominant
/// binding node is in `nodes`; every point for kind full, and every point if none qualifies.
std::vector<int> PointsOfNodes(const lattice::LatticeModel& model, const std::vector<int>& nodes, bool full);

}  // namespace sb::arap
