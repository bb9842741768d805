#pragma once
/// Synthetic rest point clouds p^u for the three object types, shared by the lattice and
/// tracking tests. Each object is given in its own rest frame O, centred at the origin, with
/// its longest dimension along x and its thinnest along z; surface points only (a camera sees
/// surfaces), with outward normals for the tests that need them.
#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "softbench/common/geometry.h"
#include "softbench/lattice/lattice.h"

namespace sb::testing {

struct ObjectFixture {
  std::string name;
  Points p_u;   ///< 3×n surface points [m], frame O
  Points n_u;   ///< 3×n outward unit normals (sheet: +z)
  std::array<int, 3> nodes;  ///< the paper's default lattice size for this object type
  bool two_sided = false;    ///< thin sheet: visible from both sides
};

/// Rope: a semi-cylinder 0.7 m long, 1 cm in diameter (the paper uses a semi-cylinder so
/// that the roll about the rope axis is observable): the curved half on y >= 0 and the flat
/// face in the plane y = 0 (normal −y), so an oblique camera from −y, +z sees both.
inline ObjectFixture Rope(double length = 0.7, double radius = 0.005, double step = 0.005, int around = 6, int flat = 4) {
  ObjectFixture f{"rope", {}, {}, {15, 3, 3}};
  std::vector<Vec3> P, N;
  const int nl = static_cast<int>(std::round(length / step)) + 1;
  for (int i = 0; i < nl; ++i) {
    const double x = -length / 2 + i * length / (nl - 1);
    for (int k = 0; k <= around; ++k) {  // curved half, angle −π/2..π/2
      const double a = -M_PI / 2 + M_PI * k / around;
      P.emplace_back(x, radius * std::cos(a), radius * std::sin(a));
      N.emplace_back(0, std::cos(a), std::sin(a));
    }
    for (int k = 1; k < flat; ++k) {  // flat face y = 0
      P.emplace_back(x, 0.0, -radius + 2 * radius * k / flat);
      N.emplace_back(0, -1, 0);
    }
  }
  f.p_u.resize(3, P.size());
  f.n_u.resize(3, N.size());
  for (size_t j = 0; j < P.size(); ++j) f.p_u.col(j) = P[j], f.n_u.col(j) = N[j];
  return f;
}

/// Sheet: an A4 sheet (0.297 × 0.210 m), one layer of ~1000 points.
inline ObjectFixture Sheet(int mx = 38, int my = 27) {
  ObjectFixture f{"sheet", {}, {}, {8, 8, 3}, true};
  f.p_u.resize(3, mx * my);
  f.n_u.resize(3, mx * my);
  for (int j = 0; j < my; ++j)
    for (int i = 0; i < mx; ++i) {
      f.p_u.col(i + mx * j) = Vec3(-0.1485 + 0.297 * i / (mx - 1), -0.105 + 0.210 * j / (my - 1), 0.0);
      f.n_u.col(i + mx * j) = Vec3::UnitZ();
    }
  return f;
}

/// Volume: the surface of a 0.20 × 0.10 × 0.06 m box, sampled at ~1 cm.
inline ObjectFixture Volume(const Vec3& size = Vec3(0.20, 0.10, 0.06), double step = 0.01) {
  ObjectFixture f{"volume", {}, {}, {8, 4, 4}};
  std::vector<Vec3> P, N;
  const Eigen::Vector3i m = (size / step).array().round().cast<int>().max(1);
  for (int axis = 0; axis < 3; ++axis)
    for (int side = -1; side <= 1; side += 2) {
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      // Faces own their interior and the edges with lower axis index, so nothing is duplicated.
      for (int u = 0; u <= m(a1); ++u)
        for (int v = 0; v <= m(a2); ++v) {
          const bool edge1 = (u == 0 || u == m(a1)), edge2 = (v == 0 || v == m(a2));
          if ((edge1 && a1 < axis) || (edge2 && a2 < axis)) continue;
          Vec3 p;
          p(axis) = side * size(axis) / 2;
          p(a1) = -size(a1) / 2 + size(a1) * u / m(a1);
          p(a2) = -size(a2) / 2 + size(a2) * v / m(a2);
          Vec3 nrm = Vec3::Zero();
          nrm(axis) = side;
          P.push_back(p);
          N.push_back(nrm);
        }
    }
  f.p_u.resize(3, P.size());
  f.n_u.resize(3, N.size());
  for (size_t j = 0; j < P.size(); ++j) f.p_u.col(j) = P[j], f.n_u.col(j) = N[j];
  return f;
}

inline std::vector<ObjectFixture> AllObjects() { return {Rope(), Sheet(), Volume()}; }

/// A fixed, generic rigid placement (so that nothing is accidentally axis aligned).
inline Isometry3 SomePose(double angle = 0.7, const Vec3& t = Vec3(0.05, -0.1, 0.6)) {
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::AngleAxisd(angle, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  X.translation() = t;
  return X;
}

inline lattice::LatticeOptions DefaultOptions(const ObjectFixture& f) {
  lattice::LatticeOptions o;
  o.nodes = f.nodes;
  return o;
}

}  // namespace sb::testing
