#include <catch2/catch.hpp>
#include <cmath>

#include "softbench/common/camera.h"
#include "softbench/common/geometry.h"

using namespace sb;

TEST_CASE("IntegrateTwist moves attached points with v + w x r to first order", "[common]") {
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  X.translation() = Vec3(0.1, -0.2, 0.5);
  const Twist V{Vec3(0.05, -0.02, 0.01), Vec3(0.2, -0.1, 0.4)};
  const Vec3 p_G(0.03, 0.07, -0.02);
  const Vec3 p0 = X * p_G;
  const double h = 1e-6;
  const Vec3 fd = (IntegrateTwist(X, V, h) * p_G - IntegrateTwist(X, V, -h) * p_G) / (2 * h);
  const Vec3 predicted = V.v + V.w.cross(p0 - X.translation());
  CHECK((fd - predicted).norm() < 1e-8);
  // Negative control: a wrong sign on the angular part must be detected.
  const Vec3 wrong = V.v - V.w.cross(p0 - X.translation());
  CHECK((fd - wrong).norm() > 1e-3);
}

TEST_CASE("LookAt gives a right-handed OpenCV camera whose y points against up", "[common]") {
  const Isometry3 X_WC = LookAt(Vec3(0, 0, 1), Vec3(0.1, 0, 0), Vec3::UnitY());
  const Mat3 R = X_WC.linear();
  CHECK(std::abs(R.determinant() - 1.0) < 1e-12);
  CHECK((R.col(2) - Vec3(0.1, 0, -1).normalized()).norm() < 1e-12);
  CHECK(R.col(1).dot(Vec3::UnitY()) < -0.9);
}

TEST_CASE("CameraIntrinsics::Validate names the field and value", "[common]") {
  CameraIntrinsics k;
  k.fx = -1;
  REQUIRE_THROWS_WITH(k.Validate(), Catch::Contains("camera.fx = -1"));
  k = CameraIntrinsics{};
  k.far = 0.05;
  REQUIRE_THROWS_WITH(k.Validate(), Catch::Contains("camera.far"));
  CHECK_NOTHROW(CameraIntrinsics::D435_848x480().Validate());
}
