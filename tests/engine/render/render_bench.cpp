// Micro-benchmark of the depth camera stages (plain C++, std::chrono, medians over N frames).
//   render_bench [--frames N] [--out DIR]   (default 300 frames; ctest runs a smoke test with 5)
// With --out, also writes a figure (figure.png), the noisy depth (depth_mm.png, 16-bit) and the
// clouds (cloud.pcd, cloud_organised.pcd) of the benchmark scene at 424×240.
// Scene: an animated cloth (30×20 vertices) and
// a rope tube (16 sides × 100 segments) re-uploaded every frame, plus a table and two gripper
// boxes; camera at DefaultCameraPose(). Also reports points per frame for the cloth and a
// volume (shoe-sole slab, octagonal foam cylinder) alone at the default pose, noise on.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "softbench/render/back_projection.h"
#include "softbench/render/d435_noise.h"
#include "softbench/render/depth_camera.h"
#include "softbench/render/depth_renderer.h"
#include "softbench/render/export.h"
#include "softbench/render/figure_renderer.h"
#include "softbench/render/primitives.h"

using namespace sb;
using namespace sb::render;
using Clock = std::chrono::steady_clock;

namespace {

double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

// Thread CPU time [ms]: on a shared 2-core box wall time includes preemption by other jobs;
// every stage here runs in the calling thread (LP_NUM_THREADS=0), so CPU time is the fair cost.
double CpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// A4 sheet (0.297 × 0.21 m) as a 30×20-vertex heightfield with a travelling wave.
void Cloth(int frame, TriangleMesh* m) {
  const int nx = 30, ny = 20;
  if (m->F.cols() == 0) *m = MakePlane(0.297, 0.21, nx - 1, ny - 1);
  for (int k = 0; k < m->NumVertices(); ++k) {
    const double x = m->V(0, k);
    m->V(2, k) = 0.05 + 0.02 * std::sin(20 * x + 0.1 * frame);
  }
}

// Rope: tube of radius r around a wavy polyline, `sides` × `segs`.
void Rope(int frame, TriangleMesh* m) {
  const int sides = 16, segs = 100;
  const double r = 0.01;
  m->V.resize(3, sides * (segs + 1));
  m->F.resize(3, 2 * sides * segs);
  for (int i = 0; i <= segs; ++i) {
    const double s = double(i) / segs, x = -0.35 + 0.7 * s;
    const Vec3 c(x, 0.12 + 0.03 * std::sin(8 * s + 0.05 * frame), 0.06);
    for (int j = 0; j < sides; ++j) {
      const double a = 2 * M_PI * j / sides;
      m->V.col(i * sides + j) = c + r * Vec3(0, std::cos(a), std::sin(a));
    }
  }
  int f = 0;
  for (int i = 0; i < segs; ++i)
    for (int j = 0; j < sides; ++j) {
      const int a = i * sides + j, b = i * sides + (j + 1) % sides, c = a + sides, d = b + sides;
      m->F.col(f++) << a, b, d;
      m->F.col(f++) << a, d, c;
    }
}

void Bench(const CameraIntrinsics& K, int frames) {
  DepthRenderer renderer;
  D435Noise noise(NoiseOptions::ForStream(K));
  BackProjector bp;
  TriangleMesh cloth, rope;
  const TriangleMesh table = MakePlane(1.2, 0.8), gripper = MakeBox(Vec3(0.03, 0.03, 0.08));
  DepthImage clean, noisy;
  PointCloud organised, cloud;
  std::vector<double> draw, read, nz, bp_org, bp_un, total;
  std::vector<double> c_render, c_noise, c_bp, c_total;  // thread CPU time
  int tris = 0, pts = 0;
  const Isometry3 X_WC = DefaultCameraPose();
  for (int f = -3; f < frames; ++f) {  // 3 warm-up frames (JIT, static noise field)
    Cloth(f, &cloth);
    Rope(f, &rope);
    const MeshInstance scene[5] = {{&table, Isometry3(Eigen::Translation3d(0, 0, -0.01)), 1},
                                   {&cloth, Isometry3::Identity(), 2},
                                   {&rope, Isometry3::Identity(), 3},
                                   {&gripper, Isometry3(Eigen::Translation3d(-0.15, 0, 0.1)), 4},
                                   {&gripper, Isometry3(Eigen::Translation3d(0.15, 0, 0.1)), 5}};
    const double c0 = CpuMs();
    const RenderResult r = renderer.Render(K, X_WC, scene, &clean, true);
    const double c1 = CpuMs();
    const auto t0 = Clock::now();
    noise.Apply(clean, K, 1, static_cast<std::uint64_t>(f + 3), &noisy);
    const auto t1 = Clock::now();
    const double c2 = CpuMs();
    bp.ToOrganised(noisy, K, X_WC, &organised);
    const auto t2 = Clock::now();
    bp.ToUnorganised(noisy, K, X_WC, &cloud);
    const auto t3 = Clock::now();
    const double c3 = CpuMs();
    if (f < 0) continue;
    draw.push_back(r.draw_ms);
    read.push_back(r.readback_ms);
    nz.push_back(Ms(t0, t1));
    bp_org.push_back(Ms(t1, t2));
    bp_un.push_back(Ms(t2, t3));
    total.push_back(r.draw_ms + r.readback_ms + Ms(t0, t3));
    c_render.push_back(c1 - c0);
    c_noise.push_back(c2 - c1);
    c_bp.push_back(c3 - c2);
    c_total.push_back(c3 - c0);
    tris = r.num_triangles;
    pts = cloud.Size();
  }
  std::printf("%dx%d  %5d tris  %6d pts | median ms: render %.3f  readback %.3f  noise %.3f  bp-organised %.3f  "
              "bp-unorganised %.3f  total %.3f  (%d frames)\n",
              K.width, K.height, tris, pts, Median(draw), Median(read), Median(nz), Median(bp_org), Median(bp_un),
              Median(total), frames);
  std::printf("%dx%d  thread-CPU median ms: render+readback %.3f  noise %.3f  bp (both) %.3f  total %.3f\n", K.width,
              K.height, Median(c_render), Median(c_noise), Median(c_bp), Median(c_total));
}

void PointsPerFrame(const CameraIntrinsics& K) {
  DepthCameraConfig cfg;
  cfg.K = K;
  cfg.noise = NoiseOptions::ForStream(K);
  cfg.keep_ids = {2};
  DepthCamera cam(cfg);
  const TriangleMesh table = MakePlane(1.2, 0.8);
  TriangleMesh cloth;
  Cloth(0, &cloth);
  const TriangleMesh sole = MakeBox(Vec3(0.28, 0.10, 0.03));
  const TriangleMesh foam = MakeCylinder(0.05, 0.30, 8);
  Isometry3 X_foam = Isometry3::Identity();
  X_foam.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();
  X_foam.translation() = Vec3(0, 0, 0.05);
  struct Named {
    const char* name;
    const TriangleMesh* mesh;
    Isometry3 X;
  } objs[3] = {{"cloth (A4 sheet)", &cloth, Isometry3::Identity()},
               {"volume (sole 0.28x0.10x0.03)", &sole, Isometry3(Eigen::Translation3d(0, 0, 0.015))},
               {"volume (octagonal foam cylinder r 0.05 l 0.3)", &foam, X_foam}};
  for (const auto& o : objs) {
    const MeshInstance scene[2] = {{&table, Isometry3::Identity(), 1}, {o.mesh, o.X, 2}};
    const CaptureResult r = cam.Capture(DefaultCameraPose(), scene, 0);
    std::printf("%dx%d  points per frame, %s: %d\n", K.width, K.height, o.name, r.num_points);
  }
}

void WriteExamples(const std::string& dir) {
  TriangleMesh cloth, rope, desired;
  Cloth(0, &cloth);
  Cloth(20, &desired);
  Rope(0, &rope);
  const TriangleMesh table = MakePlane(1.2, 0.8), gripper = MakeBox(Vec3(0.03, 0.03, 0.08));
  const Isometry3 X_g1(Eigen::Translation3d(-0.15, 0, 0.1)), X_g2(Eigen::Translation3d(0.15, 0, 0.1));
  const MeshInstance scene[5] = {{&table, Isometry3(Eigen::Translation3d(0, 0, -0.01)), 1},
                                 {&cloth, Isometry3::Identity(), 2},
                                 {&rope, Isometry3::Identity(), 3},
                                 {&gripper, X_g1, 4},
                                 {&gripper, X_g2, 5}};
  DepthCamera cam;
  const CaptureResult r = cam.Capture(DefaultCameraPose(), scene, 0);
  std::printf("example capture: %s\n", r.BriefReport().c_str());
  if (PclExportAvailable()) {
    SaveDepthPng16(dir + "/depth_mm.png", cam.depth());
    SaveCloudPcd(dir + "/cloud.pcd", cam.cloud());
    SaveCloudPcd(dir + "/cloud_organised.pcd", cam.organised_cloud());
  }
  // Figure: current cloth green, a desired shape red and translucent, a 4×3 "lattice" in blue.
  FigureGraph lattice;
  lattice.nodes_W.resize(3, 12);
  lattice.edges.resize(2, 17);
  int e = 0;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) {
      lattice.nodes_W.col(j * 4 + i) = Vec3(-0.16 + 0.32 * i / 3, -0.12 + 0.12 * j, 0.08);
      if (i < 3) lattice.edges.col(e++) << j * 4 + i, j * 4 + i + 1;
      if (j < 2) lattice.edges.col(e++) << j * 4 + i, (j + 1) * 4 + i;
    }
  const FigureMesh meshes[6] = {{&table, Isometry3(Eigen::Translation3d(0, 0, -0.01)), kTableBeige, false},
                                {&cloth, Isometry3::Identity(), kCurrentGreen, false},
                                {&rope, Isometry3::Identity(), kCurrentGreen, false},
                                {&gripper, X_g1, kGripperGrey, false},
                                {&gripper, X_g2, kGripperGrey, false},
                                {&desired, Isometry3::Identity(), kDesiredRed, false}};
  FigureRenderer fr;
  ColourImage img;
  fr.Render(FigureIntrinsics(800, 500, 50), LookAt(Vec3(0.0, -0.75, 0.55), Vec3(0, 0, 0.03), Vec3::UnitZ()), meshes,
            {&lattice, 1}, FigureOptions{}, &img);
  SavePng(dir + "/figure.png", img);
  std::printf("wrote %s/{figure.png, depth_mm.png, cloud.pcd, cloud_organised.pcd}\n", dir.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 300;
  std::string out_dir;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) frames = std::max(1, std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) out_dir = argv[++i];
    else {
      std::fprintf(stderr, "usage: render_bench [--frames N] [--out DIR]\n");
      return 2;
    }
  }
  if (!out_dir.empty()) WriteExamples(out_dir);
  std::printf("renderer: %s\n", DepthRenderer().GlInfo().c_str());
  for (const CameraIntrinsics& K : {CameraIntrinsics::D435_424x240(), CameraIntrinsics::D435_848x480()}) {
    Bench(K, frames);
    PointsPerFrame(K);
  }
  return 0;
}
