// The flip-flop kernels of LatticeFitter (rotation fit, right-hand side, solve) against plain
// dense references written from the formulas in lattice_fit.h: the optimised paths (warm
// SO(3) Newton refine, rotated rest edges scattered while R_i is hot, fused 3-column LDLᵀ
// solve) must give the same numbers up to round-off.
#include <catch2/catch.hpp>
#include <Eigen/Dense>
#include <random>

#include "object_fixtures.h"
#include "softbench/tracking/lattice_fit.h"
#include "tracking_script.h"

using namespace sb;
using namespace sb::tracking;

namespace {

// Polar rotation of F (maximiser of tr(Rᵀ F) over SO(3)) by SVD, the reflection fixed.
Mat3 ReferencePolar(const Mat3& F) {
  Eigen::JacobiSVD<Mat3> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 U = svd.matrixU();
  if ((U * svd.matrixV().transpose()).determinant() < 0.0) U.col(2) = -U.col(2);
  return U * svd.matrixV().transpose();
}

// F_i = Σ_j w_ij e_ij e^uᵀ_ij at s.
Mat3 Covariance(const lattice::LatticeModel& m, const Points& s, int i) {
  Mat3 F = Mat3::Zero();
  for (int e = m.NeighbourOffsets()[i]; e < m.NeighbourOffsets()[i + 1]; ++e) {
    const int j = m.NeighbourIndices()[e];
    F += m.NeighbourWeights()[e] * (s.col(i) - s.col(j)) * (m.RestNodes().col(i) - m.RestNodes().col(j)).transpose();
  }
  return F;
}

// Checks R against the SVD polar of every node's F at s: orthonormal, det +1, and tr(Rᵀ F)
// equal to the reference maximum (the rotation itself where it is unique, i.e. rank F ≥ 2).
struct RotationCheck {
  double max_orth = 0, max_trace_gap = 0, max_diff_unique = 0;
};
RotationCheck CheckRotations(const lattice::LatticeModel& m, const Points& s, const lattice::Rotations& R) {
  RotationCheck c;
  for (int i = 0; i < m.NumNodes(); ++i) {
    const Mat3 F = Covariance(m, s, i);
    const Mat3 Rr = ReferencePolar(F);
    c.max_orth = std::max(c.max_orth, (R[i].transpose() * R[i] - Mat3::Identity()).cwiseAbs().maxCoeff());
    c.max_orth = std::max(c.max_orth, std::abs(R[i].determinant() - 1.0));
    const double scale = std::max(F.norm(), 1e-300);
    c.max_trace_gap = std::max(c.max_trace_gap, std::abs((Rr.cwiseProduct(F)).sum() - (R[i].cwiseProduct(F)).sum()) / scale);
    Eigen::JacobiSVD<Mat3> svd(F);
    const Eigen::Vector3d sv = svd.singularValues();
    if (sv(1) > 1e-6 * sv(0)) c.max_diff_unique = std::max(c.max_diff_unique, (R[i] - Rr).cwiseAbs().maxCoeff());
  }
  return c;
}

// All nodes known: Fit then only fits the rotations at the given s (cold, or warm from R0).
lattice::Rotations FitRotationsAt(const lattice::LatticeModel& m, const Points& s, const lattice::Rotations& R0, bool fast) {
  LatticeFitOptions o;
  o.fast_rotations = fast;
  LatticeFitter fitter(m, o);
  std::vector<int> all(m.NumNodes());
  for (int i = 0; i < m.NumNodes(); ++i) all[i] = i;
  fitter.SetKnownNodes(all);
  Points s_out = s;
  lattice::Rotations R = R0;
  const LatticeFitResult r = fitter.Fit({}, Points(3, 0), s, &s_out, &R);
  REQUIRE(r.status == FitStatus::kConverged);
  return R;
}

// The fitted system, densely and literally: N flip-flop iterations from s0 (rotations by
// SVD), returning s. Known nodes eliminated as in lattice_fit.h.
Points ReferenceFlipFlop(const lattice::LatticeModel& m, TrackingSystem sys, const LatticeFitOptions& o,
                         const std::vector<int>& matched, const Points& targets, const std::vector<int>& known,
                         const Points& known_pos, Points s, int iterations) {
  const int nl = m.NumNodes();
  const auto& off = m.NeighbourOffsets();
  const auto& idx = m.NeighbourIndices();
  const auto& w = m.NeighbourWeights();
  std::vector<double> gamma(nl, o.gamma_other);
  for (int a : matched)
    for (int k = 0; k < 4; ++k) gamma[m.Bindings()[a].nodes(k)] = o.gamma_matched;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nl, nl);
  for (int i = 0; i < nl; ++i)
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const double we = sys == TrackingSystem::kSymmetric ? 0.5 * w[e] * (gamma[i] + gamma[idx[e]]) : gamma[i] * w[e];
      A(i, idx[e]) -= we;
      A(i, i) += we;
    }
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(nl, 3);
  for (size_t a = 0; a < matched.size(); ++a) {
    const auto& b = m.Bindings()[matched[a]];
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) A(b.nodes(r), b.nodes(c)) += o.data_weight * b.bary(r) * b.bary(c);
      d.row(b.nodes(r)) += o.data_weight * b.bary(r) * targets.col(a).transpose();
    }
  }
  std::vector<char> is_known(nl, 0);
  for (size_t k = 0; k < known.size(); ++k) s.col(known[k]) = known_pos.col(k), is_known[known[k]] = 1;
  std::vector<int> fr;
  for (int i = 0; i < nl; ++i)
    if (!is_known[i]) fr.push_back(i);
  const int nf = static_cast<int>(fr.size());
  Eigen::MatrixXd Aff(nf, nf);
  for (int a = 0; a < nf; ++a)
    for (int c = 0; c < nf; ++c) Aff(a, c) = A(fr[a], fr[c]);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Aff);
  for (int it = 0; it < iterations; ++it) {
    std::vector<Mat3> R(nl);
    for (int i = 0; i < nl; ++i) R[i] = ReferencePolar(Covariance(m, s, i));
    Eigen::MatrixXd rhs(nf, 3);
    for (int a = 0; a < nf; ++a) {
      const int i = fr[a];
      Vec3 b = Vec3::Zero();
      for (int e = off[i]; e < off[i + 1]; ++e) {
        const int j = idx[e];
        const Vec3 eu = m.RestNodes().col(i) - m.RestNodes().col(j);
        b += sys == TrackingSystem::kSymmetric ? Vec3(0.5 * w[e] * (gamma[i] * R[i] + gamma[j] * R[j]) * eu)
                                               : Vec3(gamma[i] * 0.5 * w[e] * (R[i] + R[j]) * eu);
      }
      rhs.row(a) = (b + d.row(i).transpose()).transpose();
      for (int k = 0; k < nl; ++k)
        if (is_known[k]) rhs.row(a) -= A(i, k) * s.col(k).transpose();
    }
    const Eigen::MatrixXd x = lu.solve(rhs);
    for (int a = 0; a < nf; ++a) s.col(fr[a]) = x.row(a).transpose();
  }
  return s;
}

}  // namespace

TEST_CASE("Lattice fit kernels: rotations equal the SVD polar, also for flat, rank-1 and mirrored shapes",
          "[tracking][fit][kernels]") {
  const sb::testing::ObjectFixture f = sb::testing::Volume();
  const lattice::LatticeModel m = lattice::LatticeModel::Build(f.p_u, sb::testing::DefaultOptions(f));
  const Points& su = m.RestNodes();
  const Vec3 c = su.rowwise().mean();
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  struct Shape {
    const char* name;
    Points s;
  };
  std::vector<Shape> shapes;
  {
    Points s = su;  // random bends of every node by ~30 % of the spacing
    for (int i = 0; i < s.cols(); ++i) s.col(i) += 0.008 * Vec3(n01(rng), n01(rng), n01(rng));
    shapes.push_back({"random", s});
  }
  shapes.push_back({"bend-twist", sb::testing::BendTwist{1.5, 1.0}.Apply(su)});
  {
    Points s = su;  // squashed flat along the thinnest axis: many F_i of rank 2
    s.row(2).setConstant(c(2));
    shapes.push_back({"flat", s});
  }
  {
    Points s = su;  // collapsed onto a line: F_i of rank 1, the rotation is not unique
    s.row(1).setConstant(c(1));
    s.row(2).setConstant(c(2));
    shapes.push_back({"rank-1", s});
  }
  {
    Points s = su;  // mirrored: det F_i < 0, the orthogonal factor is a reflection
    s.row(0) = 2 * c(0) - s.row(0).array();
    shapes.push_back({"mirrored", s});
  }
  {
    Points s = sb::testing::SomePose(2.9).linear() * su;  // a large rigid rotation: R_i all equal
    shapes.push_back({"rotated", s});
  }
  for (const Shape& sh : shapes)
    for (int mode = 0; mode < 3; ++mode) {  // SVD, cold Newton, warm refine
      DYNAMIC_SECTION(sh.name << (mode == 0 ? " svd" : mode == 1 ? " cold-newton" : " warm-refine")) {
        lattice::Rotations R0;
        if (mode == 2) {  // warm start: the reference, perturbed by ~0.1 rad
          R0.resize(m.NumNodes());
          for (int i = 0; i < m.NumNodes(); ++i)
            R0[i] = Eigen::AngleAxisd(0.1, Vec3(n01(rng), n01(rng), n01(rng)).normalized()).toRotationMatrix() *
                    ReferencePolar(Covariance(m, sh.s, i));
        }
        const lattice::Rotations R = FitRotationsAt(m, sh.s, R0, mode > 0);
        const RotationCheck chk = CheckRotations(m, sh.s, R);
        CHECK(chk.max_orth < 1e-12);
        CHECK(chk.max_trace_gap < 1e-12);
        CHECK(chk.max_diff_unique < 1e-9);
      }
    }
  SECTION("negative control: a rotation 1e-6 rad off, or the unfixed reflection, is caught") {
    const Points& s = shapes[0].s;
    lattice::Rotations R = FitRotationsAt(m, s, {}, true);
    R[5] = Eigen::AngleAxisd(1e-6, Vec3::UnitZ()).toRotationMatrix() * R[5];
    CHECK(CheckRotations(m, s, R).max_diff_unique > 1e-7);
    const Points& mir = shapes[4].s;
    lattice::Rotations Rm = FitRotationsAt(m, mir, {}, true);
    Eigen::JacobiSVD<Mat3> svd(Covariance(m, mir, 3), Eigen::ComputeFullU | Eigen::ComputeFullV);
    Rm[3] = svd.matrixU() * svd.matrixV().transpose();  // det −1
    CHECK(CheckRotations(m, mir, Rm).max_orth > 1.0);
  }
}

TEST_CASE("Lattice fit kernels: N flip-flop iterations equal a dense reference, both systems", "[tracking][fit][kernels]") {
  for (const auto& f : sb::testing::AllObjects())
    for (TrackingSystem sys : {TrackingSystem::kSymmetric, TrackingSystem::kPaper})
      for (bool with_known : {false, true}) {
        DYNAMIC_SECTION(f.name << " " << ToString(sys) << (with_known ? " known" : "")) {
          const lattice::LatticeModel m = lattice::LatticeModel::Build(f.p_u, sb::testing::DefaultOptions(f));
          std::vector<int> matched;
          // Every 2nd point of the first half only: Γ differs across the lattice (with every
          // tet matched Γ would be uniform and the two systems the same).
          for (int j = 0; j < m.NumPoints() / 2; j += 2) matched.push_back(j);
          Points targets(3, matched.size());
          const sb::testing::BendTwist phi{0.8, 0.4};
          for (size_t a = 0; a < matched.size(); ++a) targets.col(a) = phi.Apply(Vec3(f.p_u.col(matched[a])));
          std::vector<int> known;
          Points known_pos(3, 0);
          if (with_known) {
            known = {0, m.NumNodes() - 1, m.NumNodes() / 2};
            known_pos.resize(3, known.size());
            for (size_t k = 0; k < known.size(); ++k) known_pos.col(k) = phi.Apply(Vec3(m.RestNodes().col(known[k])));
          }
          LatticeFitOptions o;
          o.system = sys;
          o.max_iterations = 7;
          o.tolerance = 1e-300;  // run exactly 7 iterations
          LatticeFitter fitter(m, o);
          fitter.SetKnownNodes(known);
          Points s = m.RestNodes();
          lattice::Rotations R;
          const LatticeFitResult r = fitter.Fit(matched, targets, known_pos, &s, &R);
          REQUIRE(r.iterations == 7);
          const Points ref = ReferenceFlipFlop(m, sys, o, matched, targets, known, known_pos, m.RestNodes(), 7);
          const double moved = (ref - m.RestNodes()).cwiseAbs().maxCoeff();
          INFO("moved " << moved << " m");
          CHECK(moved > 1e-3);  // not vacuous: the fit really deforms the lattice
          CHECK((s - ref).cwiseAbs().maxCoeff() < 1e-10);
          // R out: the rotations at the returned s.
          const RotationCheck chk = CheckRotations(m, s, R);
          CHECK(chk.max_diff_unique < 1e-9);
          // Negative control: one iteration fewer, or the other system, is far from it.
          const Points ref6 = ReferenceFlipFlop(m, sys, o, matched, targets, known, known_pos, m.RestNodes(), 6);
          CHECK((s - ref6).cwiseAbs().maxCoeff() > 1e-8);
          const TrackingSystem other = sys == TrackingSystem::kSymmetric ? TrackingSystem::kPaper : TrackingSystem::kSymmetric;
          const Points refo = ReferenceFlipFlop(m, other, o, matched, targets, known, known_pos, m.RestNodes(), 7);
          CHECK((s - refo).cwiseAbs().maxCoeff() > 1e-6);
        }
      }
}
