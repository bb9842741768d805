// Jacobian variants against finite differences through the nonlinear ARAP solve, the
// literal paper equations, translation invariance, grasp matrix, partition validation.
#include <catch2/catch.hpp>
#include <cstdio>

#include "servo_fixtures.h"
#include "softbench/servo/grasp.h"
#include "softbench/servo/jacobian.h"
#include "softbench/servo/jacobian_paper.h"

using namespace sb;
using namespace sb::lattice;
using namespace sb::servo;
using namespace sb::servo::testing;

namespace {

JacobianInput Input(const Equilibrium& eq) {
  JacobianInput in;
  in.s = &eq.s;
  in.R = &eq.R;
  in.X_WG = eq.X_WG;
  return in;
}

// Rows of a 3n_s-row matrix for a subset of the servoed nodes.
Eigen::MatrixXd Rows(const Eigen::MatrixXd& J, const std::vector<int>& servoed, const std::vector<int>& subset) {
  Eigen::MatrixXd out(3 * subset.size(), J.cols());
  for (size_t a = 0; a < subset.size(); ++a) {
    const auto it = std::find(servoed.begin(), servoed.end(), subset[a]);
    REQUIRE(it != servoed.end());
    out.middleRows(3 * a, 3) = J.middleRows(3 * (it - servoed.begin()), 3);
  }
  return out;
}

}  // namespace

TEST_CASE("exact matches numeric (J_sp, per gripper DOF on SE(3)) on rope, sheet, volume; full and partial",
          "[jacobian][slow]") {
  for (Shape sh : {Shape::kRope, Shape::kSheet, Shape::kVolume}) {
    const LatticeModel m = MakeLattice(sh);
    const Scene sc = MakeGrippers(m);
    for (Deform d : {Deform::kBent, Deform::kTwisted}) {
      const Equilibrium eq = MakeEquilibrium(m, sc, d);
      REQUIRE(eq.solve.status == ArapStatus::kConverged);
      const NodePartition full = MakePartition(m, sc.gripped, {}, true);
      // T2.2-style partial servoing: sections 2 and 4 of 5 along the long axis (disjoint regions).
      const NodePartition part = MakePartition(m, sc.gripped, Without(NodesInSections(m, 0, 5, {2, 4}), sc.gripped));
      REQUIRE(!part.free.empty());
      NumericJacobianOptions no;
      no.per_node = false;
      const JacobianResult num = MakeNumericJacobian(m, full, no)->Compute(Input(eq));
      REQUIRE(num.status == JacobianStatus::kOk);
      const JacobianResult ex = MakeJacobian("exact", m, full)->Compute(Input(eq));
      const JacobianResult exp = MakeJacobian("exact", m, part)->Compute(Input(eq));
      REQUIRE(ex.status == JacobianStatus::kOk);
      REQUIRE(exp.status == JacobianStatus::kOk);
      const Eigen::MatrixXd num_part = Rows(num.J_sp, full.servoed, part.servoed);
      const double e_full = RelErr(ex.J_sp, num.J_sp);
      const double e_part = RelErr(exp.J_sp, num_part);
      // Negative controls: rotations frozen, and the exact matrix perturbed by 1e-4 relative.
      const JacobianResult lap = MakeJacobian("laplacian", m, full)->Compute(Input(eq));
      Eigen::MatrixXd perturbed = ex.J_sp;
      perturbed += 1e-4 * ex.J_sp.norm() / std::sqrt(double(perturbed.size())) *
                   Eigen::MatrixXd::Random(perturbed.rows(), perturbed.cols());
      const double e_lap = RelErr(lap.J_sp, num.J_sp);
      const double e_pert = RelErr(perturbed, num.J_sp);
      const double e_paper = RelErr(MakeJacobian("paper", m, full)->Compute(Input(eq)).J_sp, num.J_sp);
      const double e_dr = RelErr(MakeJacobian("diminishing-rigidity", m, full)->Compute(Input(eq)).J_sp, num.J_sp);
      std::printf("[jacobian] %-6s %-7s rel. error of J_sp vs numeric: exact %.2e (partial %.2e), laplacian %.3f, "
                  "paper %.3f, diminishing-rigidity %.3f; numeric %.0f ms, exact %.2f ms\n",
                  Name(sh), Name(d), e_full, e_part, e_lap, e_paper, e_dr, num.cost_ms, ex.cost_ms);
      INFO(Name(sh) << " " << Name(d) << " exact " << e_full << " partial " << e_part << " laplacian " << e_lap);
      CHECK(e_full < 1e-5);
      CHECK(e_part < 1e-5);
      CHECK_FALSE(e_lap < 1e-5);
      CHECK_FALSE(e_pert < 1e-5);
      CHECK(ex.sigma_min == Approx(num.sigma_min).epsilon(1e-4));
    }
  }
}

TEST_CASE("exact J_sg matches numeric per gripped-node DOF; numeric partial = rows of numeric full", "[jacobian][slow]") {
  const LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const Equilibrium eq = MakeEquilibrium(m, sc, Deform::kBent);
  const NodePartition full = MakePartition(m, sc.gripped, {}, true);
  const NodePartition part = MakePartition(m, sc.gripped, Without(NodesInSections(m, 0, 5, {3}), sc.gripped));
  const JacobianResult num = MakeJacobian("numeric", m, full)->Compute(Input(eq));
  const JacobianResult ex = MakeJacobian("exact", m, full)->Compute(Input(eq));
  REQUIRE(num.J_sg.rows() == ex.J_sg.rows());
  CHECK(RelErr(ex.J_sg, num.J_sg) < 1e-5);
  CHECK(RelErr(ex.J_sp, ex.J_sg * GraspMatrix(full, eq.s, {eq.X_WG[0].translation(), eq.X_WG[1].translation()})) < 1e-14);
  NumericJacobianOptions no;
  no.per_node = false;
  const JacobianResult np = MakeNumericJacobian(m, part, no)->Compute(Input(eq));
  const JacobianResult nf = MakeNumericJacobian(m, full, no)->Compute(Input(eq));
  CHECK(RelErr(np.J_sp, Rows(nf.J_sp, full.servoed, part.servoed)) < 1e-12);
  // J_sp-only fast path gives the same J_sp.
  ExactJacobianOptions eo;
  eo.compute_jsg = false;
  const JacobianResult fast = MakeExactJacobian(m, full, eo)->Compute(Input(eq));
  CHECK(fast.J_sg.size() == 0);
  CHECK(RelErr(fast.J_sp, ex.J_sp) < 1e-12);
}

TEST_CASE("Translation invariance: a 1 m shift leaves J_sp unchanged exactly for the registered invariant variants",
          "[jacobian][slow]") {
  const LatticeModel m = MakeLattice(Shape::kSheet);
  const Scene sc = MakeGrippers(m);
  const Equilibrium eq = MakeEquilibrium(m, sc, Deform::kBent);
  Equilibrium shifted = eq;
  const Vec3 shift(1.0, 0.0, 0.0);
  shifted.s.colwise() += shift;
  for (auto& X : shifted.X_WG) X.translation() += shift;
  const NodePartition p = MakePartition(m, sc.gripped, {}, true);
  NumericJacobianOptions no;
  no.per_node = false;
  int invariant = 0, not_invariant = 0;
  for (const auto& v : kJacobianVariants) {
    if (v.Has(kRunnerProvided)) continue;
    const std::string name = v.name;
    JacobianOptions o;
    o.numeric = no;
    auto J = MakeJacobian(name, m, p, o);
    const Eigen::MatrixXd a = J->Compute(Input(eq)).J_sp;
    const Eigen::MatrixXd b = J->Compute(Input(shifted)).J_sp;
    const double rel = RelErr(b, a);
    std::printf("[translation] %-21s rel. change of J_sp under a 1 m shift: %.2e\n", name.c_str(), rel);
    INFO(name << " " << rel);
    // numeric: the solver's tolerance; the closed forms: rounding.
    if (v.Has(kTranslationInvariant)) CHECK(rel < (v.Has(kNumericSolve) ? 1e-6 : 1e-9));
    else CHECK(rel > 1e-3);  // e.g. the paper's literal form depends on the origin
    (v.Has(kTranslationInvariant) ? invariant : not_invariant)++;
  }
  CHECK(invariant >= 3);
  CHECK(not_invariant >= 1);  // "paper": the check can fail
}

namespace {

// Independent dense implementation of eq. (12)–(21): Q's row for node i is the gradient of the
// scalar Σ_j (w_ij/2) [ sum(h_i × u_i) + sum(h_j × u_j) ], h_k = M_k w_k(s), written with cross
// products (not the printed q formula), and copied to the three rows.
Eigen::MatrixXd DenseLiteralH(const LatticeModel& m, const Points& s, const Rotations& R) {
  const int nl = m.NumNodes();
  const auto& off = m.NeighbourOffsets();
  const auto& idx = m.NeighbourIndices();
  const auto& w = m.NeighbourWeights();
  std::vector<Eigen::MatrixXd> M(nl);
  std::vector<std::vector<int>> K(nl);
  for (int i = 0; i < nl; ++i) {
    K[i] = {i};
    for (int e = off[i]; e < off[i + 1]; ++e) K[i].push_back(idx[e]);
    Eigen::MatrixXd A(3 * K[i].size(), 3);
    for (size_t k = 0; k < K[i].size(); ++k) A.middleRows(3 * k, 3) = -Skew(s.col(K[i][k]));  // eq. 13
    M[i] = A.completeOrthogonalDecomposition().pseudoInverse();  // = (AᵀA)⁻¹Aᵀ for full column rank
  }
  auto h_of = [&](int k, const Eigen::VectorXd& x) {  // h_k = M_k w_k(x), x = flattened s'
    Eigen::VectorXd wk(3 * K[k].size());
    for (size_t a = 0; a < K[k].size(); ++a) wk.segment<3>(3 * a) = x.segment<3>(3 * K[k][a]);
    return Vec3(M[k] * wk);
  };
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(3 * nl, 3 * nl);
  for (int col = 0; col < 3 * nl; ++col) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(3 * nl);
    x(col) = 1.0;
    for (int i = 0; i < nl; ++i) {
      double f = 0.0;
      for (int e = off[i]; e < off[i + 1]; ++e) {
        const int j = idx[e];
        const Vec3 eu = m.RestNodes().col(i) - m.RestNodes().col(j);
        f += 0.5 * w[e] * (h_of(i, x).cross(R[i] * eu).sum() + h_of(j, x).cross(R[j] * eu).sum());
      }
      for (int r = 0; r < 3; ++r) Q(3 * i + r, col) = f;
    }
  }
  Eigen::MatrixXd Lp = Eigen::MatrixXd::Zero(3 * nl, 3 * nl);
  const Eigen::MatrixXd L = Eigen::MatrixXd(m.Laplacian());
  for (int a = 0; a < nl; ++a)
    for (int b = 0; b < nl; ++b) Lp.block<3, 3>(3 * a, 3 * b) = L(a, b) * Mat3::Identity();
  return Lp - Q;
}

Eigen::MatrixXd Sub(const Eigen::MatrixXd& H, const std::vector<int>& rows, const std::vector<int>& cols) {
  Eigen::MatrixXd out(3 * rows.size(), 3 * cols.size());
  for (size_t a = 0; a < rows.size(); ++a)
    for (size_t b = 0; b < cols.size(); ++b) out.block<3, 3>(3 * a, 3 * b) = H.block<3, 3>(3 * rows[a], 3 * cols[b]);
  return out;
}

}  // namespace

TEST_CASE("paper reproduces eq. (16)-(24) on small hand-checkable lattices", "[jacobian]") {
  for (std::array<int, 3> n : {std::array<int, 3>{2, 2, 2}, std::array<int, 3>{3, 2, 2}}) {
    const LatticeModel m = MakeLattice(Shape::kVolume, Vec3(0.3, -0.1, 0.6), n);
    const Scene sc = MakeGrippers(m, 2, n[0] == 2 ? 2 : 4);
    const Equilibrium eq = MakeEquilibrium(m, sc, Deform::kTwisted, 0.4);
    Eigen::SparseMatrix<double> H;
    REQUIRE(PaperHessian(m, eq.s, eq.R, &H));
    const Eigen::MatrixXd Hd = DenseLiteralH(m, eq.s, eq.R);
    CHECK((Eigen::MatrixXd(H) - Hd).norm() < 1e-9 * Hd.norm());
    // Three identical rows per node (eq. 19) in Q = L' − H.
    const Eigen::MatrixXd L = Eigen::MatrixXd(m.Laplacian());
    Eigen::MatrixXd Q = -Eigen::MatrixXd(H);
    for (int a = 0; a < m.NumNodes(); ++a)
      for (int b = 0; b < m.NumNodes(); ++b) Q.block<3, 3>(3 * a, 3 * b) += L(a, b) * Mat3::Identity();
    for (int a = 0; a < m.NumNodes(); ++a) {
      CHECK((Q.row(3 * a) - Q.row(3 * a + 1)).norm() < 1e-12 * Q.norm());
      CHECK((Q.row(3 * a) - Q.row(3 * a + 2)).norm() < 1e-12 * Q.norm());
    }
    // eq. (24) with dense inverses (independent of the provider's factorisations).
    std::vector<int> servoed;
    for (int i = 0; i < m.NumNodes(); ++i) servoed.push_back(i);
    servoed = Without(servoed, sc.gripped);
    servoed.resize(servoed.size() / 2);  // half servoed, half free: exercises the Schur complement
    const NodePartition p = MakePartition(m, sc.gripped, servoed);
    REQUIRE(!p.free.empty());
    const auto g = p.AllGripped();
    const Eigen::MatrixXd Hss = Sub(Hd, p.servoed, p.servoed), Hsf = Sub(Hd, p.servoed, p.free),
                          Hff = Sub(Hd, p.free, p.free), Hfs = Sub(Hd, p.free, p.servoed),
                          Hsg = Sub(Hd, p.servoed, g), Hfg = Sub(Hd, p.free, g);
    const Eigen::MatrixXd J24 =
        -(Hss - Hsf * Hff.inverse() * Hfs).inverse() * (Hsg - Hsf * Hff.inverse() * Hfg);
    const JacobianResult r = MakeJacobian("paper", m, p)->Compute(Input(eq));
    REQUIRE(r.status == JacobianStatus::kOk);
    INFO("lattice " << n[0] << "x" << n[1] << "x" << n[2] << " rel " << RelErr(r.J_sg, J24));
    CHECK(RelErr(r.J_sg, J24) < 1e-8);
    // Negative control: the exact Jacobian is a different matrix.
    CHECK(RelErr(MakeJacobian("exact", m, p)->Compute(Input(eq)).J_sg, J24) > 1e-3);
  }
}

TEST_CASE("Jacobians on degenerate or non-finite input: statuses and finite (zero) matrices", "[jacobian]") {
  const LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const NodePartition p = MakePartition(m, sc.gripped, {}, true);
  Equilibrium collapsed;
  collapsed.s = Points::Zero(3, m.NumNodes());
  collapsed.s.colwise() += Vec3(0.1, 0.2, 0.3);  // every node at one point
  collapsed.X_WG = sc.X_WG;
  ComputeRotations(m, collapsed.s, &collapsed.R);
  Equilibrium nan = collapsed;
  nan.s = m.RestNodes();
  nan.s(0, 3) = std::nan("");
  Equilibrium noisy = MakeEquilibrium(m, sc, Deform::kBent, 0.5);
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 0.002);
  for (int k = 0; k < noisy.s.size(); ++k) noisy.s.data()[k] += n(rng);  // a tracked, non-equilibrium shape
  ComputeRotations(m, noisy.s, &noisy.R);
  NumericJacobianOptions no;
  no.per_node = false;
  no.solve.max_iterations = 50;  // keep the collapsed case cheap
  JacobianOptions o;
  o.numeric = no;
  for (const std::string name : {"paper", "exact", "laplacian", "diminishing-rigidity", "numeric"}) {
    INFO(name);
    auto J = MakeJacobian(name, m, p, o);
    const JacobianResult rn = J->Compute(Input(nan));
    CHECK(rn.status == JacobianStatus::kNonFinite);
    CHECK(rn.J_sp.allFinite());
    CHECK(rn.J_sp.rows() == 3 * static_cast<int>(p.servoed.size()));
    const JacobianResult rc = J->Compute(Input(collapsed));
    CHECK(rc.J_sp.allFinite());
    CHECK(rc.J_sg.allFinite());
    if (name == "paper" || name == "exact") CHECK(rc.status == JacobianStatus::kSingular);
    if (name != "numeric") {
      const JacobianResult rq = J->Compute(Input(noisy));
      CHECK(rq.status == JacobianStatus::kOk);
      CHECK(rq.J_sp.allFinite());
    }
  }
}

namespace {

// J_sp of the scene moved rigidly by X (s -> X s, gripper poses X·X_WG), mapped back into the
// original frame: rows by Rᵀ per node, columns by R per twist half (v and ω both rotate).
Eigen::MatrixXd InOriginalFrame(const Eigen::MatrixXd& J, const Mat3& R) {
  Eigen::MatrixXd out = J;
  for (int a = 0; a < J.rows() / 3; ++a)
    for (int b = 0; b < J.cols() / 3; ++b) out.block<3, 3>(3 * a, 3 * b) = R.transpose() * J.block<3, 3>(3 * a, 3 * b) * R;
  return out;
}

Equilibrium Moved(const Equilibrium& eq, const Isometry3& X) {
  Equilibrium o = eq;
  o.s = (X.linear() * eq.s).colwise() + X.translation();
  for (auto& Ri : o.R) Ri = X.linear() * Ri;
  for (auto& G : o.X_WG) G = X * G;
  return o;
}

}  // namespace

TEST_CASE("paper-centred: closer to the derivative than the literal paper on rope, sheet and volume",
          "[jacobian][slow]") {
  for (Shape sh : {Shape::kRope, Shape::kSheet, Shape::kVolume}) {
    const LatticeModel m = MakeLattice(sh, Vec3(0.0, 0.0, 0.25));  // an object on a table 0.25 m above W's origin
    const Scene sc = MakeGrippers(m);
    const Equilibrium eq = MakeEquilibrium(m, sc, Deform::kBent);
    REQUIRE(eq.solve.status == ArapStatus::kConverged);
    const NodePartition p = MakePartition(m, sc.gripped, {}, true);
    NumericJacobianOptions no;
    no.per_node = false;
    const JacobianResult num = MakeNumericJacobian(m, p, no)->Compute(Input(eq));
    REQUIRE(num.status == JacobianStatus::kOk);
    const JacobianResult lit = MakeJacobian("paper", m, p)->Compute(Input(eq));
    const JacobianResult cen = MakeJacobian("paper-centred", m, p)->Compute(Input(eq));
    REQUIRE(cen.status == JacobianStatus::kOk);
    const double e_lit = RelErr(lit.J_sp, num.J_sp), e_cen = RelErr(cen.J_sp, num.J_sp);
    std::printf("[paper-centred] %-6s rel. error of J_sp vs numeric: paper %.3f, paper-centred %.3f\n", Name(sh), e_lit,
                e_cen);
    INFO(Name(sh) << " paper " << e_lit << " paper-centred " << e_cen);
    CHECK(e_cen < 0.5 * e_lit);
    // It is still an approximation (the Sorkine rotation fit is not the polar derivative):
    // not equal to the derivative, so the check above is not comparing two copies of exact.
    CHECK(e_cen > 1e-4);
  }
}

TEST_CASE("paper-centred is frame-free: a 0.5 m translation and a rotation of the scene leave it unchanged",
          "[jacobian]") {
  const LatticeModel m = MakeLattice(Shape::kSheet);
  const Scene sc = MakeGrippers(m);
  const Equilibrium eq = MakeEquilibrium(m, sc, Deform::kBent);
  const NodePartition p = MakePartition(m, sc.gripped, {}, true);
  Isometry3 base = Isometry3::Identity();
  base.translation() = Vec3(0.5, 0.0, 0.0);  // e.g. coordinates in a robot base 0.5 m away
  Isometry3 turn = base;
  turn.linear() = Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  for (const std::string name : {"paper", "paper-centred"}) {
    auto J = MakeJacobian(name, m, p);
    const Eigen::MatrixXd a = J->Compute(Input(eq)).J_sp;
    const double shift = RelErr(J->Compute(Input(Moved(eq, base))).J_sp, a);
    const double rot = RelErr(InOriginalFrame(J->Compute(Input(Moved(eq, turn))).J_sp, turn.linear()), a);
    std::printf("[frame] %-13s rel. change of J_sp: 0.5 m shift %.2e, shift + rotation %.2e\n", name.c_str(), shift, rot);
    INFO(name << " shift " << shift << " rotation " << rot);
    if (name == "paper-centred") {
      CHECK(shift < 1e-9);
      CHECK(rot < 1e-9);
    } else {  // negative control: the literal reading depends on the frame
      CHECK(shift > 0.1);
      CHECK(rot > 0.1);
    }
  }
}

TEST_CASE("PaperHessian readings: full rows sum to the printed row; relative readings see no translation",
          "[jacobian]") {
  const LatticeModel m = MakeLattice(Shape::kVolume, Vec3(0.3, -0.1, 0.6), {3, 2, 2});
  const Scene sc = MakeGrippers(m, 2, 4);
  const Equilibrium eq = MakeEquilibrium(m, sc, Deform::kTwisted, 0.4);
  const int nl = m.NumNodes();
  Eigen::MatrixXd Lp = Eigen::MatrixXd::Zero(3 * nl, 3 * nl);
  const Eigen::MatrixXd L = Eigen::MatrixXd(m.Laplacian());
  for (int a = 0; a < nl; ++a)
    for (int b = 0; b < nl; ++b) Lp.block<3, 3>(3 * a, 3 * b) = L(a, b) * Mat3::Identity();
  auto Q = [&](PaperCoordinates c, PaperRows r) {
    Eigen::SparseMatrix<double> H;
    REQUIRE(PaperHessian(m, eq.s, eq.R, &H, {c, r}));
    return Eigen::MatrixXd(Lp - Eigen::MatrixXd(H));
  };
  for (PaperCoordinates c : {PaperCoordinates::kAbsolute, PaperCoordinates::kNodeRelative, PaperCoordinates::kCentroidRelative}) {
    INFO(ToString(c));
    const Eigen::MatrixXd Qs = Q(c, PaperRows::kSummed), Qf = Q(c, PaperRows::kFull);
    for (int a = 0; a < nl; ++a) {
      const Eigen::RowVectorXd sum = Qf.row(3 * a) + Qf.row(3 * a + 1) + Qf.row(3 * a + 2);
      CHECK((sum - Qs.row(3 * a)).norm() < 1e-12 * Qs.norm());
    }
    CHECK((Qf.row(0) - Qf.row(1)).norm() > 1e-6 * Qf.norm());  // full rows differ (negative control)
    // A rigid translation t of every node: the fitted rotation must not move (Q (1 ⊗ t) = 0).
    Eigen::VectorXd t(3 * nl);
    for (int a = 0; a < nl; ++a) t.segment<3>(3 * a) = Vec3(0.3, -0.2, 0.5);
    const double leak = (Qf * t).norm() / (Qf.norm() * t.norm());
    if (c == PaperCoordinates::kAbsolute) CHECK(leak > 1e-3);
    else CHECK(leak < 1e-12);
  }
}
