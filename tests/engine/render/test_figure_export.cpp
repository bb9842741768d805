// Figure renders, PNG/PCD export, and the DepthCamera pipeline wrapper.
#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "softbench/render/depth_camera.h"
#include "softbench/render/export.h"
#include "softbench/render/figure_renderer.h"
#include "softbench/render/primitives.h"

using namespace sb;
using namespace sb::render;
namespace fs = std::filesystem;

namespace {

fs::path TempDir() {
  const fs::path d = fs::temp_directory_path() / "softbench_test_render";
  fs::create_directories(d);
  return d;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

std::uint32_t BigEndian32(const std::string& s, std::size_t at) {
  return (std::uint32_t(std::uint8_t(s[at])) << 24) | (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
         (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
}

}  // namespace

TEST_CASE("figure: green current shape, red desired overlay, lattice, written as PNG", "[render][figure]") {
  const CameraIntrinsics K = FigureIntrinsics(320, 240, 60);
  const Isometry3 X_WC = LookAt(Vec3(0, -0.6, 0.6), Vec3::Zero(), Vec3::UnitZ());
  const TriangleMesh sphere = MakeSphere(0.1), box = MakeBox(Vec3(0.3, 0.05, 0.05));
  FigureMesh meshes[2] = {{&sphere, Isometry3::Identity(), kCurrentGreen, false},
                          {&box, Isometry3(Eigen::Translation3d(0, 0, 0.2)), kDesiredRed, false}};
  FigureGraph lattice;
  lattice.nodes_W.resize(3, 4);
  lattice.nodes_W << -0.15, 0.15, 0.15, -0.15, 0, 0, 0, 0, -0.15, -0.15, 0.15, 0.15;
  lattice.edges.resize(2, 4);
  lattice.edges << 0, 1, 2, 3, 1, 2, 3, 0;
  FigureRenderer fr;
  ColourImage img;
  fr.Render(K, X_WC, meshes, {&lattice, 1}, FigureOptions{}, &img);
  REQUIRE(img.width == 320);
  REQUIRE(img.rgb.size() == 320u * 240 * 3);
  auto px = [&](int u, int v) { return Eigen::Vector3i(img.rgb[(v * 320 + u) * 3], img.rgb[(v * 320 + u) * 3 + 1], img.rgb[(v * 320 + u) * 3 + 2]); };
  const Eigen::Vector2d c = K.Project(X_WC.inverse() * Vec3::Zero());
  const Eigen::Vector3i centre = px(int(c.x()), int(c.y()));
  INFO("centre pixel " << centre.transpose());
  CHECK(centre.y() > centre.x() + 50);  // green dominates: the sphere at the image centre
  CHECK(centre.y() > centre.z() + 50);
  CHECK(px(2, 2) == Eigen::Vector3i(255, 255, 255));  // background
  const Eigen::Vector2d b = K.Project(X_WC.inverse() * Vec3(0.12, 0, 0.2));  // box end, not over the sphere
  const Eigen::Vector3i red = px(int(b.x()), int(b.y()));
  INFO("desired-overlay pixel " << red.transpose());
  CHECK(red.x() > red.y() + 40);  // red blended over white
  const Eigen::Vector2d n0 = K.Project(X_WC.inverse() * Vec3(-0.15, 0, -0.15));
  const Eigen::Vector3i node = px(int(std::lround(n0.x())), int(std::lround(n0.y())));
  INFO("lattice node pixel " << node.transpose());
  CHECK(node.z() > node.x() + 40);  // blue node

  const fs::path png = TempDir() / "figure.png";
  SavePng(png.string(), img);
  const std::string bytes = ReadAll(png);
  REQUIRE(bytes.size() > 33);
  CHECK(bytes.compare(1, 3, "PNG") == 0);
  CHECK(BigEndian32(bytes, 16) == 320u);
  CHECK_THROWS(fr.Render(K, X_WC, meshes, {}, [] { FigureOptions o; o.supersample = 9; return o; }(), &img));

  // Wireframe: the sphere's centre pixel shows the background through the mesh more than not.
  const TriangleMesh coarse = MakeSphere(0.1, 4, 6);
  FigureMesh wire{&coarse, Isometry3::Identity(), kCurrentGreen, true};
  FigureOptions one;
  one.supersample = 1;
  fr.Render(K, X_WC, {&wire, 1}, {}, one, &img);
  int green = 0, white = 0;
  for (int v = int(c.y()) - 20; v < int(c.y()) + 20; ++v)
    for (int u = int(c.x()) - 20; u < int(c.x()) + 20; ++u) {
      const Eigen::Vector3i p = px(u, v);
      green += p.y() > p.x() + 50;
      white += p == Eigen::Vector3i(255, 255, 255);
    }
  INFO("wireframe: " << green << " green, " << white << " white px");
  CHECK(green > 50);
  CHECK(white > green);
  FigureGraph bad_graph = lattice;
  bad_graph.edges(0, 0) = 99;
  CHECK_THROWS_WITH(fr.Render(K, X_WC, {}, {&bad_graph, 1}, FigureOptions{}, &img), Catch::Contains("edges"));
}

TEST_CASE("export: binary PCD (organised and not) and 16-bit millimetre PNG", "[render][export]") {
  DepthCameraConfig cfg;
  cfg.noise = NoiseOptions::Off();
  DepthCamera cam(cfg);
  const TriangleMesh plane = MakePlane(3, 3);
  MeshInstance inst{&plane, Isometry3(Eigen::Translation3d(0, 0, 0)), 1};
  const Isometry3 X_WC = LookAt(Vec3(0, 0, 1.234), Vec3::Zero(), Vec3::UnitY());
  REQUIRE(cam.Capture(X_WC, {&inst, 1}, 0).status == RenderStatus::kOk);

  const fs::path pcd = TempDir() / "cloud_org.pcd", pcd2 = TempDir() / "cloud.pcd";
  if (!PclExportAvailable()) {  // built without PCL: the exports refuse, saying why
    CHECK_THROWS_WITH(SaveCloudPcd(pcd.string(), cam.cloud()), Catch::Contains("without PCL"));
    CHECK_THROWS_WITH(SaveDepthPng16(pcd.string(), cam.depth()), Catch::Contains("without PCL"));
    return;
  }
  SaveCloudPcd(pcd.string(), cam.organised_cloud());
  SaveCloudPcd(pcd2.string(), cam.cloud());
  const std::string h1 = ReadAll(pcd), h2 = ReadAll(pcd2);
  CHECK(h1.find("WIDTH 424") != std::string::npos);
  CHECK(h1.find("HEIGHT 240") != std::string::npos);
  CHECK(h1.find("DATA binary") != std::string::npos);
  CHECK(h2.find("HEIGHT 1") != std::string::npos);
  CHECK(h2.find("POINTS " + std::to_string(cam.cloud().Size())) != std::string::npos);

  const fs::path png = TempDir() / "depth.png";
  SaveDepthPng16(png.string(), cam.depth());
  const std::string b = ReadAll(png);
  REQUIRE(b.size() > 33);
  CHECK(b.compare(1, 3, "PNG") == 0);
  CHECK(BigEndian32(b, 16) == 424u);  // IHDR width
  CHECK(BigEndian32(b, 20) == 240u);  // IHDR height
  CHECK(int(std::uint8_t(b[24])) == 16);  // bit depth
  CHECK(int(std::uint8_t(b[25])) == 0);   // greyscale
  CHECK_THROWS(SaveCloudPcd((TempDir() / "no_such_dir" / "x.pcd").string(), cam.cloud()));
  CHECK_THROWS(SavePng((TempDir() / "no_such_dir" / "x.png").string(), ColourImage{}));
}

TEST_CASE("DepthCamera: default pose, id filter, determinism, timings", "[render][camera]") {
  const TriangleMesh sheet = MakePlane(0.297, 0.21, 30, 20), table = MakePlane(1.5, 1.0);
  const TriangleMesh gripper = MakeBox(Vec3(0.03, 0.03, 0.08));
  MeshInstance scene[3] = {{&table, Isometry3::Identity(), 1},
                           {&sheet, Isometry3(Eigen::Translation3d(0, 0, 0.05)), 2},
                           {&gripper, Isometry3(Eigen::Translation3d(0.14, 0, 0.1)), 3}};
  DepthCameraConfig cfg;
  cfg.seed = 9;
  cfg.keep_ids = {2};
  DepthCamera cam(cfg);
  const CaptureResult r = cam.Capture(DefaultCameraPose(), scene, 0);
  INFO(r.BriefReport());
  REQUIRE(r.status == RenderStatus::kOk);
  CHECK(r.num_points > 3000);  // A4 at ~0.74 m covers ~5100 px at 424×240
  CHECK(r.timings.draw_ms > 0);
  // Object-only cloud: every point on the sheet (z = 0.05 ± noise), none on the table or gripper.
  const Eigen::ArrayXd z = cam.cloud().p_W.row(2).transpose().array();
  CHECK((z - 0.05).abs().maxCoeff() < 0.03);
  CHECK(cam.organised_cloud().IsOrganised());
  const Points first = cam.cloud().p_W;
  DepthCamera cam2(cfg);
  cam2.Capture(DefaultCameraPose(), scene, 0);
  CHECK(cam2.cloud().p_W == first);  // same seed and frame: identical cloud
  cam2.Capture(DefaultCameraPose(), scene, 1);
  CHECK(!(cam2.cloud().p_W.cols() == first.cols() && cam2.cloud().p_W == first));  // next frame differs
  DepthCameraConfig other = cfg;
  other.seed = 10;
  DepthCamera cam3(other);
  cam3.Capture(DefaultCameraPose(), scene, 0);
  CHECK(!(cam3.cloud().p_W.cols() == first.cols() && cam3.cloud().p_W == first));  // other seed differs

  DepthCameraConfig lean = cfg;
  lean.organised_cloud = false;
  DepthCamera cam4(lean);
  cam4.Capture(DefaultCameraPose(), scene, 0);
  CHECK(cam4.cloud().p_W == first);
  CHECK(cam4.organised_cloud().Size() == 0);

  DepthCameraConfig bad = cfg;
  bad.want_ids = false;
  CHECK_THROWS_WITH(DepthCamera(bad), Catch::Contains("want_ids"));
  bad = cfg;
  bad.K.near = 20;
  CHECK_THROWS_WITH(DepthCamera(bad), Catch::Contains("camera.far"));
  // Camera looking away: an empty but valid cloud with a status.
  const CaptureResult away = cam.Capture(LookAt(Vec3(0, 0, 0.75), Vec3(0, 0, 2), Vec3::UnitY()), scene, 2);
  CHECK(away.status == RenderStatus::kNoValidPixels);
  CHECK(cam.cloud().Size() == 0);
}
