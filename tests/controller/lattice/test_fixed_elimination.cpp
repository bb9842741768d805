// Fixed-node elimination against a dense constrained solve, and the coupling's independence
// of the order in which the fixed nodes are given.
#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <catch2/catch.hpp>
#include <random>
#include <vector>

#include "softbench/lattice/fixed_elimination.h"

using namespace sb;
using namespace sb::lattice;

namespace {

// A weighted graph Laplacian over a ring with chords (every node couples to i±1 and i±5),
// plus 0.1 I: sparse, symmetric positive definite, fixed nodes coupled to several free ones.
Eigen::SparseMatrix<double> TestSystem(int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> wd(0.5, 2.0);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 0.1);
    for (int step : {1, 5}) {
      const int j = (i + step) % n;
      const double w = wd(*rng);
      t.emplace_back(i, j, -w), t.emplace_back(j, i, -w);
      t.emplace_back(i, i, w), t.emplace_back(j, j, w);
    }
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

// min ½ sᵀ A s − bᵀ s per coordinate subject to s_k = x_k, by the dense KKT system
// [A Cᵀ; C 0] [s; μ] = [b; x_k] (C selects the fixed nodes): no partition involved.
Eigen::MatrixXd DenseConstrained(const Eigen::SparseMatrix<double>& A, const Eigen::MatrixXd& b,
                                 const std::vector<int>& fixed, const Points& xk) {
  const int n = static_cast<int>(A.rows()), nk = static_cast<int>(fixed.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + nk, n + nk);
  K.topLeftCorner(n, n) = Eigen::MatrixXd(A);
  Eigen::MatrixXd r(n + nk, 3);
  r.topRows(n) = b;
  for (int k = 0; k < nk; ++k) {
    K(n + k, fixed[k]) = K(fixed[k], n + k) = 1.0;
    r.row(n + k) = xk.col(k).transpose();
  }
  return Eigen::FullPivLU<Eigen::MatrixXd>(K).solve(r).topRows(n);
}

}  // namespace

TEST_CASE("Fixed-node elimination matches a dense constrained solve", "[lattice][elimination]") {
  std::mt19937 rng(7);
  const int n = 24;
  const Eigen::SparseMatrix<double> A = TestSystem(n, &rng);
  const std::vector<int> fixed = {17, 3, 11, 20};  // not in index order, as gripped nodes
  std::uniform_real_distribution<double> ud(-1.0, 1.0);
  Points xk(3, fixed.size());
  for (int c = 0; c < xk.cols(); ++c) xk.col(c) = Vec3(ud(rng), ud(rng), ud(rng));
  Eigen::MatrixXd b(n, 3);
  for (int i = 0; i < n; ++i) b.row(i) << ud(rng), ud(rng), ud(rng);

  FixedElimination elim;
  elim.Analyze(A, fixed);
  REQUIRE(elim.NumFree() == n - static_cast<int>(fixed.size()));
  REQUIRE(std::is_sorted(elim.Free().begin(), elim.Free().end()));
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(elim.FreeBlock(A));
  REQUIRE(ldlt.info() == Eigen::Success);
  Eigen::MatrixXd coupling;
  elim.FixedRhs(A, xk, &coupling);
  const int nf = elim.NumFree();
  Eigen::MatrixXd bf(nf, 3);
  for (int a = 0; a < nf; ++a) bf.row(a) = b.row(elim.Free()[a]);
  const Eigen::MatrixXd xf = ldlt.solve(bf + coupling);
  const Eigen::MatrixXd dense = DenseConstrained(A, b, fixed, xk);
  for (int k = 0; k < static_cast<int>(fixed.size()); ++k)
    REQUIRE((dense.row(fixed[k]) - xk.col(k).transpose()).norm() < 1e-12);
  double err = 0.0, scale = 0.0;
  for (int a = 0; a < nf; ++a) {
    err = std::max(err, (xf.row(a) - dense.row(elim.Free()[a])).norm());
    scale = std::max(scale, dense.row(elim.Free()[a]).norm());
  }
  CHECK(err < 1e-10 * std::max(1.0, scale));

  // Negative control: without the fixed-node coupling the free solve must miss the dense one
  // by far more than the tolerance above (the coupling is what the check is about).
  const Eigen::MatrixXd uncoupled = ldlt.solve(bf);
  double miss = 0.0;
  for (int a = 0; a < nf; ++a) miss = std::max(miss, (uncoupled.row(a) - dense.row(elim.Free()[a])).norm());
  CHECK(miss > 1e-3);
}

TEST_CASE("The fixed-node coupling does not depend on the order of the fixed nodes", "[lattice][elimination]") {
  std::mt19937 rng(11);
  const int n = 30;
  const Eigen::SparseMatrix<double> A = TestSystem(n, &rng);
  // Node 10's four neighbours (9, 11, 5, 15) all fixed: a sum of four terms, whose value
  // depends on its order at round-off (two terms would commute exactly).
  std::vector<int> fixed = {15, 9, 25, 11, 5, 1};
  std::uniform_real_distribution<double> ud(-1.0, 1.0);
  // Positions with many significant bits, so a change of summation order shows in the last bit.
  Points xk(3, fixed.size());
  for (int c = 0; c < xk.cols(); ++c) xk.col(c) = Vec3(ud(rng), ud(rng), ud(rng)) * 1e3;
  FixedElimination e1, e2;
  e1.Analyze(A, fixed);
  Eigen::MatrixXd r1, r2;
  e1.FixedRhs(A, xk, &r1);
  // The same nodes and positions, the list reversed.
  std::vector<int> rev(fixed.rbegin(), fixed.rend());
  Points xr = xk.rowwise().reverse();
  e2.Analyze(A, rev);
  e2.FixedRhs(A, xr, &r2);
  REQUIRE(e1.Free() == e2.Free());
  CHECK((r1.array() == r2.array()).all());
  CHECK(Eigen::MatrixXd(e1.FreeBlock(A)) == Eigen::MatrixXd(e2.FreeBlock(A)));
  // The coupling is really nonzero where a free node neighbours a fixed one, so equality above
  // is not between two zero matrices.
  CHECK(r1.cwiseAbs().maxCoeff() > 1.0);
}
