#pragma once
/// Choosing the K feature points of the adaptive controller.
#include <vector>

#include "softbench/common/geometry.h"

namespace sb::ctrl {

/// Farthest-point sampling: k indices among `candidates` (indices into P's columns; empty =
/// every column) that spread over the candidates' extent. Deterministic: the first pick is
/// the candidate farthest from the candidates' centroid (ties: the earliest), each next pick
/// the candidate farthest from those already picked. Returns min(k, #candidates) distinct
/// indices in pick order. Throws std::invalid_argument for k < 1 or an index out of range.
std::vector<int> FarthestPointSample(const Points& P, const std::vector<int>& candidates, int k);

}  // namespace sb::ctrl
