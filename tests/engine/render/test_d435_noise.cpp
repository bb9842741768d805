// D435 noise model: σ(z) against the published formula (with a negative control for the
// squared-σ bug), dropout rate, invalidation effects, determinism, option validation.
#include <catch2/catch.hpp>
#include <cmath>

#include "softbench/render/d435_noise.h"
#include "softbench/render/primitives.h"
#include "test_helpers.h"

using namespace sb;
using namespace sb::render;

namespace {

DepthImage PlaneAt(const CameraIntrinsics& K, double z) {
  static const TriangleMesh plane = MakePlane(30, 30);
  MeshInstance inst{&plane, Isometry3(Eigen::Translation3d(0, 0, z)), 1};
  DepthImage img;
  REQUIRE(test::SharedRenderer().Render(K, Isometry3::Identity(), {&inst, 1}, &img, true).status == RenderStatus::kOk);
  return img;
}

struct Stats {
  double rms = 0;
  double mean = 0;
  int n = 0;
  int invalid = 0;
};

Stats Residual(const DepthImage& clean, const DepthImage& noisy) {
  Stats s;
  double sum = 0, sum2 = 0;
  for (std::size_t k = 0; k < clean.z.size(); ++k) {
    if (!(clean.z[k] > 0)) continue;
    if (!(noisy.z[k] > 0)) {
      ++s.invalid;
      continue;
    }
    const double e = double(noisy.z[k]) - clean.z[k];
    sum += e;
    sum2 += e * e;
    ++s.n;
  }
  s.mean = sum / s.n;
  s.rms = std::sqrt(sum2 / s.n);
  return s;
}

}  // namespace

TEST_CASE("axial sigma at 0.5, 1 and 2 m is within 10 % of Z^2 s/(f B) for the stream used", "[render][noise]") {
  for (const CameraIntrinsics& K : {CameraIntrinsics::D435_424x240(), CameraIntrinsics::D435_848x480()}) {
    const NoiseOptions opt = NoiseOptions::AxialOnly();
    D435Noise noise(opt);
    for (double z : {0.5, 1.0, 2.0}) {
      const DepthImage clean = PlaneAt(K, z);
      DepthImage noisy;
      double sum2 = 0;
      int n = 0;
      for (std::uint64_t frame = 0; frame < 4; ++frame) {
        noise.Apply(clean, K, 42, frame, &noisy);
        const Stats s = Residual(clean, noisy);
        sum2 += s.rms * s.rms * s.n;
        n += s.n;
      }
      const double rms = std::sqrt(sum2 / n);
      const double model = AxialSigma(opt, K.fx, z);
      const double formula = z * z * 0.08 / (K.fx * 0.05);  // Intel: RMS = Z² · subpixel / (f · B)
      // The bug found in widely copied D435 code: σ used as a variance somewhere, i.e. σ² or √σ.
      const double squared_bug = formula * formula, sqrt_bug = std::sqrt(formula);
      INFO(K.width << "x" << K.height << " z = " << z << " m: empirical " << rms * 1e3 << " mm, model " << model * 1e3
                   << " mm over " << n << " px");
      CHECK(model == Approx(formula).epsilon(1e-12));
      CHECK(std::abs(rms - model) < 0.10 * model);
      // Negative control: the test would catch the square / square-root bugs.
      CHECK(std::abs(rms - squared_bug) > 0.10 * squared_bug);
      CHECK(std::abs(rms - sqrt_bug) > 0.10 * sqrt_bug);
    }
  }
  // Published anchor values (docs/camera.md): 7.5 mm at 1 m at 424×240, 3.8 mm at 848×480.
  CHECK(AxialSigma({}, 212.115, 1.0) == Approx(0.00754).margin(5e-5));
  CHECK(AxialSigma({}, 424.23, 1.0) == Approx(0.00377).margin(5e-5));
}

TEST_CASE("measured-fit axial model matches its polynomial", "[render][noise]") {
  const CameraIntrinsics K = CameraIntrinsics::D435_424x240();
  NoiseOptions opt = NoiseOptions::AxialOnly();
  opt.axial_model = AxialModel::kMeasuredFit;
  opt.quantisation = 0;
  D435Noise noise(opt);
  for (double z : {0.5, 1.0}) {
    const DepthImage clean = PlaneAt(K, z);
    DepthImage noisy;
    noise.Apply(clean, K, 3, 0, &noisy);
    const double model = 0.000611 + 0.003587 * (z - 0.3515) * (z - 0.3515);
    CHECK(AxialSigma(opt, K.fx, z) == Approx(model));
    const Stats s = Residual(clean, noisy);
    INFO("z = " << z << ": empirical " << s.rms << " model " << model);
    CHECK(std::abs(s.rms - model) < 0.10 * model);
  }
}

TEST_CASE("random dropout rate matches its parameter", "[render][noise]") {
  const CameraIntrinsics K = CameraIntrinsics::D435_424x240();
  const DepthImage clean = PlaneAt(K, 1.0);
  for (double p : {0.005, 0.05, 0.3}) {
    NoiseOptions opt = NoiseOptions::AxialOnly();
    opt.axial = false;
    opt.dropout = p;
    DepthImage noisy;
    ApplyD435Noise(clean, K, opt, 11, 5, &noisy);
    const Stats s = Residual(clean, noisy);
    const double rate = double(s.invalid) / (s.invalid + s.n);
    const double sd = std::sqrt(p * (1 - p) / (s.invalid + s.n));
    INFO("p = " << p << ": rate " << rate);
    CHECK(std::abs(rate - p) < 5 * sd);
    CHECK(s.rms == 0.0);  // nothing else touched (1 m is a multiple of the 1 mm quantum)
  }
}

TEST_CASE("left invalid band is f B / Z pixels wide", "[render][noise]") {
  for (const CameraIntrinsics& K : {CameraIntrinsics::D435_424x240(), CameraIntrinsics::D435_848x480()}) {
    NoiseOptions opt = NoiseOptions::AxialOnly();
    opt.axial = false;
    opt.left_band = true;
    const DepthImage clean = PlaneAt(K, 1.0);
    DepthImage noisy;
    ApplyD435Noise(clean, K, opt, 1, 0, &noisy);
    const double band = K.fx * 0.05 / 1.0;  // 10.6 px at 424×240, 21.2 px at 848×480
    for (int v = 0; v < K.height; v += 17)
      for (int u = 0; u < K.width; ++u) {
        if (u < std::floor(band)) REQUIRE(noisy.At(u, v) == 0.f);
        if (u > std::ceil(band)) REQUIRE(noisy.At(u, v) > 0.f);
      }
  }
}

TEST_CASE("occlusion shadow left of a foreground box is about the disparity step wide", "[render][noise]") {
  // 1.89 px at 424×240 (1 px after integer sampling), 3.79 px at 848×480.
  const CameraIntrinsics K = GENERATE(CameraIntrinsics::D435_424x240(), CameraIntrinsics::D435_848x480());
  const TriangleMesh plane = MakePlane(30, 30), box = MakeBox(Vec3(0.2, 0.2, 0.02));
  // Background at 0.8 m, box front face at 0.7 m: Δd = f B (1/0.7 − 1/0.8).
  MeshInstance scene[2] = {{&plane, Isometry3(Eigen::Translation3d(0, 0, 0.8)), 1},
                           {&box, Isometry3(Eigen::Translation3d(0, 0, 0.71)), 2}};
  DepthImage clean, noisy;
  REQUIRE(test::SharedRenderer().Render(K, Isometry3::Identity(), scene, &clean, true).status == RenderStatus::kOk);
  NoiseOptions opt = NoiseOptions::AxialOnly();
  opt.axial = false;
  opt.occlusion_shadows = true;
  ApplyD435Noise(clean, K, opt, 1, 0, &noisy);
  const int v = static_cast<int>(K.cy);
  int first_box = -1;
  for (int u = 0; u < K.width && first_box < 0; ++u)
    if (clean.id[static_cast<std::size_t>(v) * K.width + u] == 2) first_box = u;
  REQUIRE(first_box > 10);
  int shadow = 0;
  for (int u = first_box - 1; u >= 0 && noisy.At(u, v) == 0.f; --u) ++shadow;
  const double dd = K.fx * 0.05 * (1 / 0.7 - 1 / 0.8);
  INFO("shadow " << shadow << " px, disparity step " << dd << " px");
  CHECK(std::abs(shadow - dd) <= 1.0);
  // The right side of the box casts no shadow.
  int last_box = -1;
  for (int u = K.width - 1; u >= 0 && last_box < 0; --u)
    if (clean.id[static_cast<std::size_t>(v) * K.width + u] == 2) last_box = u;
  CHECK(noisy.At(last_box + 1, v) > 0.f);
}

TEST_CASE("edges: grazing and depth-edge effects invalidate some pixels, keep ids consistent", "[render][noise]") {
  const CameraIntrinsics K = CameraIntrinsics::D435_424x240();
  const TriangleMesh plane = MakePlane(30, 30), box = MakeBox(Vec3(0.2, 0.2, 0.1));
  MeshInstance scene[2] = {{&plane, Isometry3(Eigen::Translation3d(0, 0, 1.0)), 1},
                           {&box, Isometry3(Eigen::Translation3d(0.05, 0, 0.7)), 2}};
  DepthImage clean, noisy;
  REQUIRE(test::SharedRenderer().Render(K, Isometry3::Identity(), scene, &clean, true).status == RenderStatus::kOk);
  ApplyD435Noise(clean, K, NoiseOptions{}, 5, 0, &noisy);
  int valid = 0, id_mismatch = 0;
  for (std::size_t k = 0; k < noisy.z.size(); ++k) {
    if (noisy.z[k] > 0) {
      ++valid;
      id_mismatch += noisy.id[k] == 0;
    } else {
      id_mismatch += noisy.id[k] != 0;
    }
  }
  const double fill = double(valid) / clean.CountValid();
  INFO("fill " << fill);
  CHECK(fill > 0.9);   // band ~4 %, shadows, edges, 0.5 % dropout
  CHECK(fill < 0.99);
  CHECK(id_mismatch == 0);
}

TEST_CASE("noise is deterministic per (seed, frame)", "[render][noise]") {
  const CameraIntrinsics K = CameraIntrinsics::D435_424x240();
  const TriangleMesh plane = MakePlane(30, 30), box = MakeBox(Vec3(0.2, 0.2, 0.1));
  MeshInstance scene[2] = {{&plane, Isometry3(Eigen::Translation3d(0, 0, 1.0)), 1},
                           {&box, Isometry3(Eigen::Translation3d(0.05, 0, 0.7)), 2}};
  DepthImage clean;
  REQUIRE(test::SharedRenderer().Render(K, Isometry3::Identity(), scene, &clean, true).status == RenderStatus::kOk);
  DepthImage a, b, c, d;
  D435Noise n1, n2;
  n1.Apply(clean, K, 7, 3, &a);
  n1.Apply(clean, K, 8, 3, &c);  // other seed (also exercises the static-field cache)
  n2.Apply(clean, K, 7, 3, &b);  // a fresh object, same (seed, frame)
  n1.Apply(clean, K, 7, 4, &d);  // next frame
  CHECK(a.z == b.z);
  CHECK(a.id == b.id);
  CHECK(a.z != c.z);
  CHECK(a.z != d.z);
  DepthImage a2;
  n1.Apply(clean, K, 7, 3, &a2);  // back to seed 7 after seed 8
  CHECK(a2.z == a.z);
}

TEST_CASE("noise off is the identity, options are validated by name", "[render][noise]") {
  const CameraIntrinsics K = CameraIntrinsics::D435_424x240();
  const DepthImage clean = PlaneAt(K, 0.9);
  DepthImage out;
  ApplyD435Noise(clean, K, NoiseOptions::Off(), 1, 1, &out);
  CHECK(out.z == clean.z);
  NoiseOptions bad;
  bad.dropout = 1.5;
  CHECK_THROWS_WITH(bad.Validate(), Catch::Contains("noise.dropout = 1.5"));
  bad = {};
  bad.baseline = 0;
  CHECK_THROWS_WITH(D435Noise(bad), Catch::Contains("noise.baseline"));
  bad = {};
  bad.max_range = 0.05;
  CHECK_THROWS_WITH(bad.Validate(), Catch::Contains("noise.max_range"));
  bad = {};
  bad.grazing_end_deg = 60;
  CHECK_THROWS_WITH(bad.Validate(), Catch::Contains("grazing_end_deg"));
  // Size mismatch between image and intrinsics.
  D435Noise n;
  CHECK_THROWS_WITH(n.Apply(clean, CameraIntrinsics::D435_848x480(), 1, 1, &out), Catch::Contains("depth.size"));
  CHECK(NoiseOptions::ForStream(CameraIntrinsics::D435_848x480()).min_range == Approx(0.195));
}

TEST_CASE("slanted planes: noise grows and fill drops towards grazing angles", "[render][noise]") {
  // Measured on this renderer (424×240, 1 m): fill 99.6 / 99.6 / 75.4 / 58.2 % and RMS 8.5 / 15.5 / 25 / 37 mm
  // at 30 / 60 / 70 / 80°. The ordering is the robust property; the numbers are to calibrate.
  const CameraIntrinsics K = CameraIntrinsics::D435_424x240();
  const TriangleMesh plane = MakePlane(30, 30);
  NoiseOptions opt = NoiseOptions::AxialOnly();
  opt.slant_gain = NoiseOptions{}.slant_gain;
  opt.grazing_dropout = true;
  double last_rms = 0, last_fill = 1.01;
  for (double deg : {0.0, 30.0, 60.0, 75.0}) {
    Isometry3 X = Isometry3::Identity();
    X.linear() = Eigen::AngleAxisd(deg * M_PI / 180, Vec3::UnitY()).toRotationMatrix();
    X.translation() = Vec3(0, 0, 1.0);
    MeshInstance inst{&plane, X, 1};
    DepthImage clean, noisy;
    REQUIRE(test::SharedRenderer().Render(K, Isometry3::Identity(), {&inst, 1}, &clean).status == RenderStatus::kOk);
    ApplyD435Noise(clean, K, opt, 2, 0, &noisy);
    // Compare in the central region only (away from the far, strongly scaled side).
    double s2 = 0;
    int n = 0, valid = 0, total = 0;
    for (int v = 60; v < 180; ++v)
      for (int u = 150; u < 274; ++u) {
        const float z = clean.At(u, v), zn = noisy.At(u, v);
        if (!(z > 0)) continue;
        ++total;
        if (!(zn > 0)) continue;
        ++valid;
        const double e = (zn - z) / (z * z);  // normalise out σ ∝ Z²
        s2 += e * e;
        ++n;
      }
    const double rms = std::sqrt(s2 / n), fill = double(valid) / total;
    INFO(deg << " deg: normalised rms " << rms << ", fill " << fill);
    CHECK(rms >= last_rms);
    CHECK(fill <= last_fill);
    if (deg <= 30) CHECK(fill > 0.99);
    if (deg == 60) CHECK(fill > 0.8);  // grazing is measured against the ray: off-axis pixels pass 65°
    last_rms = rms;
    last_fill = fill;
  }
  CHECK(last_fill < 0.9);  // 75°: grazing dropout is active
}

TEST_CASE("pixels next to holes keep the fronto-parallel sigma when edge effects are off", "[render][noise]") {
  // Regression: the slant term must not use a gradient across a hole (it would inflate σ ~30×).
  const CameraIntrinsics K = CameraIntrinsics::D435_424x240();
  const TriangleMesh square = MakePlane(0.4, 0.4);
  MeshInstance inst{&square, Isometry3(Eigen::Translation3d(0, 0, 1.0)), 1};
  DepthImage clean, noisy;
  REQUIRE(test::SharedRenderer().Render(K, Isometry3::Identity(), {&inst, 1}, &clean).status == RenderStatus::kOk);
  NoiseOptions opt = NoiseOptions::AxialOnly();
  opt.slant_gain = 0.3;
  opt.quantisation = 0;
  double worst = 0;
  for (std::uint64_t f = 0; f < 4; ++f) {
    ApplyD435Noise(clean, K, opt, 1, f, &noisy);
    for (std::size_t k = 0; k < clean.z.size(); ++k)
      if (clean.z[k] > 0 && noisy.z[k] > 0) worst = std::max(worst, std::abs(double(noisy.z[k]) - clean.z[k]));
  }
  const double sigma = AxialSigma(opt, K.fx, 1.0);
  INFO("worst |dz| " << worst << " vs sigma " << sigma);
  CHECK(worst < 6 * sigma);
}

TEST_CASE("temporal noise is the per-frame share of the variance, renders are bit-stable", "[render][noise][slow]") {
  // Per-pixel temporal σ over frames = √(1 − static_fraction)·σ_model: the static (fixed-pattern)
  // part does not change between frames. Also: re-rendering gives bit-identical depth.
  const CameraIntrinsics K = CameraIntrinsics::D435_424x240();
  const DepthImage clean = PlaneAt(K, 1.0);
  DepthImage again = PlaneAt(K, 1.0);
  CHECK(again.z == clean.z);
  NoiseOptions opt = NoiseOptions::AxialOnly();
  opt.quantisation = 0;
  D435Noise noise(opt);
  const int frames = 48;
  std::vector<double> sum(clean.z.size(), 0.0), sum2(clean.z.size(), 0.0);
  DepthImage noisy;
  for (int f = 0; f < frames; ++f) {
    noise.Apply(clean, K, 77, static_cast<std::uint64_t>(f), &noisy);
    for (std::size_t k = 0; k < clean.z.size(); ++k) {
      sum[k] += noisy.z[k];
      sum2[k] += double(noisy.z[k]) * noisy.z[k];
    }
  }
  double var = 0;
  for (std::size_t k = 0; k < clean.z.size(); ++k) var += (sum2[k] - sum[k] * sum[k] / frames) / (frames - 1);
  const double temporal = std::sqrt(var / clean.z.size());
  const double expected = std::sqrt(1 - opt.static_fraction) * AxialSigma(opt, K.fx, 1.0);
  INFO("temporal sigma " << temporal << " expected " << expected);
  CHECK(std::abs(temporal - expected) < 0.10 * expected);
}
