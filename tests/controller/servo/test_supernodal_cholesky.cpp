// SupernodalCholesky against dense LLᵀ on the real H_rr of the exact Jacobian (rope, sheet and
// volume lattices, bent equilibria), partitions into panels of every kind (relax 0 / 8 / huge),
// failure on non-positive-definite and non-finite input, determinism; and the exact Jacobian's
// fall-back to LDLᵀ where H_rr is indefinite.
#include <catch2/catch.hpp>
#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "servo_fixtures.h"
#include "softbench/servo/arap_hessian.h"
#include "softbench/servo/jacobian.h"
#include "softbench/servo/supernodal_cholesky.h"

using namespace sb;
using namespace sb::servo;
using namespace sb::servo::testing;
using RowMajor = SupernodalCholesky::RowMajorMatrix;

namespace {

// H restricted to r = all nodes that are not gripped (the exact Jacobian's H_rr for full
// servoing, up to the order of r), plus H_rg.
struct Blocks {
  Eigen::SparseMatrix<double> H_rr;
  Eigen::MatrixXd H_rg;
};

Blocks Restrict(const Eigen::SparseMatrix<double>& H, const std::vector<int>& gripped_nodes, int nl) {
  std::vector<int> slot(nl, -1), gslot(nl, -1);
  int nr = 0, ng = 0;
  for (int n : gripped_nodes) gslot[n] = ng++;
  for (int n = 0; n < nl; ++n)
    if (gslot[n] < 0) slot[n] = nr++;
  std::vector<Eigen::Triplet<double>> t;
  Blocks b;
  b.H_rg = Eigen::MatrixXd::Zero(3 * nr, 3 * ng);
  for (int c = 0; c < H.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(H, c); it; ++it) {
      const int rn = static_cast<int>(it.row()) / 3, cn = c / 3;
      if (slot[rn] < 0) continue;
      const int r = 3 * slot[rn] + static_cast<int>(it.row()) % 3;
      if (slot[cn] >= 0) t.emplace_back(r, 3 * slot[cn] + c % 3, it.value());
      else b.H_rg(r, 3 * gslot[cn] + c % 3) = it.value();
    }
  b.H_rr.resize(3 * nr, 3 * nr);
  b.H_rr.setFromTriplets(t.begin(), t.end());
  return b;
}

Blocks EquilibriumBlocks(Shape shape) {
  const lattice::LatticeModel m = MakeLattice(shape);
  const Scene sc = MakeGrippers(m);
  const Equilibrium eq = MakeEquilibrium(m, sc, Deform::kBent);
  ArapHessian hess(m);
  REQUIRE(hess.Assemble(eq.s, eq.R));
  std::vector<int> g;
  for (const auto& v : sc.gripped) g.insert(g.end(), v.begin(), v.end());
  return Restrict(hess.H(), g, m.NumNodes());
}

double Rel(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) { return (A - B).norm() / B.norm(); }

}  // namespace

TEST_CASE("supernodal Cholesky solves H_rr like dense LLT (rope, sheet, volume; any panel split)") {
  if (!SupernodalCholesky::Available()) return;  // no AVX2+FMA: Factor is always false (checked below)
  for (Shape shape : {Shape::kRope, Shape::kSheet, Shape::kVolume}) {
    const Blocks b = EquilibriumBlocks(shape);
    const Eigen::MatrixXd dense(b.H_rr);
    const Eigen::LLT<Eigen::MatrixXd> llt(dense);
    REQUIRE(llt.info() == Eigen::Success);  // at an ARAP equilibrium H_rr is positive definite
    const Eigen::MatrixXd X_ref = llt.solve(b.H_rg);
    for (int relax : {0, 8, 1 << 20}) {
      CAPTURE(Name(shape), relax);
      SupernodalCholesky chol;
      chol.Analyze(b.H_rr, relax);
      REQUIRE(chol.Factor(b.H_rr));
      const RowMajor X = chol.Solve(RowMajor(b.H_rg));
      CHECK(Rel(X, X_ref) < 1e-10);
      // Residual on the matrix itself (not only agreement with another factorisation).
      CHECK((dense * Eigen::MatrixXd(X) - b.H_rg).norm() / b.H_rg.norm() < 1e-10);
      // Panels: 3×3 node blocks are never split, and a huge relax merges whole parent chains.
      CHECK(chol.NumSupernodes() <= chol.Size() / 3);
      if (relax == 0) CHECK(chol.NumSupernodes() > 1);
    }
  }
}

TEST_CASE("supernodal Cholesky: refactoring new values reuses the analysis; results are deterministic") {
  if (!SupernodalCholesky::Available()) return;  // no AVX2+FMA: Factor is always false (checked below)
  Blocks b = EquilibriumBlocks(Shape::kSheet);
  SupernodalCholesky chol;
  chol.Analyze(b.H_rr);
  REQUIRE(chol.Factor(b.H_rr));
  const RowMajor X1 = chol.Solve(RowMajor(b.H_rg));
  // Same pattern, other values (a positive-definite shift): the old solution no longer fits.
  Eigen::SparseMatrix<double> shifted = b.H_rr;
  for (int k = 0; k < shifted.outerSize(); ++k) shifted.coeffRef(k, k) += 0.5;
  REQUIRE(chol.Factor(shifted));
  const RowMajor X2 = chol.Solve(RowMajor(b.H_rg));
  const Eigen::MatrixXd X2_ref = Eigen::MatrixXd(shifted).llt().solve(b.H_rg);
  CHECK(Rel(X2, X2_ref) < 1e-10);
  CHECK(Rel(X1, X2_ref) > 1e-3);  // negative control: the shift matters
  REQUIRE(chol.Factor(b.H_rr));
  const RowMajor X3 = chol.Solve(RowMajor(b.H_rg));
  CHECK((X3.array() == X1.array()).all());  // bit-identical
}

TEST_CASE("supernodal Cholesky: tiny and block-diagonal matrices") {
  if (!SupernodalCholesky::Available()) return;  // no AVX2+FMA: Factor is always false (checked below)
  // One 3×3 block.
  Eigen::Matrix3d A3;
  A3 << 4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 2;
  const Eigen::SparseMatrix<double> S3 = A3.sparseView();
  SupernodalCholesky c3;
  c3.Analyze(S3);
  REQUIRE(c3.Factor(S3));
  const RowMajor b3 = RowMajor::Identity(3, 3);
  CHECK(Rel(c3.Solve(b3), A3.inverse()) < 1e-14);
  CHECK(c3.NumSupernodes() == 1);
  // Block diagonal (no coupling between nodes): every node is its own elimination-tree root.
  const int nb = 7;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < nb; ++i)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t.emplace_back(3 * i + r, 3 * i + c, (r == c ? 2.0 + i : 0.0) + 0.1 * (r + c));
  Eigen::SparseMatrix<double> D(3 * nb, 3 * nb);
  D.setFromTriplets(t.begin(), t.end());
  SupernodalCholesky cd;
  cd.Analyze(D);
  REQUIRE(cd.Factor(D));
  CHECK(cd.NumSupernodes() == nb);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(3 * nb, 4);
  CHECK(Rel(cd.Solve(RowMajor(B)), Eigen::MatrixXd(D).llt().solve(B)) < 1e-13);
}

TEST_CASE("supernodal Cholesky refuses non-positive-definite and non-finite matrices") {
  if (!SupernodalCholesky::Available()) return;  // no AVX2+FMA: Factor is always false (checked below)
  const Blocks b = EquilibriumBlocks(Shape::kRope);
  SupernodalCholesky chol;
  chol.Analyze(b.H_rr);
  REQUIRE(chol.Factor(b.H_rr));  // positive control
  Eigen::SparseMatrix<double> indefinite = b.H_rr;
  for (int k = 0; k < 3; ++k) indefinite.coeffRef(k, k) = -indefinite.coeff(k, k);
  CHECK_FALSE(chol.Factor(indefinite));
  Eigen::SparseMatrix<double> nan = b.H_rr;
  nan.coeffRef(4, 4) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(chol.Factor(nan));
  Eigen::SparseMatrix<double> inf = b.H_rr;
  inf.coeffRef(10, 9) = std::numeric_limits<double>::infinity();  // lower-triangle entry
  CHECK_FALSE(chol.Factor(inf));
}

TEST_CASE("exact Jacobian falls back to LDLT where H_rr is indefinite, and still solves H_rr J = -H_rg G") {
  // A uniformly compressed lattice (s = 0.2 s_u): the rotation term ~1/0.2 outweighs L ⊗ I and
  // H_rr is indefinite — the supernodal LLᵀ must refuse it and the LDLᵀ fall-back take over.
  const lattice::LatticeModel m = MakeLattice(Shape::kRope);
  const Scene sc = MakeGrippers(m);
  const Points s = 0.2 * m.RestNodes();
  lattice::Rotations R;
  lattice::ComputeRotations(m, s, &R);
  ArapHessian hess(m);
  REQUIRE(hess.Assemble(s, R));
  std::vector<int> g;
  for (const auto& v : sc.gripped) g.insert(g.end(), v.begin(), v.end());
  const Blocks b = Restrict(hess.H(), g, m.NumNodes());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig{Eigen::MatrixXd(b.H_rr)};
  REQUIRE(eig.eigenvalues().minCoeff() < 0.0);  // the premise: indefinite

  const NodePartition p = MakePartition(m, sc.gripped, {}, true);
  ExactJacobianOptions o;
  auto J = MakeExactJacobian(m, p, o);
  JacobianInput in;
  in.s = &s;
  in.R = &R;
  for (const Isometry3& X : sc.X_WG) {
    Isometry3 Xs = X;
    Xs.translation() *= 0.2;
    in.X_WG.push_back(Xs);
  }
  const JacobianResult res = J->Compute(in);
  ExactSolveStats st;
  REQUIRE(GetExactSolveStats(*J, &st));
  CHECK(std::string(st.factorization) == "simplicial_ldlt");
  REQUIRE(res.J_sg.rows() == b.H_rr.rows());
  // Same r order here (servoed = every non-gripped node, in index order; no free nodes), so
  // J_sg must satisfy H_rr J_sg = −H_rg.
  const Eigen::MatrixXd resid = Eigen::MatrixXd(b.H_rr) * res.J_sg + b.H_rg;
  CHECK(resid.norm() / b.H_rg.norm() < 1e-8);
  // The library LLᵀ backends refuse it too and fall back the same way.
  for (ExactFactorization f :
       {ExactFactorization::kSimplicialLlt, ExactFactorization::kCholmodSupernodal, ExactFactorization::kDenseLlt}) {
    CAPTURE(ToString(f));
    ExactJacobianOptions of;
    of.factorization = f;
    auto Jf = MakeExactJacobian(m, p, of);
    const JacobianResult rf = Jf->Compute(in);
    ExactSolveStats sf;
    REQUIRE(GetExactSolveStats(*Jf, &sf));
    CHECK(std::string(sf.factorization) == "simplicial_ldlt");
    CHECK(Rel(rf.J_sg, res.J_sg) < 1e-10);
  }

  // Positive control on the same rope at its bent equilibrium: the supernodal path is used.
  const Equilibrium eq = MakeEquilibrium(m, sc, Deform::kBent);
  JacobianInput in2;
  in2.s = &eq.s;
  in2.R = &eq.R;
  in2.X_WG = eq.X_WG;
  auto J2 = MakeExactJacobian(m, p, o);
  REQUIRE(J2->Compute(in2).status == JacobianStatus::kOk);
  REQUIRE(GetExactSolveStats(*J2, &st));
  CHECK(std::string(st.factorization) == (SupernodalCholesky::Available() ? "supernodal_llt" : "simplicial_ldlt"));
}

TEST_CASE("exact Jacobian: every factorisation backend agrees with the supernodal one; option parsing") {
  for (Shape shape : {Shape::kRope, Shape::kSheet, Shape::kVolume}) {
    CAPTURE(Name(shape));
    const lattice::LatticeModel m = MakeLattice(shape);
    const Scene sc = MakeGrippers(m);
    const Equilibrium eq = MakeEquilibrium(m, sc, Deform::kTwisted);
    const NodePartition p = MakePartition(m, sc.gripped, {}, true);
    JacobianInput in;
    in.s = &eq.s;
    in.R = &eq.R;
    in.X_WG = eq.X_WG;
    ExactJacobianOptions sn;
    const JacobianResult a = MakeExactJacobian(m, p, sn)->Compute(in);
    REQUIRE(a.status == JacobianStatus::kOk);
    // Each backend runs its own factorisation at this (positive definite) equilibrium, not the
    // LDLᵀ fall-back: the stats name it.
    const std::pair<ExactFactorization, const char*> backends[] = {
        {ExactFactorization::kSimplicial, "simplicial_ldlt"},
        {ExactFactorization::kSimplicialLlt, "simplicial_llt"},
        {ExactFactorization::kCholmodSupernodal, "cholmod_supernodal_llt"},
        {ExactFactorization::kDenseLlt, "dense_llt"}};
    for (const auto& [f, ran] : backends) {
      CAPTURE(ToString(f));
      ExactJacobianOptions o;
      o.factorization = f;
      auto Jb = MakeExactJacobian(m, p, o);
      const JacobianResult b = Jb->Compute(in);
      REQUIRE(b.status == JacobianStatus::kOk);
      ExactSolveStats st;
      REQUIRE(GetExactSolveStats(*Jb, &st));
      CHECK(std::string(st.factorization) == ran);
      CHECK(Rel(a.J_sg, b.J_sg) < 1e-10);
      CHECK(Rel(a.J_sp, b.J_sp) < 1e-10);
      CHECK(ExactFactorizationFromString(ToString(f)) == f);
    }
  }
  CHECK(ExactFactorizationFromString("supernodal") == ExactFactorization::kSupernodal);
  CHECK(ExactFactorizationFromString("simplicial") == ExactFactorization::kSimplicial);
  CHECK_THROWS_WITH(ExactFactorizationFromString("cholmod"), Catch::Contains("jacobian.exact.factorization = cholmod"));
  ExactJacobianOptions bad;
  bad.factorization = static_cast<ExactFactorization>(7);
  CHECK_THROWS_WITH(bad.Validate(), Catch::Contains("jacobian.exact.factorization"));
}

namespace {

// Random SPD matrix with a banded node pattern (bandwidth `band` nodes): sizes that are not
// multiples of the kernels' 4- and 8-wide tiles.
Eigen::SparseMatrix<double> BandedSpd(int nodes, int band, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 3 * nodes;
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j)
      if (i / 3 - j / 3 <= band) D(i, j) = D(j, i) = u(rng);
  D.diagonal().array() += 3.0 * (2 * band + 1);  // diagonally dominant: SPD
  return D.sparseView();
}

}  // namespace

TEST_CASE("supernodal Cholesky: solves like dense LLT (odd sizes, 1-48 RHS)") {
  if (!SupernodalCholesky::Available()) {
    WARN("no AVX2+FMA on this CPU: the supernodal factorisation runs only with them");
    SupernodalCholesky chol;
    chol.Analyze(BandedSpd(4, 1, 1));
    CHECK_FALSE(chol.Factor(BandedSpd(4, 1, 1)));
    return;
  }
  std::vector<std::pair<std::string, Eigen::SparseMatrix<double>>> mats;
  for (Shape shape : {Shape::kRope, Shape::kSheet, Shape::kVolume}) mats.emplace_back(Name(shape), EquilibriumBlocks(shape).H_rr);
  mats.emplace_back("banded 17x2", BandedSpd(17, 2, 1));
  mats.emplace_back("banded 11x10", BandedSpd(11, 10, 2));  // one dense 33-column panel at large relax
  for (const auto& [name, A] : mats) {
    const Eigen::MatrixXd dense(A);
    const Eigen::LLT<Eigen::MatrixXd> llt(dense);
    REQUIRE(llt.info() == Eigen::Success);
    for (int relax : {0, 8, 1 << 20})
      for (int nrhs : {1, 6, 13, 48}) {
        CAPTURE(name, relax, nrhs);
        const Eigen::MatrixXd B = Eigen::MatrixXd::Random(A.rows(), nrhs);
        const Eigen::MatrixXd X_ref = llt.solve(B);
        SupernodalCholesky chol;
        chol.Analyze(A, relax);
        REQUIRE(chol.Factor(A));
        const RowMajor X = chol.Solve(RowMajor(B));
        CHECK(Rel(X, X_ref) < 1e-10);
        CHECK((dense * Eigen::MatrixXd(X) - B).norm() / B.norm() < 1e-10);
      }
  }
}

TEST_CASE("supernodal Cholesky: refuses an indefinite matrix (negative control)") {
  Eigen::SparseMatrix<double> A = BandedSpd(13, 3, 3);
  if (!SupernodalCholesky::Available()) return;  // no AVX2+FMA: Factor is always false (checked below)
  {
    SupernodalCholesky chol;
    chol.Analyze(A);
    REQUIRE(chol.Factor(A));
    Eigen::SparseMatrix<double> bad = A;
    bad.coeffRef(20, 20) = -bad.coeff(20, 20);  // a negative pivot in the middle of the matrix
    CHECK_FALSE(chol.Factor(bad));
    bad = A;
    bad.coeffRef(37, 37) = 1e-300;  // positive but tiny: its Schur complement is negative
    CHECK_FALSE(chol.Factor(bad));
  }
}
