#pragma once
// Lattices and ARAP equilibria shared by the servo tests and servo_bench.
#include <Eigen/Geometry>
#include <random>
#include <string>

#include "softbench/lattice/arap.h"
#include "softbench/lattice/lattice.h"
#include "softbench/servo/partition.h"

namespace sb::servo::testing {

enum class Shape { kRope, kSheet, kVolume };
inline const char* Name(Shape s) { return s == Shape::kRope ? "rope" : s == Shape::kSheet ? "sheet" : "volume"; }

/// Box of points with the paper's lattice sizes: rope 15×3×3 (0.5 m), sheet 8×8×3 (0.3×0.3 m),
/// volume 8×4×4 (0.2×0.1×0.1 m); axes fixed to the world axes.
inline lattice::LatticeModel MakeLattice(Shape shape, const Vec3& offset = Vec3::Zero(),
                                         std::array<int, 3> nodes_override = {0, 0, 0}) {
  Vec3 size;
  std::array<int, 3> nodes;
  switch (shape) {
    case Shape::kRope: size = {0.5, 0.02, 0.02}; nodes = {15, 3, 3}; break;
    case Shape::kSheet: size = {0.3, 0.3, 0.004}; nodes = {8, 8, 3}; break;
    default: size = {0.2, 0.1, 0.1}; nodes = {8, 4, 4}; break;
  }
  if (nodes_override[0] > 0) nodes = nodes_override;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Points p(3, 400);
  for (int k = 0; k < p.cols(); ++k) p.col(k) = offset + Vec3(u(rng) * size.x(), u(rng) * size.y(), u(rng) * size.z());
  // Corners so the box is exactly the requested size.
  for (int k = 0; k < 8; ++k)
    p.col(k) = offset + 0.5 * Vec3((k & 1 ? 1 : -1) * size.x(), (k & 2 ? 1 : -1) * size.y(), (k & 4 ? 1 : -1) * size.z());
  lattice::LatticeOptions o;
  o.nodes = nodes;
  o.axes = Mat3::Identity();
  return lattice::LatticeModel::Build(p, o);
}

/// Two grippers at the ends of axis 0 (or `m` grippers spread along axis 0 for m != 2),
/// each holding its k nearest nodes.
struct Scene {
  std::vector<Isometry3> X_WG;  // rest poses
  std::vector<std::vector<int>> gripped;
};
inline Scene MakeGrippers(const lattice::LatticeModel& model, int m = 2, int k = 8) {
  const Points& su = model.RestNodes();
  const Vec3 lo = su.rowwise().minCoeff(), hi = su.rowwise().maxCoeff();
  Scene sc;
  std::vector<Vec3> origins;
  for (int l = 0; l < m; ++l) {
    const double t = m == 1 ? 0.0 : static_cast<double>(l) / (m - 1);
    Vec3 o = 0.5 * (lo + hi);
    o.x() = lo.x() + t * (hi.x() - lo.x());
    origins.push_back(o);
    Isometry3 X = Isometry3::Identity();
    X.translation() = o;
    sc.X_WG.push_back(X);
  }
  sc.gripped = NearestNodes(su, origins, k);
  return sc;
}

enum class Deform { kBent, kTwisted };
inline const char* Name(Deform d) { return d == Deform::kBent ? "bent" : "twisted"; }

struct Equilibrium {
  Points s;
  lattice::Rotations R;
  std::vector<Isometry3> X_WG;
  lattice::ArapSolveResult solve;
};

/// Moves the last gripper (bend: rotate about world y by `angle` and pull it 15 % of the
/// length towards the first; twist: rotate about world x by `angle`), the others stay; then
/// solves ARAP with all gripped nodes fixed.
inline Equilibrium MakeEquilibrium(const lattice::LatticeModel& model, const Scene& sc, Deform d,
                                   double angle = 0.8) {
  Equilibrium eq;
  eq.X_WG = sc.X_WG;
  Isometry3& X = eq.X_WG.back();
  const double len = (sc.X_WG.back().translation() - sc.X_WG.front().translation()).norm();
  const Isometry3 X0 = X;
  if (d == Deform::kBent) {
    X.linear() = Eigen::AngleAxisd(angle, Vec3::UnitY()).toRotationMatrix() * X0.linear();
    X.translation() += Vec3(-0.15 * len, 0.0, 0.1 * len);
  } else {
    X.linear() = Eigen::AngleAxisd(angle, Vec3::UnitX()).toRotationMatrix() * X0.linear();
    X.translation() += Vec3(-0.05 * len, 0.02 * len, 0.0);
  }
  std::vector<int> fixed;
  Points pos(3, 0);
  for (size_t l = 0; l < sc.gripped.size(); ++l) {
    const Isometry3 T = eq.X_WG[l] * sc.X_WG[l].inverse();
    for (int n : sc.gripped[l]) {
      fixed.push_back(n);
      pos.conservativeResize(3, pos.cols() + 1);
      pos.col(pos.cols() - 1) = T * Vec3(model.RestNodes().col(n));
    }
  }
  lattice::ArapSolver solver(model, fixed);
  eq.s = model.RestNodes();
  lattice::ArapSolveOptions o;
  o.max_iterations = 50000;
  o.tolerance = 1e-13;
  eq.solve = solver.Solve(pos, &eq.s, &eq.R, o);
  return eq;
}

inline double RelErr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) { return (A - B).norm() / B.norm(); }

}  // namespace sb::servo::testing
