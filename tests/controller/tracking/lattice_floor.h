#pragma once
/// The pure representation floor of a lattice: the best shape s for given true object
/// points, no ARAP prior (test_tracking_floor.cpp, and the scripted tests' may-fail bounds).
#include <Eigen/SparseCholesky>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "softbench/lattice/lattice.h"

namespace sb::testing {

/// argmin_s Σ_{j∈pts} ‖(B s)_j − T_j‖² + ε sᵀ L s. The tiny Laplacian term (ε = 1e-9) only
/// fixes the nodes no point is bound to (the margin nodes); it moves the others by ~ε relative.
inline Points LeastSquaresFit(const lattice::LatticeModel& m, const std::vector<int>& pts, const Points& T) {
  const int nl = m.NumNodes();
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nl, 3);
  for (int j : pts) {
    const lattice::PointBinding& b = m.Bindings()[j];
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) trip.emplace_back(b.nodes(r), b.nodes(c), b.bary(r) * b.bary(c));
      rhs.row(b.nodes(r)) += b.bary(r) * T.col(j).transpose();
    }
  }
  Eigen::SparseMatrix<double> A(nl, nl);
  A.setFromTriplets(trip.begin(), trip.end());
  A += 1e-9 * m.Laplacian();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  if (ldlt.info() != Eigen::Success) throw std::runtime_error("LeastSquaresFit: factorisation failed");
  const Eigen::MatrixXd x = ldlt.solve(rhs);
  return x.transpose();
}

/// The floor over all points of the model: RMS of B s* − T [m].
inline double RepresentationFloor(const lattice::LatticeModel& m, const Points& T) {
  std::vector<int> all(T.cols());
  for (int j = 0; j < static_cast<int>(T.cols()); ++j) all[j] = j;
  return std::sqrt((m.Embed(LeastSquaresFit(m, all, T)) - T).colwise().squaredNorm().mean());
}

}  // namespace sb::testing
