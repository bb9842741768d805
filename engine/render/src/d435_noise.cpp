#include "softbench/render/d435_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "counter_rng.h"
#include "softbench/common/check.h"

namespace sb::render {
namespace {
// Random stream ids (part of the determinism contract: changing them changes every output).
constexpr std::uint64_t kStreamStatic = 1, kStreamFrame = 2, kStreamMisc = 3, kStreamJitter = 4;
constexpr std::uint64_t kStaticFrame = ~0ULL;  // the static pattern does not depend on the frame
constexpr double kTan2Cap = 100.0;             // notes §1.8: tan²θ capped at 100 (θ ≈ 84°)
}  // namespace

void NoiseOptions::Validate(const std::string& p) const {
  auto in = [&](const char* f, double v, double lo, double hi, const char* unit) {
    if (!(v >= lo && v <= hi)) InvalidArgument(p + "." + f, v, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] " + unit);
  };
  if (!(baseline > 0) || !std::isfinite(baseline)) InvalidArgument(p + ".baseline", baseline, "must be finite and > 0 [m]");
  in("subpixel_rms", subpixel_rms, 0, 10, "[px]");
  in("fit_c0", fit_c0, 0, 1, "[m]");
  in("fit_c2", fit_c2, 0, 1, "[1/m]");
  in("fit_z0", fit_z0, -100, 100, "[m]");
  in("static_fraction", static_fraction, 0, 1, "[-]");
  in("slant_gain", slant_gain, 0, 100, "[-]");
  in("grazing_start_deg", grazing_start_deg, 0, 90, "[deg]");
  in("grazing_end_deg", grazing_end_deg, 0, 90, "[deg]");
  if (!(grazing_end_deg > grazing_start_deg))
    InvalidArgument(p + ".grazing_end_deg", grazing_end_deg, "must be > grazing_start_deg = " + std::to_string(grazing_start_deg));
  if (!(edge_threshold > 0) || !std::isfinite(edge_threshold)) InvalidArgument(p + ".edge_threshold", edge_threshold, "must be finite and > 0 [m]");
  in("edge_dropout", edge_dropout, 0, 1, "[-]");
  in("edge_jitter_px", edge_jitter_px, 0, 10, "[px]");
  in("dropout", dropout, 0, 1, "[-]");
  in("min_range", min_range, 0, 1e3, "[m]");
  if (!(max_range > min_range) || !std::isfinite(max_range))
    InvalidArgument(p + ".max_range", max_range, "must be finite and > min_range = " + std::to_string(min_range) + " [m]");
  in("quantisation", quantisation, 0, 0.1, "[m]");
  in("scale_error", scale_error, -0.05, 0.05, "[-]");
}

NoiseOptions NoiseOptions::Off() {
  NoiseOptions o;
  o.enabled = false;
  return o;
}

NoiseOptions NoiseOptions::AxialOnly() {
  NoiseOptions o;
  o.slant_gain = 0;
  o.grazing_dropout = o.left_band = o.occlusion_shadows = o.edge_effects = false;
  o.dropout = 0;
  return o;
}

NoiseOptions NoiseOptions::ForStream(const CameraIntrinsics& K) {
  NoiseOptions o;
  o.min_range = K.width <= 480 ? 0.105 : K.width <= 848 ? 0.195 : 0.28;
  return o;
}

double AxialSigma(const NoiseOptions& o, double fx, double z) {
  if (!o.enabled || !o.axial) return 0;
  if (o.axial_model == AxialModel::kMeasuredFit) return o.fit_c0 + o.fit_c2 * (z - o.fit_z0) * (z - o.fit_z0);
  return z * z * o.subpixel_rms / (fx * o.baseline);  // σ_Z = Z²·σ_d/(f·B): Z squared, σ_d NOT squared
}

D435Noise::D435Noise(const NoiseOptions& opt) : opt_(opt) { opt_.Validate(); }

// Fills out (w×h) with unit-variance noise. With spatial correlation: white noise on a 2-pixel
// padded grid, separable 5-tap binomial [1 4 6 4 1] (σ = 1 px exactly), scaled by 1/Σw² = 1/70
// so every pixel keeps unit variance (padding: no border effect).
void D435Noise::MakeField(std::uint64_t key, int w, int h, std::vector<float>* out) {
  out->resize(static_cast<std::size_t>(w) * h);
  if (!opt_.spatial_correlation) {
    for (std::size_t k = 0; k < out->size(); ++k) (*out)[k] = detail::IrwinHall4(detail::Hash(key, k));
    return;
  }
  const int pw = w + 4, ph = h + 4;
  white_.resize(static_cast<std::size_t>(pw) * ph);
  for (std::size_t k = 0; k < white_.size(); ++k) white_[k] = detail::IrwinHall4(detail::Hash(key, k));
  hpass_.resize(static_cast<std::size_t>(w) * ph);
  for (int j = 0; j < ph; ++j) {
    const float* s = white_.data() + static_cast<std::size_t>(j) * pw;
    float* d = hpass_.data() + static_cast<std::size_t>(j) * w;
    for (int i = 0; i < w; ++i) d[i] = s[i] + s[i + 4] + 4.f * (s[i + 1] + s[i + 3]) + 6.f * s[i + 2];
  }
  for (int j = 0; j < h; ++j) {
    const float* s0 = hpass_.data() + static_cast<std::size_t>(j) * w;
    const float *s1 = s0 + w, *s2 = s1 + w, *s3 = s2 + w, *s4 = s3 + w;
    float* d = out->data() + static_cast<std::size_t>(j) * w;
    for (int i = 0; i < w; ++i) d[i] = (s0[i] + s4[i] + 4.f * (s1[i] + s3[i]) + 6.f * s2[i]) * (1.f / 70.f);
  }
}

void D435Noise::Apply(const DepthImage& clean, const CameraIntrinsics& K, std::uint64_t seed, std::uint64_t frame,
                      DepthImage* noisy) {
  SB_CHECK(noisy != nullptr && noisy != &clean);
  if (clean.width != K.width || clean.height != K.height)
    InvalidArgument("depth.size", std::to_string(clean.width) + "x" + std::to_string(clean.height),
                    "must equal camera size " + std::to_string(K.width) + "x" + std::to_string(K.height));
  const int W = clean.width, H = clean.height;
  const bool ids = clean.HasIds();
  noisy->Resize(W, H, ids);
  if (!opt_.enabled) {
    std::copy(clean.z.begin(), clean.z.end(), noisy->z.begin());
    if (ids) std::copy(clean.id.begin(), clean.id.end(), noisy->id.begin());
    return;
  }
  const NoiseOptions& o = opt_;
  const double fB = K.fx * o.baseline;  // disparity d = fB / Z [px]

  // Dense noise fields (the expensive part): the static one is cached per seed and size.
  const double a = o.static_fraction;
  const bool axial = o.axial && (o.axial_model == AxialModel::kMeasuredFit ? (o.fit_c0 > 0 || o.fit_c2 > 0) : o.subpixel_rms > 0);
  if (axial) {
    if (a > 0 && (static_seed_ != seed || static_w_ != W || static_h_ != H || static_field_.empty())) {
      MakeField(detail::StreamKey(seed, kStaticFrame, kStreamStatic), W, H, &static_field_);
      static_seed_ = seed;
      static_w_ = W;
      static_h_ = H;
    }
    if (a < 1) MakeField(detail::StreamKey(seed, frame, kStreamFrame), W, H, &frame_field_);
  }
  const float wa = static_cast<float>(std::sqrt(a)), wf = static_cast<float>(std::sqrt(1 - a));
  const std::uint64_t key_misc = detail::StreamKey(seed, frame, kStreamMisc);
  const std::uint64_t key_jit = detail::StreamKey(seed, frame, kStreamJitter);
  const bool need_normal = o.slant_gain > 0 || o.grazing_dropout;
  const double cos_start = std::cos(o.grazing_start_deg * std::numbers::pi / 180);
  const double th0 = o.grazing_start_deg * std::numbers::pi / 180, th1 = o.grazing_end_deg * std::numbers::pi / 180;
  const float dropout = static_cast<float>(o.dropout), edge_drop = static_cast<float>(o.edge_dropout);
  const float thr = static_cast<float>(o.edge_threshold);
  const double scale = 1 + o.scale_error, q = o.quantisation, inv_q = q > 0 ? 1 / q : 0;
  shadow_.assign(W, 0);

  const float* Zc = clean.z.data();
  float* Zo = noisy->z.data();
  for (int v = 0; v < H; ++v) {
    const float* zr = Zc + static_cast<std::size_t>(v) * W;
    if (o.occlusion_shadows) {
      // The right imager sees pixel u at u − d(u). Scanning right to left, u is hidden from it if
      // a surface further right lands at or left of that position (left-right order violated).
      float min_x = std::numeric_limits<float>::infinity();
      for (int u = W - 1; u >= 0; --u) {
        const float Z = zr[u];
        if (Z > 0) {
          const float x = u - static_cast<float>(fB / Z);
          shadow_[u] = min_x <= x;
          min_x = std::min(min_x, x);
        } else {
          shadow_[u] = 0;
        }
      }
    }
    for (int u = 0; u < W; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * W + u;
      const float Z = zr[u];
      float out = 0;
      std::size_t src = k;  // pixel whose surface is reported (moves with edge jitter)
      do {
        if (!(Z > 0)) break;
        const std::uint64_t hm = detail::Hash(key_misc, k);
        if (dropout > 0 && detail::Uniform24(hm) < dropout) break;
        if (o.left_band && u < fB / Z) break;
        if (o.occlusion_shadows && shadow_[u]) break;
        // 4-neighbours; outside the image counts as "same depth" (not an edge).
        const float zl = u > 0 ? zr[u - 1] : Z, zrr = u + 1 < W ? zr[u + 1] : Z;
        const float zu = v > 0 ? zr[u - static_cast<std::size_t>(W)] : Z;
        const float zd = v + 1 < H ? zr[u + static_cast<std::size_t>(W)] : Z;
        const bool edge = o.edge_effects && (!(zl > 0) || !(zrr > 0) || !(zu > 0) || !(zd > 0) ||
                                             std::abs(zl - Z) > thr || std::abs(zrr - Z) > thr ||
                                             std::abs(zu - Z) > thr || std::abs(zd - Z) > thr);
        double Zs = Z;
        if (edge) {
          if (static_cast<float>((hm >> 16) & 0xffffff) * (1.0f / 16777216.0f) < edge_drop) break;
          if (o.edge_jitter_px > 0) {
            double n1, n2;
            detail::BoxMuller(detail::Hash(key_jit, k), &n1, &n2);
            const int us = std::clamp(u + static_cast<int>(std::lround(n1 * o.edge_jitter_px)), 0, W - 1);
            const int vs = std::clamp(v + static_cast<int>(std::lround(n2 * o.edge_jitter_px)), 0, H - 1);
            src = static_cast<std::size_t>(vs) * W + us;
            Zs = Zc[src];
            if (!(Zs > 0)) break;
          }
        }
        double sd = 0;  // σ of the disparity [px]
        if (axial)
          sd = o.axial_model == AxialModel::kMeasuredFit
                   ? (o.fit_c0 + o.fit_c2 * (Zs - o.fit_z0) * (Zs - o.fit_z0)) * fB / (Zs * Zs)
                   : o.subpixel_rms;
        if (need_normal && !edge) {
          // For a plane n·p = h, 1/Z is affine in (u, v): ∂(1/Z)/∂u = n_x/(f_x h), ∂(1/Z)/∂v = n_y/(f_y h),
          // so the normal (up to scale) is (f_x g_u, f_y g_v, 1/Z − (u−c_x) g_u − (v−c_y) g_v).
          const double iz = 1.0 / Z;
          const int nu = (u > 0) + (u + 1 < W), nv = (v > 0) + (v + 1 < H);
          const double gu = nu ? (1.0 / zrr - 1.0 / zl) / nu : 0, gv = nv ? (1.0 / zd - 1.0 / zu) / nv : 0;
          const double nx = K.fx * gu, ny = K.fy * gv, nz = iz - (u - K.cx) * gu - (v - K.cy) * gv;
          const double t2 = nx * nx + ny * ny;
          if (o.slant_gain > 0) sd *= 1 + o.slant_gain * (nz * nz * kTan2Cap > t2 ? t2 / (nz * nz) : kTan2Cap);
          if (o.grazing_dropout) {
            const double ru = (u - K.cx) / K.fx, rv = (v - K.cy) / K.fy;
            const double c = iz / std::sqrt((t2 + nz * nz) * (ru * ru + rv * rv + 1));  // |cos| normal vs ray
            if (c < cos_start) {
              const double p = (std::acos(std::min(1.0, std::abs(c))) - th0) / (th1 - th0);
              if (static_cast<double>(hm & 0xffff) * (1.0 / 65536.0) < p) break;
            }
          }
        }
        double Zm = Zs;
        if (axial) {
          const float n = (a > 0 ? wa * static_field_[k] : 0.f) + (a < 1 ? wf * frame_field_[k] : 0.f);
          const double dm = fB / Zs + sd * n;
          if (!(dm > 0)) break;  // matched beyond infinity: no return
          Zm = fB / dm;
        }
        Zm *= scale;
        if (q > 0) Zm = std::round(Zm * inv_q) * q;
        if (Zm < o.min_range || Zm > o.max_range) break;
        out = static_cast<float>(Zm);
      } while (false);
      Zo[k] = out;
      if (ids) noisy->id[k] = out > 0 ? clean.id[src] : 0;
    }
  }
}

void ApplyD435Noise(const DepthImage& clean, const CameraIntrinsics& K, const NoiseOptions& opt, std::uint64_t seed,
                    std::uint64_t frame, DepthImage* noisy) {
  D435Noise n(opt);
  n.Apply(clean, K, seed, frame, noisy);
}

}  // namespace sb::render
