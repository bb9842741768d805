#include "softbench/baselines/feature_sampling.h"

#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace sb::ctrl {

std::vector<int> FarthestPointSample(const Points& P, const std::vector<int>& candidates, int k) {
  if (k < 1) throw std::invalid_argument("features = " + std::to_string(k) + ": must be >= 1");
  std::vector<int> c = candidates;
  if (c.empty()) {
    c.resize(P.cols());
    std::iota(c.begin(), c.end(), 0);
  }
  for (int i : c)
    if (i < 0 || i >= P.cols())
      throw std::invalid_argument("feature candidate " + std::to_string(i) + ": out of range of " +
                                  std::to_string(P.cols()) + " points");
  if (c.empty()) return {};
  Vec3 centroid = Vec3::Zero();
  for (int i : c) centroid += P.col(i);
  centroid /= static_cast<double>(c.size());

  // d[j]: distance of candidate j to the picked set (to the centroid before the first pick).
  std::vector<double> d(c.size());
  for (size_t j = 0; j < c.size(); ++j) d[j] = (P.col(c[j]) - centroid).norm();
  std::vector<int> picked;
  const int n = std::min<int>(k, static_cast<int>(c.size()));
  while (static_cast<int>(picked.size()) < n) {
    size_t best = 0;
    for (size_t j = 1; j < c.size(); ++j)
      if (d[j] > d[best]) best = j;
    picked.push_back(c[best]);
    const Vec3 p = P.col(c[best]);
    for (size_t j = 0; j < c.size(); ++j)
      d[j] = picked.size() == 1 ? (P.col(c[j]) - p).norm() : std::min(d[j], (P.col(c[j]) - p).norm());
    d[best] = -1.0;  // never again (duplicates of a picked point have d = 0 and come last)
  }
  return picked;
}

}  // namespace sb::ctrl
