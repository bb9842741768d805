#pragma once
// The error metrics of an episode, shared by the runner (steps.csv, summary.json) and the
// replay of a recording (`softbench track`), so both compute them the same way.
#include <algorithm>
#include <cmath>
#include <vector>

#include "softbench/common/geometry.h"

namespace sb::bench {

/// RMS over points of |a_j − b_j| (a, b: 3×N) [m], over the columns `cols` or all; NaN for none.
inline double Rms(const Points& a, const Points& b, const std::vector<int>* cols = nullptr) {
  double s = 0;
  int n = 0;
  if (cols) {
    for (int j : *cols) s += (a.col(j) - b.col(j)).squaredNorm(), ++n;
  } else {
    s = (a - b).colwise().squaredNorm().sum();
    n = static_cast<int>(a.cols());
  }
  return n ? std::sqrt(s / n) : NAN;
}

/// Mean of v; NaN when empty.
inline double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

/// Largest finite-or-first value of v; NaN when empty.
inline double Max(const std::vector<double>& v) {
  double m = NAN;
  for (double x : v) m = std::isfinite(m) ? std::max(m, x) : x;
  return m;
}

}  // namespace sb::bench
