#pragma once
// The recording sink of `softbench run --save-clouds` (docs/recordings.md): the episode
// runner hands it what it hands the controller (EpisodeInfo at Begin, the grasps, every
// frame's Observation, the desired-shape and servo-start events) and, for a simulated run, the
// true positions of the rest-cloud points per frame. Files are written as the episode goes:
// an episode that ends early leaves a recording of the frames it ran.
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "softbench/bench/scenario.h"
#include "softbench/common/geometry.h"
#include "softbench/controller/controller.h"

namespace sb::bench {

class RecordingWriter {
 public:
  /// dir: created if missing; files of an earlier recording there are replaced.
  /// Throws std::runtime_error naming the path on I/O failure (as every method below).
  explicit RecordingWriter(std::string dir);
  /// recording.yaml, scenario.yaml (the resolved scenario), rest_cloud.pcd, region.csv.
  void Begin(const Scenario& s, const ctrl::EpisodeInfo& info);
  /// A grasp (regrasp = the initial phase's second one) before frame `frame`.
  void Grasp(std::uint64_t frame, const ctrl::Grasp& g);
  /// desired_shape or servo_start before frame `frame`.
  void Event(std::uint64_t frame, const char* event);
  /// Frame `frame` (0-based) as the controller gets it; truth: 3×N true positions of the
  /// rest-cloud points (same order), or null for none.
  void Frame(std::uint64_t frame, const ctrl::Observation& obs, const Points* truth);
 private:
  void EventRow(std::uint64_t frame, const char* event, const std::vector<Isometry3>* X_WG);
  std::string dir_;
  int grippers_ = 0;
  std::ofstream frames_, events_;
};

}  // namespace sb::bench
