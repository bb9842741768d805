#pragma once
// steps.csv of an episode: the bench's own columns (time, phase, true errors, gripper poses
// and commanded twists, sim/render timings) and then every diagnostic a controller reported,
// one column per name in the order first seen (empty where a frame did not report it).
#include <string>
#include <vector>

#include "softbench/common/geometry.h"
#include "softbench/controller/controller.h"

namespace sb::bench {

struct StepRow {
  double time = 0;
  std::string phase;
  double shape_rmse = NAN, estimate_rmse = NAN, tracking_rmse = NAN;
  double v_max = 0, w_max = 0;
  std::string controller_status, sim_status;
  double ms_sim = 0, ms_render = 0, ms_observe = NAN, ms_act = NAN;
  std::vector<Isometry3> X_WG;     ///< after the frame
  std::vector<Twist> twists;       ///< commanded during the frame
  ctrl::Diagnostics diagnostics;   ///< Act's then Observe's
};

class StepsTable {
 public:
  explicit StepsTable(int num_grippers) : grippers_(num_grippers) {}
  void Add(StepRow row);
  size_t NumRows() const { return rows_.size(); }
  /// CSV text; throws std::invalid_argument for a diagnostic name that is not [a-z0-9_] or
  /// collides with a bench column (checked when the row is added).
  std::string Text() const;
  void Write(const std::string& path) const;
  /// The bench's own column names (for name-collision checks and docs).
  std::vector<std::string> BaseColumns() const;

 private:
  int Column(const std::string& name);
  int grippers_;
  std::vector<std::string> extra_;              // diagnostic names, first-seen order
  std::vector<std::vector<std::string>> rows_;  // base cells then extra cells (ragged: padded on write)
};

}  // namespace sb::bench
