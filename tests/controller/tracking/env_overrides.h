#pragma once
/// Tracker option overrides from the environment, for ablations without a rebuild (the
/// ground-truth, floor and scripted tests call it; unset variables leave the defaults).
#include <cstdlib>

#include "softbench/tracking/tracker.h"

namespace sb::testing {

/// Diagnostics without a rebuild (ablations; unset = the defaults): SB_TRK_ENERGY_TOL,
/// SB_TRK_ICP_TOL, SB_TRK_ROUNDS, SB_TRK_FF_CAP, SB_TRK_FF_TOL, SB_TRK_ANDERSON, SB_TRK_GAMMA
/// (gamma_matched), SB_TRK_GAMMA_OTHER, SB_TRK_LAMBDA (data_weight), SB_TRK_TWO_WAY, SB_TRK_CORR_MAXD, SB_GT_ICP_WITH_KNOWN,
/// SB_TRK_ICP_PW (icp.point_weight), SB_TRK_ICP_IT (icp.max_iterations), SB_TRK_ICP_P2P (1: point-to-point metric),
/// SB_TRK_CROP_MARGIN (filter.margin), SB_TRK_RECOVERY (0: recovery off), SB_TRK_REC_FRAMES (recovery.max_frames),
/// SB_TRK_REC_RIGID_ONLY (recovery.rigid_only), SB_TRK_REC_PW (recovery.icp.point_weight), SB_TRK_REC_MARGIN, SB_TRK_REC_FIT_MARGIN.
inline void ApplyEnvOverrides(tracking::TrackerOptions* to) {
  auto env = [](const char* name) { return std::getenv(name); };
  if (const char* e = env("SB_GT_ICP_WITH_KNOWN")) to->icp_with_known_nodes = std::atoi(e) != 0;
  if (const char* e = env("SB_TRK_ENERGY_TOL")) to->fit.energy_tolerance = std::atof(e);
  if (const char* e = env("SB_TRK_ICP_TOL")) to->icp.tolerance = std::atof(e);
  if (const char* e = env("SB_TRK_ROUNDS")) to->correspondence_rounds = std::atoi(e);
  if (const char* e = env("SB_TRK_FF_CAP")) to->fit.max_iterations = std::atoi(e);
  if (const char* e = env("SB_TRK_FF_TOL")) to->fit.tolerance = std::atof(e);
  if (const char* e = env("SB_TRK_ANDERSON")) to->fit.anderson_depth = std::atoi(e);
  if (const char* e = env("SB_TRK_GAMMA")) to->fit.gamma_matched = std::atof(e);
  if (const char* e = env("SB_TRK_GAMMA_OTHER")) to->fit.gamma_other = std::atof(e);
  if (const char* e = env("SB_TRK_LAMBDA")) to->fit.data_weight = std::atof(e);
  if (const char* e = env("SB_TRK_TWO_WAY")) to->correspondences.two_way = std::atoi(e) != 0;
  if (const char* e = env("SB_TRK_CORR_MAXD")) to->correspondences.max_distance = std::atof(e);
  if (const char* e = env("SB_TRK_ICP_PW")) to->icp.point_weight = std::atof(e);
  if (const char* e = env("SB_TRK_CROP_MARGIN")) to->filter.margin = std::atof(e);
  if (const char* e = env("SB_TRK_ICP_IT")) to->icp.max_iterations = std::atoi(e);
  if (const char* e = env("SB_TRK_RECOVERY")) to->recovery.enabled = std::atoi(e) != 0;
  if (const char* e = env("SB_TRK_REC_FRAMES")) to->recovery.max_frames = std::atoi(e);
  if (const char* e = env("SB_TRK_REC_MIN_FRAMES")) to->recovery.min_frames = std::atoi(e);
  if (const char* e = env("SB_TRK_REC_PASSES")) to->recovery.max_passes = std::atoi(e);
  if (const char* e = env("SB_TRK_REC_ITERS")) to->recovery.icp.max_iterations = std::atoi(e);
  if (const char* e = env("SB_TRK_REC_RIGID_ONLY")) to->recovery.rigid_only = std::atoi(e) != 0;
  if (const char* e = env("SB_TRK_REC_PW")) to->recovery.icp.point_weight = std::atof(e);
  if (const char* e = env("SB_TRK_REC_FIT_MARGIN")) to->recovery.fit_margin = std::atof(e);
  if (const char* e = env("SB_TRK_REC_MIN_MOTION")) to->recovery.min_motion = std::atof(e);
  if (const char* e = env("SB_TRK_REC_RO_MOTION")) to->recovery.settle_motion = std::atof(e);
  if (const char* e = env("SB_TRK_REC_MARGIN")) to->recovery.crop_margin = std::atof(e);
  if (const char* e = env("SB_TRK_ICP_P2P"); e && std::atoi(e) != 0) to->icp.metric = tracking::IcpMetric::kPointToPoint;
}

}  // namespace sb::testing
