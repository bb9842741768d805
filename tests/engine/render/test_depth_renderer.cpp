// Noise-off accuracy of the depth renderer against analytic geometry.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <thread>

#include "softbench/render/back_projection.h"
#include "softbench/render/primitives.h"
#include "test_helpers.h"

using namespace sb;
using namespace sb::render;

namespace {

// Camera at the world origin looking down world +z (X_WC = identity): camera frame = world frame.
const Isometry3 kIdentity = Isometry3::Identity();

// Depth Z along the pixel-centre ray (u, v) to the plane n·p = h (camera frame).
double RayPlaneZ(const CameraIntrinsics& K, int u, int v, const Vec3& n, double h) {
  const Vec3 r((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
  return h / n.dot(r);
}

}  // namespace

TEST_CASE("context is llvmpipe without a display", "[render]") {
  const std::string info = test::SharedRenderer().GlInfo();
  INFO(info);
  CHECK(info.find("llvmpipe") != std::string::npos);
}

TEST_CASE("fronto-parallel plane: exact depth at every pixel", "[render]") {
  const CameraIntrinsics K = test::OffCentreK();
  const TriangleMesh plane = MakePlane(20, 20);
  for (double d : {0.3, 1.0, 2.7}) {
    MeshInstance inst{&plane, Isometry3(Eigen::Translation3d(0, 0, d)), 7};
    DepthImage img;
    const RenderResult r = test::SharedRenderer().Render(K, kIdentity, {&inst, 1}, &img, true);
    REQUIRE(r.status == RenderStatus::kOk);
    CHECK(r.num_valid == K.width * K.height);
    double max_err = 0;
    for (float z : img.z) max_err = std::max(max_err, std::abs(z - d));
    CHECK(max_err < 1e-6 * d);
    CHECK(img.id[0] == 7);
  }
}

TEST_CASE("tilted plane, off-centre principal point: depth error < 1e-4 m (half-pixel check)", "[render]") {
  // A 50° tilt about a skew axis: a missing +0.5 px offset shows as ~mm errors here.
  const CameraIntrinsics K = test::OffCentreK();
  const TriangleMesh plane = MakePlane(3, 3, 4, 4);
  Isometry3 X_WM = Isometry3::Identity();
  X_WM.linear() = (Eigen::AngleAxisd(50 * M_PI / 180, Vec3(1, 0, 0)) * Eigen::AngleAxisd(20 * M_PI / 180, Vec3(0, 1, 0))).toRotationMatrix();
  X_WM.translation() = Vec3(0.05, -0.03, 1.2);
  MeshInstance inst{&plane, X_WM, 1};
  DepthImage img;
  REQUIRE(test::SharedRenderer().Render(K, kIdentity, {&inst, 1}, &img).status == RenderStatus::kOk);
  const Vec3 n = X_WM.linear().col(2);
  const double h = n.dot(X_WM.translation());
  double max_err = 0;
  int valid = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const float z = img.At(u, v);
      if (z <= 0) continue;
      ++valid;
      max_err = std::max(max_err, std::abs(z - RayPlaneZ(K, u, v, n, h)));
    }
  INFO("max |Z - Z_ray| = " << max_err << " m over " << valid << " px");
  CHECK(valid > K.width * K.height / 2);
  CHECK(max_err < 1e-4);
  CHECK(max_err < 1e-5);  // measured ~5e-7: a much larger value means a projection bug

  // Negative control: the same render judged with a principal point off by half a pixel (what a
  // projection without the +0.5 offset renders) must fail the 1e-4 m bound by far.
  CameraIntrinsics K_shift = K;
  K_shift.cx += 0.5;
  K_shift.cy += 0.5;
  double max_err_shift = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u)
      if (img.At(u, v) > 0) max_err_shift = std::max(max_err_shift, std::abs(img.At(u, v) - RayPlaneZ(K_shift, u, v, n, h)));
  INFO("half-pixel-shifted model error " << max_err_shift << " m");
  CHECK(max_err_shift > 1e-3);

  // Back-projection lands on the plane too (world frame = camera frame here).
  const PointCloud c = DepthToCloud(img, K, kIdentity);
  REQUIRE(c.Size() == valid);
  const double max_dist = ((n.transpose() * c.p_W).array() - h).abs().maxCoeff();
  CHECK(max_dist < 1e-4);
}

TEST_CASE("sphere and cylinder: back-projected points lie on the analytic surface", "[render]") {
  const CameraIntrinsics K = test::OffCentreK();
  // Camera away from the origin, looking at it: tests X_WC too.
  const Isometry3 X_WC = LookAt(Vec3(0.3, -0.4, 0.9), Vec3(0.02, 0.01, 0.0), Vec3::UnitZ());
  SECTION("sphere") {
    const double R = 0.1;
    const int rings = 48, segs = 96;
    const TriangleMesh s = MakeSphere(R, rings, segs);
    const Vec3 c_W(0.02, 0.01, 0.0);
    MeshInstance inst{&s, Isometry3(Eigen::Translation3d(c_W)), 1};
    DepthImage img;
    REQUIRE(test::SharedRenderer().Render(K, X_WC, {&inst, 1}, &img).status == RenderStatus::kOk);
    const PointCloud cloud = DepthToCloud(img, K, X_WC);
    REQUIRE(cloud.Size() > 1000);
    // Faceted sphere: points between the inscribed (flat-facet) radius and R.
    const double r_in = R * std::cos(M_PI / rings) * std::cos(M_PI / segs);
    const Eigen::ArrayXd r = (cloud.p_W.colwise() - c_W).colwise().norm().transpose().array();
    INFO("radius range " << r.minCoeff() << " .. " << r.maxCoeff() << " (facets " << r_in << " .. " << R << ")");
    CHECK(r.minCoeff() > r_in - 1e-5);
    CHECK(r.maxCoeff() < R + 1e-5);
  }
  SECTION("cylinder") {
    const double R = 0.05, L = 0.3;
    const int segs = 64;
    const TriangleMesh cyl = MakeCylinder(R, L, segs);
    Isometry3 X_WM = Isometry3::Identity();
    X_WM.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();  // axis along world x
    MeshInstance inst{&cyl, X_WM, 1};
    DepthImage img;
    REQUIRE(test::SharedRenderer().Render(K, X_WC, {&inst, 1}, &img).status == RenderStatus::kOk);
    const PointCloud cloud = DepthToCloud(img, K, X_WC);
    REQUIRE(cloud.Size() > 1000);
    int on_side = 0;
    double worst = 0;
    const double r_in = R * std::cos(M_PI / segs);
    for (int k = 0; k < cloud.Size(); ++k) {
      const Vec3 p = cloud.p_W.col(k);
      if (std::abs(p.x()) > L / 2 - 1e-3) continue;  // caps
      ++on_side;
      const double rr = std::hypot(p.y(), p.z());
      worst = std::max({worst, r_in - rr, rr - R});
    }
    CHECK(on_side > 1000);
    CHECK(worst < 1e-5);
  }
}

TEST_CASE("projection consistency: a known 3D point lands on the predicted pixel", "[render]") {
  // A tiny box (1 mm) far from the optical axis: its pixel footprint must contain the
  // pinhole prediction of its centre, to ±0.5 px.
  const CameraIntrinsics K = test::OffCentreK();
  const Isometry3 X_WC = LookAt(Vec3(0.1, 0.2, 1.0), Vec3(0, 0, 0), Vec3::UnitY());
  const TriangleMesh box = MakeBox(Vec3::Constant(0.004));
  for (const Vec3& p_W : {Vec3(0.0, 0.0, 0.0), Vec3(0.31, -0.17, 0.05), Vec3(-0.4, 0.12, -0.1)}) {
    MeshInstance inst{&box, Isometry3(Eigen::Translation3d(p_W)), 1};
    DepthImage img;
    REQUIRE(test::SharedRenderer().Render(K, X_WC, {&inst, 1}, &img).status == RenderStatus::kOk);
    double su = 0, sv = 0;
    int n = 0;
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u)
        if (img.At(u, v) > 0) {
          su += u;
          sv += v;
          ++n;
        }
    const Eigen::Vector2d pred = K.Project(X_WC.inverse() * p_W);
    INFO("point " << p_W.transpose() << ": predicted " << pred.transpose() << ", centroid " << su / n << " " << sv / n
                  << " of " << n << " px");
    REQUIRE(n > 0);
    CHECK(std::abs(su / n - pred.x()) <= 0.5);
    CHECK(std::abs(sv / n - pred.y()) <= 0.5);
  }
}

TEST_CASE("occlusion: a box in front of a plane hides exactly the pixels it covers", "[render]") {
  const CameraIntrinsics K = test::OffCentreK();
  const TriangleMesh plane = MakePlane(20, 20);
  const TriangleMesh box = MakeBox(Vec3(0.2, 0.1, 0.05));
  const Vec3 box_c(0.03, -0.02, 0.6);
  MeshInstance scene[2] = {{&plane, Isometry3(Eigen::Translation3d(0, 0, 1.0)), 1},
                           {&box, Isometry3(Eigen::Translation3d(box_c)), 2}};
  DepthImage img;
  REQUIRE(test::SharedRenderer().Render(K, Isometry3::Identity(), scene, &img, true).status == RenderStatus::kOk);
  // Front face of the box at z = 0.575 covers pixels whose centre ray hits |x - cx| <= 0.1, |y - cy| <= 0.05.
  const double zf = box_c.z() - 0.025;
  int mismatches = 0, covered = 0, borderline = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const double x = (u - K.cx) / K.fx * zf, y = (v - K.cy) / K.fy * zf;
      const double mx = 0.1 - std::abs(x - box_c.x()), my = 0.05 - std::abs(y - box_c.y());
      // Pixel centres within 1e-6 m of the silhouette are ambiguous (rasteriser tie rules).
      if (std::abs(mx) < 1e-6 || std::abs(my) < 1e-6) {
        ++borderline;
        continue;
      }
      const bool inside = mx > 0 && my > 0;
      const std::size_t k = static_cast<std::size_t>(v) * K.width + u;
      covered += inside;
      const bool ok = inside ? (img.id[k] == 2 && std::abs(img.z[k] - zf) < 1e-5)
                             : (img.id[k] == 1 && std::abs(img.z[k] - 1.0) < 1e-5);
      mismatches += !ok;
    }
  INFO(covered << " px covered, " << borderline << " borderline");
  CHECK(covered > 1000);
  CHECK(mismatches == 0);
}

TEST_CASE("bad input: clear errors or an empty-but-valid result, never a crash", "[render]") {
  DepthRenderer& R = test::SharedRenderer();
  const TriangleMesh plane = MakePlane(1, 1);
  MeshInstance inst{&plane, Isometry3(Eigen::Translation3d(0, 0, 1)), 1};
  DepthImage img;
  SECTION("zero / negative intrinsics, near >= far") {
    CameraIntrinsics K;
    K.fx = 0;
    CHECK_THROWS_WITH(R.Render(K, Isometry3::Identity(), {&inst, 1}, &img), Catch::Contains("camera.fx"));
    K = CameraIntrinsics{};
    K.fy = -3;
    CHECK_THROWS_WITH(R.Render(K, Isometry3::Identity(), {&inst, 1}, &img), Catch::Contains("camera.fy"));
    K = CameraIntrinsics{};
    K.width = -1;
    CHECK_THROWS_WITH(R.Render(K, Isometry3::Identity(), {&inst, 1}, &img), Catch::Contains("camera.width"));
    K = CameraIntrinsics{};
    K.near = 2;
    K.far = 1;
    CHECK_THROWS_WITH(R.Render(K, Isometry3::Identity(), {&inst, 1}, &img), Catch::Contains("camera.far"));
  }
  SECTION("bad meshes") {
    MeshInstance null_mesh{nullptr, Isometry3::Identity(), 1};
    CHECK_THROWS_WITH(R.Render(CameraIntrinsics{}, Isometry3::Identity(), {&null_mesh, 1}, &img),
                      Catch::Contains("scene[0].mesh"));
    TriangleMesh bad = plane;
    bad.F(1, 0) = 99;
    MeshInstance b{&bad, Isometry3::Identity(), 1};
    CHECK_THROWS_WITH(R.Render(CameraIntrinsics{}, Isometry3::Identity(), {&b, 1}, &img), Catch::Contains("scene[0].mesh.F"));
    MeshInstance zero_id{&plane, Isometry3::Identity(), 0};
    CHECK_THROWS_WITH(R.Render(CameraIntrinsics{}, Isometry3::Identity(), {&zero_id, 1}, &img), Catch::Contains("id"));
    TriangleMesh nan_mesh = plane;
    nan_mesh.V(0, 0) = std::nan("");
    MeshInstance nm{&nan_mesh, Isometry3::Identity(), 1};
    CHECK_THROWS_WITH(R.Render(CameraIntrinsics{}, Isometry3::Identity(), {&nm, 1}, &img), Catch::Contains("mesh.V"));
  }
  SECTION("non-finite pose, oversized image, mismatched back-projection") {
    Isometry3 bad = Isometry3::Identity();
    bad.translation().x() = std::numeric_limits<double>::infinity();
    CHECK_THROWS_WITH(R.Render(CameraIntrinsics{}, bad, {&inst, 1}, &img), Catch::Contains("X_WC"));
    CameraIntrinsics huge;
    huge.width = 1 << 20;
    CHECK_THROWS_WITH(R.Render(huge, Isometry3::Identity(), {&inst, 1}, &img), Catch::Contains("camera.width"));
    REQUIRE(R.Render(CameraIntrinsics{}, Isometry3::Identity(), {&inst, 1}, &img).status == RenderStatus::kOk);
    CHECK_THROWS_WITH(DepthToCloud(img, CameraIntrinsics::D435_848x480(), Isometry3::Identity()),
                      Catch::Contains("depth.width"));
    const std::uint16_t keep[1] = {1};
    CHECK_THROWS_WITH(DepthToCloud(img, CameraIntrinsics{}, Isometry3::Identity(), keep), Catch::Contains("keep_ids"));
  }
  SECTION("empty scene, empty mesh, camera looking away: status, valid image") {
    const TriangleMesh empty;
    MeshInstance e{&empty, Isometry3::Identity(), 1};
    RenderResult r = R.Render(CameraIntrinsics{}, Isometry3::Identity(), {&e, 1}, &img);
    CHECK(r.status == RenderStatus::kNoValidPixels);
    CHECK(img.width == 424);
    r = R.Render(CameraIntrinsics{}, Isometry3::Identity(), {}, &img);
    CHECK(r.status == RenderStatus::kNoValidPixels);
    const Isometry3 away = LookAt(Vec3::Zero(), Vec3(0, 0, -1), Vec3::UnitY());
    r = R.Render(CameraIntrinsics{}, away, {&inst, 1}, &img);
    CHECK(r.status == RenderStatus::kNoValidPixels);
    CHECK(img.CountValid() == 0);
    CHECK(DepthToCloud(img, CameraIntrinsics{}, away).Size() == 0);
    CHECK(DepthToOrganisedCloud(img, CameraIntrinsics{}, away).IsOrganised());
  }
  SECTION("several renderers in one process share the context") {
    DepthRenderer other;
    CHECK(other.Render(CameraIntrinsics::D435_848x480(), Isometry3::Identity(), {&inst, 1}, &img).status == RenderStatus::kOk);
    CHECK(img.width == 848);
    CHECK(R.Render(CameraIntrinsics{}, Isometry3::Identity(), {&inst, 1}, &img).status == RenderStatus::kOk);
  }
}

TEST_CASE("a renderer on another thread gets its own context and the same depth", "[render]") {
  // The bench may run episodes on worker threads: each thread gets its own OSMesa context.
  const CameraIntrinsics K = test::OffCentreK();
  const TriangleMesh sphere = MakeSphere(0.1, 24, 48);
  const Isometry3 X_WC = LookAt(Vec3(0.2, -0.3, 0.8), Vec3::Zero(), Vec3::UnitZ());
  MeshInstance inst{&sphere, Isometry3::Identity(), 3};
  DepthImage here, there;
  REQUIRE(test::SharedRenderer().Render(K, X_WC, {&inst, 1}, &here, true).status == RenderStatus::kOk);
  std::thread worker([&] {
    DepthRenderer r;
    r.Render(K, X_WC, {&inst, 1}, &there, true);
  });
  worker.join();
  CHECK(there.z == here.z);  // llvmpipe is bit-stable
  CHECK(there.id == here.id);
}
