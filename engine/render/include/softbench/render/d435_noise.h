#pragma once
/// Intel RealSense D435-like depth noise, applied to a clean depth image.
///
/// Model (docs/camera.md, with its sources), computed in disparity space
/// d = f·B/Z [px] with f = K.fx of the stream used:
///   d' = d + σ_d · (√a·n_static + √(1−a)·n_frame),  Z' = f·B / d'
/// which gives σ_Z = Z²·σ_d/(f·B) to first order: Intel's "RMS error = Z²·subpixel/(f·B)"
/// (Grunnet-Jepsen et al., "Tuning depth cameras for best performance", Intel white paper).
/// At 424×240 (f = 212.1 px): 7.5 mm at 1 m; at 848×480 half of that. NOTE σ_Z ∝ Z², not Z⁴:
/// widely copied code squares σ where it should not.
///
/// Determinism: every random number is a counter-based hash of (seed, frame, pixel, stream),
/// so the output is a pure function of (clean image, K, options, seed, frame) on any platform
/// (no std::*_distribution). n_static depends on the seed only (fixed-pattern noise).
/// The dense normal fields are Irwin–Hall sums (4 uniforms, unit variance, |n| ≤ 3.46) — with
/// the 25-tap correlation blur the result is Gaussian to the eye; exact Box–Muller is used for
/// the sparse edge jitter.
///
/// Cost (thread CPU, median, render_bench scene, one core): 0.8 ms at 424×240, 3.1 ms at
/// 848×480 (a vectorised per-pixel pass, then a scalar pass for invalidation and the rare
/// edge/grazing pixels; the per-frame noise field is about a quarter of it).
#include <cstdint>
#include <string>
#include <vector>

#include "softbench/common/camera.h"
#include "softbench/render/depth_image.h"

namespace sb::render {

enum class AxialModel {
  kStereoFormula,  ///< σ_d = subpixel_rms [px] (Intel's stereo formula)
  kMeasuredFit,    ///< σ_Z = fit_c0 + fit_c2·(Z − fit_z0)² [m], converted to σ_d = σ_Z·f·B/Z²
};

/// Every effect can be switched off on its own. Defaults: a D435 at its 424×240 depth stream.
struct NoiseOptions {
  bool enabled = true;  ///< false: output = clean input (no effect applied at all)

  // --- axial noise
  bool axial = true;
  AxialModel axial_model = AxialModel::kStereoFormula;
  double baseline = 0.050;        ///< B [m], D435 datasheet
  double subpixel_rms = 0.08;     ///< σ_d [px]; Intel BKM white paper: ~0.08 on textured scenes (0.05–0.1)
  double fit_c0 = 0.000611;       ///< measured fit (kMeasuredFit) [m]
  double fit_c2 = 0.003587;       ///< [1/m]
  double fit_z0 = 0.3515;         ///< [m]
  double static_fraction = 0.5;   ///< a: variance share of the per-seed static pattern [0,1] (to calibrate)
  bool spatial_correlation = true;  ///< blur both fields with the 5×5 binomial kernel (σ = 1 px), renormalised
  double slant_gain = 0.3;        ///< k in σ_d·(1 + k·tan²θ), θ = normal vs optical axis, tan² ≤ 100 (to calibrate)

  // --- invalid pixels
  bool grazing_dropout = true;    ///< p rises linearly from 0 at start to 1 at end; angle between the
                                  ///< surface normal (from the depth gradient) and the pixel's ray
  double grazing_start_deg = 65;  ///< [deg]
  double grazing_end_deg = 85;    ///< [deg]
  bool left_band = true;          ///< u < f·B/Z → 0: left-imager pixels the right imager cannot see (datasheet)
  bool occlusion_shadows = true;  ///< per row: u invalid if some u2 > u has u2 − d(u2) ≤ u − d(u)
  bool edge_effects = true;       ///< at depth edges (4-neighbour |ΔZ| > edge_threshold or a hole)
  double edge_threshold = 0.02;   ///< [m]
  double edge_dropout = 0.25;     ///< probability an edge pixel is dropped [-]
  double edge_jitter_px = 0.5;    ///< lateral noise: an edge pixel samples depth at a pixel offset
                                  ///< N(0, σ) in u and v (nearest) [px]; 0 = off. Lateral noise is
                                  ///< only modelled at edges: on smooth surfaces it is axial noise.
  double dropout = 0.005;         ///< random dropout probability everywhere [-] (datasheet fill ≥ 99 %)

  // --- range and output format
  double min_range = 0.105;       ///< [m] Min-Z at 424×240 (datasheet, ~0.195 at 848×480); 0 = off
  double max_range = 6.0;         ///< [m] Z beyond → 0 (≤ 1000)
  double quantisation = 0.001;    ///< [m] Z16 step (depth_scale 0.001); 0 = off, else ≥ 1e-6
  double scale_error = 0.0;       ///< systematic per-sequence depth scale ε: Z·(1+ε), |ε| ≤ 0.05

  /// Throws std::invalid_argument naming the field, e.g. "noise.dropout = 1.5: must be in [0, 1]".
  void Validate(const std::string& prefix = "noise") const;

  /// Every effect off: the output equals the input.
  static NoiseOptions Off();
  /// Only the axial noise (plus quantisation); no invalidation effects. Used by the σ tests.
  static NoiseOptions AxialOnly();
  /// Defaults with min_range scaled to the stream (0.105 m at ≤ 480 px wide, 0.195 m at 848,
  /// 0.28 m at 1280; datasheet values, from memory of the table: verify with a real unit).
  static NoiseOptions ForStream(const CameraIntrinsics& K);
};

/// Model σ_Z [m] of the axial noise at depth z [m] for a stream with focal length fx [px],
/// for a fronto-parallel surface, before quantisation. 0 if axial noise is off.
double AxialSigma(const NoiseOptions& opt, double fx, double z);

/// Stateful wrapper: keeps the scratch buffers and the per-seed static field between frames,
/// so Apply() does not allocate after the first call at a given resolution and seed.
class D435Noise {
 public:
  /// Validates the options (throws std::invalid_argument).
  explicit D435Noise(const NoiseOptions& opt = {});
  const NoiseOptions& options() const { return opt_; }

  /// noisy = noise(clean). `clean` and `noisy` must be different objects. K must match the image
  /// size (throws std::invalid_argument otherwise). Deterministic in (seed, frame).
  void Apply(const DepthImage& clean, const CameraIntrinsics& K, std::uint64_t seed, std::uint64_t frame,
             DepthImage* noisy);

 private:
  NoiseOptions opt_;
  // Cached static field (depends on seed and size only) and per-frame scratch.
  std::uint64_t static_seed_ = 0;
  int static_w_ = -1, static_h_ = -1;
  std::vector<float> static_field_, frame_field_, white_, hpass_, inv_;  // inv_: 1/Z, 0 = invalid
  std::vector<std::int32_t> shadow_;  // one row of occlusion-shadow flags (int32: read by the vector pass)
  std::vector<float> row_z_;          // one row: noisy Z assuming a smooth (non-edge) pixel, 0 = none
  std::vector<std::int32_t> row_flags_;  // one row: kEdge | kGrazeCandidate
  void MakeField(std::uint64_t key, int w, int h, std::vector<float>* out);
};

/// Pure-function form (allocates its scratch each call).
void ApplyD435Noise(const DepthImage& clean, const CameraIntrinsics& K, const NoiseOptions& opt, std::uint64_t seed,
                    std::uint64_t frame, DepthImage* noisy);

}  // namespace sb::render
