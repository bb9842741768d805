#include "softbench/render/depth_camera.h"

#include <chrono>
#include <cstdio>

#include "softbench/common/check.h"

namespace sb::render {

void DepthCameraConfig::Validate(const std::string& p) const {
  K.Validate(p);
  noise.Validate(p + ".noise");
  if (!keep_ids.empty() && !want_ids) InvalidArgument(p + ".want_ids", "false", "must be true when keep_ids is set");
  for (auto id : keep_ids)
    if (id == 0) InvalidArgument(p + ".keep_ids", 0, "ids must be >= 1 (0 = background)");
}

std::string CaptureResult::BriefReport() const {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s: %d pts, %.2f ms (draw %.2f, read %.2f, noise %.2f, bp %.2f)", ToString(status),
                num_points, timings.Total(), timings.draw_ms, timings.readback_ms, timings.noise_ms,
                timings.backproject_ms);
  return buf;
}

Isometry3 DefaultCameraPose() { return LookAt(Vec3(0, -0.25, 0.75), Vec3(0, 0, 0.05), Vec3::UnitY()); }

DepthCamera::DepthCamera(DepthCameraConfig config) : cfg_((config.Validate(), std::move(config))), noise_(cfg_.noise) {}

CaptureResult DepthCamera::Capture(const Isometry3& X_WC, std::span<const MeshInstance> scene,
                                   std::uint64_t frame_index) {
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  CaptureResult res;
  const RenderResult r = renderer_.Render(cfg_.K, X_WC, scene, &clean_, cfg_.want_ids);
  res.timings.draw_ms = r.draw_ms;
  res.timings.readback_ms = r.readback_ms;
  const auto t0 = Clock::now();
  noise_.Apply(clean_, cfg_.K, cfg_.seed, frame_index, &noisy_);
  const auto t1 = Clock::now();
  if (cfg_.organised_cloud) bp_.ToOrganised(noisy_, cfg_.K, X_WC, &organised_);
  bp_.ToUnorganised(noisy_, cfg_.K, X_WC, &cloud_, cfg_.keep_ids);
  const auto t2 = Clock::now();
  res.timings.noise_ms = ms(t0, t1);
  res.timings.backproject_ms = ms(t1, t2);
  res.num_points = cloud_.Size();
  res.status = res.num_points > 0 ? RenderStatus::kOk : RenderStatus::kNoValidPixels;
  return res;
}

}  // namespace sb::render
