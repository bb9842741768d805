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
constexpr std::uint64_t kStreamStatic = 1, kStreamFrame = 2, kStreamMisc = 3, kStreamJitter = 4, kStreamDropout = 5;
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
    detail::NormalField(key, out->data(), out->size());
    return;
  }
  const int pw = w + 4, ph = h + 4;
  white_.resize(static_cast<std::size_t>(pw) * ph);
  detail::NormalField(key, white_.data(), white_.size());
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
  const std::size_t N = static_cast<std::size_t>(W) * H;
  const bool ids = clean.HasIds();
  noisy->Resize(W, H, ids);
  if (!opt_.enabled) {
    std::copy(clean.z.begin(), clean.z.end(), noisy->z.begin());
    if (ids) std::copy(clean.id.begin(), clean.id.end(), noisy->id.begin());
    return;
  }
  const NoiseOptions& o = opt_;
  const float fB = static_cast<float>(K.fx * o.baseline);  // disparity d = fB / Z [px]

  // Dense noise fields (the expensive part): the static one is cached per seed and size.
  const double a = o.static_fraction;
  const bool axial = o.axial && (o.axial_model == AxialModel::kMeasuredFit ? (o.fit_c0 > 0 || o.fit_c2 > 0) : o.subpixel_rms > 0);
  const bool use_static = axial && a > 0, use_frame = axial && a < 1;
  if (use_static && (static_seed_ != seed || static_w_ != W || static_h_ != H || static_field_.empty())) {
    MakeField(detail::StreamKey(seed, kStaticFrame, kStreamStatic), W, H, &static_field_);
    static_seed_ = seed;
    static_w_ = W;
    static_h_ = H;
  }
  if (use_frame) MakeField(detail::StreamKey(seed, frame, kStreamFrame), W, H, &frame_field_);
  const float wa = static_cast<float>(std::sqrt(a)), wf = static_cast<float>(std::sqrt(1 - a));
  const std::uint64_t key_misc = detail::StreamKey(seed, frame, kStreamMisc);
  const std::uint64_t key_jit = detail::StreamKey(seed, frame, kStreamJitter);

  // Inverse depth (0 = invalid): disparity, normals and the left band then need no division.
  inv_.resize(N);
  const float* Zc = clean.z.data();
  for (std::size_t k = 0; k < N; ++k) inv_[k] = Zc[k] > 0.f ? 1.f / Zc[k] : 0.f;
  const float* I = inv_.data();

  const bool need_normal = o.slant_gain > 0 || o.grazing_dropout;
  const float slant_k = static_cast<float>(o.slant_gain), tan2_cap = static_cast<float>(kTan2Cap);
  const double cs = std::cos(o.grazing_start_deg * std::numbers::pi / 180);
  const float cos2_start = static_cast<float>(cs * cs);
  const double th0 = o.grazing_start_deg * std::numbers::pi / 180, th1 = o.grazing_end_deg * std::numbers::pi / 180;
  const float edge_drop = static_cast<float>(o.edge_dropout);
  const float thr = static_cast<float>(o.edge_threshold);
  const bool fit = o.axial_model == AxialModel::kMeasuredFit;
  const float sd0 = static_cast<float>(o.subpixel_rms), c0 = static_cast<float>(o.fit_c0),
              c2 = static_cast<float>(o.fit_c2), z0 = static_cast<float>(o.fit_z0);
  const float scale = static_cast<float>(1 + o.scale_error), q = static_cast<float>(o.quantisation),
              inv_q = q > 0 ? 1.f / q : 0.f;
  const float zmin = static_cast<float>(o.min_range), zmax = static_cast<float>(o.max_range);
  const float fx = static_cast<float>(K.fx), fy = static_cast<float>(K.fy), cx = static_cast<float>(K.cx),
              cy = static_cast<float>(K.cy);
  // Random dropout by geometric skipping: the gap to the next dropped pixel (in raster order,
  // over all pixels) is Geometric(p), so one hash per dropped pixel instead of one per pixel.
  // Event j uses counter j of its own stream: still a pure function of (seed, frame).
  const std::uint64_t key_drop = detail::StreamKey(seed, frame, kStreamDropout);
  const double log1mp = o.dropout > 0 && o.dropout < 1 ? std::log1p(-o.dropout) : 0;
  std::uint64_t drop_event = 0;
  auto NextDropout = [&](std::size_t from) -> std::size_t {
    if (!(o.dropout > 0)) return std::numeric_limits<std::size_t>::max();
    if (o.dropout >= 1) return from + 1;
    const double u = (static_cast<double>(detail::Hash(key_drop, drop_event++) >> 11) + 1.0) * (1.0 / 9007199254740993.0);
    const double gap = std::floor(std::log(u) / log1mp);  // ≥ 0; P(gap = g) = (1 − p)^g p
    return gap >= static_cast<double>(N) ? std::numeric_limits<std::size_t>::max() : from + 1 + static_cast<std::size_t>(gap);
  };
  std::size_t next_drop = NextDropout(static_cast<std::size_t>(-1));  // first pixel index: 0 + gap
  // Options as locals: lets the compiler keep them in registers across the stores below.
  const bool left_band = o.left_band, shadows = o.occlusion_shadows, edges = o.edge_effects,
             grazing = o.grazing_dropout;
  const double jitter = o.edge_jitter_px;
  shadow_.assign(W, 0);
  const std::uint8_t* shadow = shadow_.data();
  float* Zo = noisy->z.data();
  const std::uint16_t* id_in = ids ? clean.id.data() : nullptr;
  std::uint16_t* id_out = ids ? noisy->id.data() : nullptr;

  for (int v = 0; v < H; ++v) {
    const std::size_t row = static_cast<std::size_t>(v) * W;
    const float* zr = Zc + row;
    const float* ir = I + row;
    if (shadows) {
      // The right imager sees pixel u at u − d(u). Scanning right to left, u is hidden from it if
      // a surface further right lands at or left of that position (left-right order violated).
      float min_x = std::numeric_limits<float>::infinity();
      for (int u = W - 1; u >= 0; --u) {
        if (ir[u] > 0.f) {
          const float x = static_cast<float>(u) - fB * ir[u];
          shadow_[u] = min_x <= x;
          min_x = std::min(min_x, x);
        } else {
          shadow_[u] = 0;
        }
      }
    }
    const float dv = static_cast<float>(v) - cy;
    for (int u = 0; u < W; ++u) {
      const std::size_t k = row + u;
      const float Z = zr[u];
      const bool dropped = k == next_drop;  // advanced for every pixel, valid or not
      if (dropped) next_drop = NextDropout(k);
      float out = 0;
      std::size_t src = k;  // pixel whose surface is reported (moves with edge jitter)
      do {
        if (!(Z > 0.f)) break;
        const float iz = ir[u];
        if (left_band && static_cast<float>(u) < fB * iz) break;
        if (shadows && shadow[u]) break;
        if (dropped) break;
        // 4-neighbours; outside the image counts as "same depth" (not an edge).
        const float zl = u > 0 ? zr[u - 1] : Z, zrr = u + 1 < W ? zr[u + 1] : Z;
        const float zu = v > 0 ? zr[u - static_cast<std::ptrdiff_t>(W)] : Z;
        const float zd = v + 1 < H ? zr[u + static_cast<std::size_t>(W)] : Z;
        const bool edge = edges && !(zl > 0.f && zrr > 0.f && zu > 0.f && zd > 0.f &&
                                              std::abs(zl - Z) <= thr && std::abs(zrr - Z) <= thr &&
                                              std::abs(zu - Z) <= thr && std::abs(zd - Z) <= thr);
        float Zs = Z, izs = iz;
        if (edge) {
          if (detail::Uniform24(detail::Hash(key_misc, k)) < edge_drop) break;
          if (jitter > 0) {
            double n1, n2;
            detail::BoxMuller(detail::Hash(key_jit, k), &n1, &n2);
            const int us = std::clamp(u + static_cast<int>(std::lround(n1 * jitter)), 0, W - 1);
            const int vs = std::clamp(v + static_cast<int>(std::lround(n2 * jitter)), 0, H - 1);
            src = static_cast<std::size_t>(vs) * W + us;
            Zs = Zc[src];
            izs = I[src];
            if (!(Zs > 0.f)) break;
          }
        }
        float sd = 0;  // σ of the disparity [px]
        if (axial) sd = fit ? (c0 + c2 * (Zs - z0) * (Zs - z0)) * fB * izs * izs : sd0;
        if (need_normal && !edge) {
          // For a plane n·p = h, 1/Z is affine in (u, v): ∂(1/Z)/∂u = n_x/(f_x h), ∂(1/Z)/∂v = n_y/(f_y h),
          // so the normal (up to scale) is (f_x g_u, f_y g_v, 1/Z − (u−c_x) g_u − (v−c_y) g_v).
          // Non-edge pixels have 4 valid neighbours (or the image border, which repeats Z).
          const float il = u > 0 ? ir[u - 1] : iz, irr = u + 1 < W ? ir[u + 1] : iz;
          const float iu = v > 0 ? ir[u - static_cast<std::ptrdiff_t>(W)] : iz;
          const float id = v + 1 < H ? ir[u + static_cast<std::size_t>(W)] : iz;
          const float hu = (u > 0 && u + 1 < W) ? 0.5f : 1.f, hv = (v > 0 && v + 1 < H) ? 0.5f : 1.f;
          const float gu = (irr - il) * hu, gv = (id - iu) * hv;
          const float du = static_cast<float>(u) - cx;
          const float nx = fx * gu, ny = fy * gv, nz = iz - du * gu - dv * gv;
          const float t2 = nx * nx + ny * ny, nz2 = nz * nz;
          if (slant_k > 0.f) sd *= 1.f + slant_k * (nz2 * tan2_cap > t2 ? t2 / nz2 : tan2_cap);
          if (grazing) {
            const float ru = du / fx, rv = dv / fy;
            // cos² of the angle between normal and ray: (n·r)² / (|n|² |r|²), with n·r = 1/Z.
            const float den = (t2 + nz2) * (ru * ru + rv * rv + 1.f);
            if (iz * iz < cos2_start * den) {
              const double c = std::sqrt(double(iz) * iz / den);
              const double p = (std::acos(std::min(1.0, c)) - th0) / (th1 - th0);
              if (static_cast<double>(detail::Hash(key_misc, k) & 0xffffff) * (1.0 / 16777216.0) < p) break;
            }
          }
        }
        float Zm = Zs;
        if (axial) {
          const float n = (use_static ? wa * static_field_[k] : 0.f) + (use_frame ? wf * frame_field_[k] : 0.f);
          const float dm = fB * izs + sd * n;
          if (!(dm > 0.f)) break;  // matched beyond infinity: no return
          Zm = fB / dm;
        }
        Zm *= scale;
        if (Zm > zmax) break;  // also keeps Zm / q far below 2^31 for the rounding below
        // Round to the Z16 step. Zm > 0 and Zm/q < 2^31, so truncation is floor (and, unlike
        // std::floor on baseline x86-64 without SSE4.1, it is not a libm call).
        if (q > 0.f) Zm = static_cast<float>(static_cast<std::int32_t>(Zm * inv_q + 0.5f)) * q;
        if (!(Zm >= zmin && Zm <= zmax)) break;
        out = Zm;
      } while (false);
      Zo[k] = out;
      if (id_out) id_out[k] = out > 0.f ? id_in[src] : 0;
    }
  }
}

void ApplyD435Noise(const DepthImage& clean, const CameraIntrinsics& K, const NoiseOptions& opt, std::uint64_t seed,
                    std::uint64_t frame, DepthImage* noisy) {
  D435Noise n(opt);
  n.Apply(clean, K, seed, frame, noisy);
}

}  // namespace sb::render
