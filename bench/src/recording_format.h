#pragma once
// The recording folder's file names and columns (docs/recordings.md), shared by the writer
// (recording_writer.cpp, `softbench run --save-clouds`) and the reader (track_recording.cpp,
// `softbench track`).
#include <string>
#include <vector>

#include <fmt/format.h>

namespace sb::bench::recording {

inline constexpr const char* kFormat = "softbench-recording";
inline constexpr int kVersion = 1;

inline constexpr const char* kInfoFile = "recording.yaml";    // format, dt, camera model
inline constexpr const char* kScenarioFile = "scenario.yaml";  // the controller's settings (scenario keys)
inline constexpr const char* kRestCloudFile = "rest_cloud.pcd";
inline constexpr const char* kRegionFile = "region.csv";      // optional: scored rest_cloud indices
inline constexpr const char* kEventsFile = "events.csv";
inline constexpr const char* kFramesFile = "frames.csv";
inline constexpr const char* kCloudDir = "clouds";
inline constexpr const char* kTruthDir = "truth";              // optional: simulated runs only

// Events between frames ("frame" = the number of frames before the event).
inline constexpr const char* kGrasp = "grasp";
inline constexpr const char* kRegrasp = "regrasp";
inline constexpr const char* kDesiredShape = "desired_shape";
inline constexpr const char* kServoStart = "servo_start";

/// The 12 pose columns of gripper g: translation, then the rotation matrix row by row.
inline std::vector<std::string> PoseColumns(int g) {
  std::vector<std::string> c;
  for (const char* a : {"x", "y", "z"}) c.push_back(fmt::format("g{}_{}", g, a));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.push_back(fmt::format("g{}_r{}{}", g, i, j));
  return c;
}

/// clouds/000042.pcd, truth/000042.pcd
inline std::string FrameFile(const char* dir, long long frame) { return fmt::format("{}/{:06d}.pcd", dir, frame); }

}  // namespace sb::bench::recording
