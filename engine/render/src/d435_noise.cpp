#include "softbench/render/d435_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>

#include "counter_rng.h"
#include "softbench/common/check.h"

namespace sb::render {
namespace {
// Random stream ids (part of the determinism contract: changing them changes every output).
constexpr std::uint64_t kStreamStatic = 1, kStreamFrame = 2, kStreamMisc = 3, kStreamJitter = 4, kStreamDropout = 5;
constexpr std::uint64_t kStaticFrame = ~0ULL;  // the static pattern does not depend on the frame
constexpr double kTan2Cap = 100.0;             // docs/camera.md: tan²θ capped at 100 (θ ≈ 84°)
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
  if (!(max_range > min_range) || !(max_range <= 1e3))
    InvalidArgument(p + ".max_range", max_range, "must be > min_range = " + std::to_string(min_range) + " and <= 1000 [m]");
  // 0 or ≥ 1 µm: keeps max_range / quantisation < 2^31 for the integer rounding.
  if (quantisation != 0) in("quantisation", quantisation, 1e-6, 0.1, "[m] (or 0 = off)");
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

namespace {

// Per-row constants of pass 1.
struct RowParams {
  float fB, thr, fx, fy, cx, inv_fx, dv, rv, hv, tan2_cap, cos2_start, slant_k;
  float fit_w, c0, c2, z0, sd0, scale, zmin, zmax, q, inv_q, wa, wf;
  float band_fB;  // f·B if the left invalid band is on, else 0
};
constexpr std::int32_t kEdge = 1, kGraze = 2;

// Pass 1 of the noise (vectorised by GCC -O3 -fno-trapping-math with SSE2: plain loads, selects,
// no calls; loop-invariant choices are template parameters, else GCC sees control flow): for
// pixels [u0, u1) of one row, the noisy Z of a smooth surface with slant-scaled σ, and the
// edge / grazing-candidate flags; 0 and no flags where the pixel has no return, lies in the left
// band or in an occlusion shadow (sh ≠ 0). hu = 0.5 for central differences (1 at the image border,
// where the missing neighbour is replaced by the pixel itself).
// For a plane n·p = h, 1/Z is affine in (u, v): ∂(1/Z)/∂u = n_x/(f_x h), ∂(1/Z)/∂v = n_y/(f_y h),
// so the normal (up to scale) is (f_x g_u, f_y g_v, 1/Z − (u−c_x) g_u − (v−c_y) g_v), n·ray = 1/Z.
template <bool kAxial, bool kQuant>
void SmoothRow(const RowParams& P, int u0, int u1, const float* __restrict zl_, const float* __restrict zc,
               const float* __restrict zr_, const float* __restrict zu_, const float* __restrict zd_,
               const float* __restrict il_, const float* __restrict ic, const float* __restrict ir_,
               const float* __restrict iu_, const float* __restrict id_, const float* __restrict S,
               const float* __restrict F, const std::int32_t* __restrict sh, float hu, float* __restrict out_z,
               std::int32_t* __restrict out_f) {
  const float fB = P.fB, thr = P.thr, fx = P.fx, fy = P.fy, cx = P.cx, inv_fx = P.inv_fx, dv = P.dv, rv = P.rv,
              hv = P.hv, cap = P.tan2_cap, cos2s = P.cos2_start, sk = P.slant_k, fit_w = P.fit_w, c0 = P.c0,
              c2 = P.c2, z0 = P.z0, sd0 = P.sd0, scale = P.scale, zmin = P.zmin, zmax = P.zmax, q = P.q,
              inv_q = P.inv_q, wa = P.wa, wf = P.wf, band_fB = P.band_fB;
  for (int u = u0; u < u1; ++u) {
    const float Z = zc[u], iz = ic[u], zl = zl_[u], zr = zr_[u], zu = zu_[u], zd = zd_[u];
    const bool valid = (Z > 0.f) & !(static_cast<float>(u) < band_fB * iz) & (sh[u] == 0);
    // Bitwise & (not &&): no short-circuit control flow.
    const bool smooth = (zl > 0.f) & (zr > 0.f) & (zu > 0.f) & (zd > 0.f) & (std::abs(zl - Z) <= thr) &
                        (std::abs(zr - Z) <= thr) & (std::abs(zu - Z) <= thr) & (std::abs(zd - Z) <= thr);
    const float gu = (ir_[u] - il_[u]) * hu, gv = (id_[u] - iu_[u]) * hv;
    const float du = static_cast<float>(u) - cx;
    const float nx = fx * gu, ny = fy * gv, nz = iz - du * gu - dv * gv;
    const float t2 = nx * nx + ny * ny, nz2 = nz * nz;
    const float ratio = t2 / nz2;                          // tan²θ, normal vs optical axis
    const float tan2 = nz2 * cap > t2 ? ratio : cap;       // NaN / inf → the cap
    const float ru = du * inv_fx;
    const bool graze = iz * iz < cos2s * (t2 + nz2) * (ru * ru + rv * rv + 1.f);  // cos² < cos²(start)
    const float sd = (fit_w * ((c0 + c2 * (Z - z0) * (Z - z0)) * fB * iz * iz) + (1.f - fit_w) * sd0) * (1.f + sk * tan2);
    float Zm = Z;
    bool ok = true;
    if constexpr (kAxial) {
      const float dm = fB * iz + sd * (wa * S[u] + wf * F[u]);
      Zm = fB / dm;
      ok = dm > 0.f;
    }
    Zm *= scale;
    ok = ok & (Zm <= zmax);
    Zm = ok ? Zm : 0.f;  // keeps Zm / q far below 2^31 for the rounding
    if constexpr (kQuant) Zm = static_cast<float>(static_cast<std::int32_t>(Zm * inv_q + 0.5f)) * q;  // floor, Zm ≥ 0
    out_z[u] = (valid & ok & (Zm >= zmin) & (Zm <= zmax)) ? Zm : 0.f;
    out_f[u] = static_cast<std::int32_t>(valid) * (static_cast<std::int32_t>(!smooth) * kEdge |
                                                   static_cast<std::int32_t>(graze) * kGraze);
  }
}

}  // namespace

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
  // Branch-free combination n = wa·S + wf·F: an absent field aliases the other with weight 0.
  const float wa = use_static ? static_cast<float>(std::sqrt(a)) : 0.f;
  const float wf = use_frame ? static_cast<float>(std::sqrt(1 - a)) : 0.f;
  const float* S = use_static ? static_field_.data() : use_frame ? frame_field_.data() : nullptr;
  const float* F = use_frame ? frame_field_.data() : S;
  const std::uint64_t key_misc = detail::StreamKey(seed, frame, kStreamMisc);
  const std::uint64_t key_jit = detail::StreamKey(seed, frame, kStreamJitter);

  // Inverse depth (0 = invalid): disparity, normals and the left band then need no division.
  inv_.resize(N);
  const float* Zc = clean.z.data();
  for (std::size_t k = 0; k < N; ++k) inv_[k] = Zc[k] > 0.f ? 1.f / Zc[k] : 0.f;
  const float* I = inv_.data();

  const float slant_k = static_cast<float>(o.slant_gain), tan2_cap = static_cast<float>(kTan2Cap);
  const double cs = std::cos(o.grazing_start_deg * std::numbers::pi / 180);
  const float cos2_start = o.grazing_dropout ? static_cast<float>(cs * cs) : 0.f;  // 0: never a candidate
  const double th0 = o.grazing_start_deg * std::numbers::pi / 180, th1 = o.grazing_end_deg * std::numbers::pi / 180;
  const float edge_drop = static_cast<float>(o.edge_dropout);
  const float thr = o.edge_effects ? static_cast<float>(o.edge_threshold) : std::numeric_limits<float>::infinity();
  const bool fit = o.axial_model == AxialModel::kMeasuredFit;
  const float sd0 = static_cast<float>(o.subpixel_rms), c0 = static_cast<float>(o.fit_c0),
              c2 = static_cast<float>(o.fit_c2), z0 = static_cast<float>(o.fit_z0);
  const float scale = static_cast<float>(1 + o.scale_error), q = static_cast<float>(o.quantisation),
              inv_q = q > 0 ? 1.f / q : 0.f;
  const float zmin = static_cast<float>(o.min_range), zmax = static_cast<float>(o.max_range);
  const float fx = static_cast<float>(K.fx), fy = static_cast<float>(K.fy), cx = static_cast<float>(K.cx),
              cy = static_cast<float>(K.cy), inv_fx = 1.f / fx, inv_fy = 1.f / fy;
  const bool left_band = o.left_band, shadows = o.occlusion_shadows, edges = o.edge_effects;
  const double jitter = o.edge_jitter_px;
  const float fit_w = fit ? 1.f : 0.f;
  // Scalar twin of SmoothRow's measurement for the (rare) edge pixels: fronto-parallel σ.
  auto MeasureEdge = [&](float Zs, float izs, std::size_t k) {
    float Zm = Zs;
    if (axial) {
      const float sd = fit ? (c0 + c2 * (Zs - z0) * (Zs - z0)) * fB * izs * izs : sd0;
      const float dm = fB * izs + sd * (wa * S[k] + wf * F[k]);
      if (!(dm > 0.f)) return 0.f;
      Zm = fB / dm;
    }
    Zm *= scale;
    if (!(Zm <= zmax)) return 0.f;
    if (q > 0.f) Zm = static_cast<float>(static_cast<std::int32_t>(Zm * inv_q + 0.5f)) * q;
    return (Zm >= zmin && Zm <= zmax) ? Zm : 0.f;
  };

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
  std::size_t next_drop = NextDropout(static_cast<std::size_t>(-1));  // wraps to 0 + gap

  shadow_.assign(W, 0);
  row_z_.resize(W);
  row_flags_.resize(W);
  float* Zo = noisy->z.data();
  const std::uint16_t* id_in = ids ? clean.id.data() : nullptr;
  std::uint16_t* id_out = ids ? noisy->id.data() : nullptr;

  for (int v = 0; v < H; ++v) {
    const std::size_t row = static_cast<std::size_t>(v) * W;
    const float* zr = Zc + row;
    const float* ir = I + row;
    // Rows above/below; at the image border the row itself ("same depth": not an edge).
    const float* zup = v > 0 ? zr - W : zr;
    const float* zdn = v + 1 < H ? zr + W : zr;
    const float* iup = v > 0 ? ir - W : ir;
    const float* idn = v + 1 < H ? ir + W : ir;
    const float hv = (v > 0 && v + 1 < H) ? 0.5f : 1.f;
    const float dv = static_cast<float>(v) - cy, rv = dv * inv_fy;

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

    // Pass 1 (vectorised): every pixel as if smooth, plus flags for the rare special ones.
    float* rz = row_z_.data();
    std::int32_t* rf = row_flags_.data();
    RowParams P{fB, thr, fx, fy, cx, inv_fx, dv, rv, hv, tan2_cap, cos2_start, slant_k,
                fit_w, c0, c2, z0, sd0, scale, zmin, zmax, q, inv_q, wa, wf, left_band ? fB : 0.f};
    const float* Sr = axial ? S + row : nullptr;
    const float* Fr = axial ? F + row : nullptr;
    const std::int32_t* sh = shadow_.data();
    auto Run = [&](int u0, int u1, int dl, int dr, float hu) {  // neighbours at u + dl, u + dr
      auto Go = [&](auto kernel) {
        kernel(P, u0, u1, zr + dl, zr, zr + dr, zup, zdn, ir + dl, ir, ir + dr, iup, idn, Sr, Fr, sh, hu, rz, rf);
      };
      if (axial && q > 0.f) Go(SmoothRow<true, true>);
      else if (axial) Go(SmoothRow<true, false>);
      else if (q > 0.f) Go(SmoothRow<false, true>);
      else Go(SmoothRow<false, false>);
    };
    if (W == 1) {
      Run(0, 1, 0, 0, 1.f);
    } else {
      Run(0, 1, 0, 1, 1.f);
      Run(1, W - 1, -1, 1, 0.5f);
      Run(W - 1, W, -1, 0, 1.f);
    }

    // Pass 2: copy the row, then the flagged (edge / grazing) pixels, then random dropout.
    std::copy(rz, rz + W, Zo + row);
    if (id_out)
      for (int u = 0; u < W; ++u) id_out[row + u] = rz[u] > 0.f ? id_in[row + u] : 0;
    for (int u = 0; u < W; ++u) {
      const std::int32_t f = rf[u];
      if (f == 0) continue;
      const std::size_t k = row + u;
      float out = rz[u];
      std::size_t src = k;  // pixel whose surface is reported (moves with edge jitter)
      if (f & kEdge) {
        // Depth edge (or a hole next to the pixel): the gradient is meaningless, so no slant or
        // grazing term, the fronto-parallel σ. With edge effects on, also dropped with
        // p = edge_dropout, else depth sampled at a jittered pixel (lateral noise).
        out = 0;
        do {
          if (edges && detail::Uniform24(detail::Hash(key_misc, k)) < edge_drop) break;
          float Zs = zr[u], izs = ir[u];
          if (edges && jitter > 0) {
            double n1, n2;
            detail::BoxMuller(detail::Hash(key_jit, k), &n1, &n2);
            const int us = std::clamp(u + static_cast<int>(std::lround(n1 * jitter)), 0, W - 1);
            const int vs = std::clamp(v + static_cast<int>(std::lround(n2 * jitter)), 0, H - 1);
            src = static_cast<std::size_t>(vs) * W + us;
            Zs = Zc[src];
            izs = I[src];
            if (!(Zs > 0.f)) break;
          }
          out = MeasureEdge(Zs, izs, k);
        } while (false);
      } else if (f & kGraze) {
        const float iz = ir[u];
        const float il = u > 0 ? ir[u - 1] : iz, irr = u + 1 < W ? ir[u + 1] : iz;
        const float hu = (u > 0 && u + 1 < W) ? 0.5f : 1.f;
        const double gu = (irr - il) * hu, gv = (idn[u] - iup[u]) * hv;
        const double du = u - K.cx, ru = du / K.fx;
        const double nx = K.fx * gu, ny = K.fy * gv, nz = iz - du * gu - dv * gv;
        const double c = iz / std::sqrt((nx * nx + ny * ny + nz * nz) * (ru * ru + double(rv) * rv + 1));
        const double p = (std::acos(std::min(1.0, c)) - th0) / (th1 - th0);
        if (static_cast<double>(detail::Hash(key_misc, k) & 0xffffff) * (1.0 / 16777216.0) < p) out = 0;
      }
      Zo[k] = out;
      if (id_out) id_out[k] = out > 0.f ? id_in[src] : 0;
    }
    for (; next_drop < row + W; next_drop = NextDropout(next_drop)) {
      Zo[next_drop] = 0;
      if (id_out) id_out[next_drop] = 0;
    }
  }
}

void ApplyD435Noise(const DepthImage& clean, const CameraIntrinsics& K, const NoiseOptions& opt, std::uint64_t seed,
                    std::uint64_t frame, DepthImage* noisy) {
  D435Noise n(opt);
  n.Apply(clean, K, seed, frame, noisy);
}

}  // namespace sb::render
