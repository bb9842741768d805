#pragma once
/// Shared geometric value types. SI units everywhere ([m], [rad], [s]).
/// Frame notation (Drake monogram): X_AB is the pose of frame B in frame A,
/// p_AQ a point Q expressed in A, V_AB a twist of B measured in A.
///   W = world (z up, gravity -z), C = camera (OpenCV: x right, y down, z forward),
///   G = a gripper, O = an object's rest frame.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace sb {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Points = Eigen::Matrix3Xd;  ///< 3×N, one point per column [m].
using Isometry3 = Eigen::Isometry3d;

/// A rigid-body velocity in the world frame.
///  v: linear velocity of the body's origin, expressed in W [m/s];
///  w: angular velocity, expressed in W [rad/s].
/// A point p rigidly attached to the body moves with  ṗ = v + w × (p − o),  o the body origin.
/// Ordering as a 6-vector (paper eq. 26): [v; w].
struct Twist {
  Vec3 v = Vec3::Zero();
  Vec3 w = Vec3::Zero();

  Eigen::Matrix<double, 6, 1> AsVector() const {
    Eigen::Matrix<double, 6, 1> x;
    x << v, w;
    return x;
  }
  static Twist FromVector(const Eigen::Matrix<double, 6, 1>& x) { return {x.head<3>(), x.tail<3>()}; }
  bool IsFinite() const { return v.allFinite() && w.allFinite(); }
};

/// Applies a constant world-frame twist for dt seconds (exact on SE(3) for the
/// "origin velocity + world angular velocity" parametrisation):
///   o' = o + v·dt,   R' = exp([w]× dt) · R.
/// This is the same update as btTransformUtil::integrateTransform, so engine and
/// controller agree on what a commanded twist does.
Isometry3 IntegrateTwist(const Isometry3& X_WG, const Twist& V_WG, double dt);

/// Skew-symmetric matrix [a]× with [a]× b = a × b.
inline Mat3 Skew(const Vec3& a) {
  Mat3 S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

/// Triangle mesh: vertex positions (3×nv) and faces (3×nf, vertex indices, CCW = outward).
struct TriangleMesh {
  Points V;
  Eigen::Matrix3Xi F;
  int NumVertices() const { return static_cast<int>(V.cols()); }
  int NumFaces() const { return static_cast<int>(F.cols()); }
};

/// A point cloud in the world frame.
/// If organised (width*height == cols), column k is pixel (u = k % width, v = k / width)
/// and invalid pixels hold NaN in all three coordinates. Unorganised clouds hold only
/// valid (finite) points and have width = height = 0.
struct PointCloud {
  Points p_W;
  int width = 0;
  int height = 0;
  bool IsOrganised() const { return width > 0 && height > 0 && p_W.cols() == static_cast<Eigen::Index>(width) * height; }
  int Size() const { return static_cast<int>(p_W.cols()); }
};

/// Removes non-finite columns; returns an unorganised cloud.
PointCloud DropInvalid(const PointCloud& cloud);

/// Axis-aligned bounding box of the finite columns of P. Empty input -> min > max.
struct Aabb {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());
  bool IsEmpty() const { return (min.array() > max.array()).any(); }
  bool Contains(const Vec3& p) const { return (p.array() >= min.array()).all() && (p.array() <= max.array()).all(); }
};
Aabb BoundingBox(const Points& P);

}  // namespace sb
