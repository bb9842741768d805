#include "recording_writer.h"

#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "recording_format.h"
#include "softbench/bench/pcd.h"
#include "softbench/bench/provenance.h"
#include "softbench/bench/results_io.h"

namespace sb::bench {

namespace fs = std::filesystem;
using namespace recording;

namespace {

// Shortest text that parses back to the same double: a replay reads the controller's bits.
std::string D(double v) { return fmt::format("{}", v); }

std::string PoseCells(const Isometry3& X) {
  std::string s;
  for (int k = 0; k < 3; ++k) s += "," + D(X.translation()[k]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += "," + D(X.linear()(i, j));
  return s;
}

std::string PoseHeader(int grippers) {
  std::string s;
  for (int g = 0; g < grippers; ++g)
    for (const auto& c : PoseColumns(g)) s += "," + c;
  return s;
}

void Open(std::ofstream& f, const std::string& path) {
  f.open(path, std::ios::out | std::ios::trunc);
  if (!f) throw std::runtime_error(path + ": cannot write the recording file");
}

void Check(std::ofstream& f, const std::string& path) {
  f.flush();
  if (!f) throw std::runtime_error(path + ": write failed");
}

}  // namespace

RecordingWriter::RecordingWriter(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  for (const char* d : {kCloudDir, kTruthDir}) {
    fs::remove_all(fs::path(dir_) / d, ec);
    if (!ec) fs::create_directories(fs::path(dir_) / d, ec);
    if (ec) break;
  }
  if (ec) throw std::runtime_error(fmt::format("{}: cannot create the recording folder: {}", dir_, ec.message()));
}

void RecordingWriter::Begin(const Scenario& s, const ctrl::EpisodeInfo& info) {
  grippers_ = info.num_grippers;
  YAML::Emitter y;
  const auto& K = info.camera.K;
  const Isometry3& X = info.camera.X_WC;
  y << YAML::BeginMap;
  y << YAML::Key << "format" << YAML::Value << kFormat;
  y << YAML::Key << "version" << YAML::Value << kVersion;
  y << YAML::Key << "source" << YAML::Value
    << fmt::format("simulated: scenario {} seed {}, {}", s.name, s.seed, VersionString());
  y << YAML::Key << "dt" << YAML::Value << D(info.dt);
  y << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "width" << YAML::Value << K.width << YAML::Key << "height" << YAML::Value << K.height;
  for (const auto& [k, v] : {std::pair{"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}, {"near", K.near}, {"far", K.far}})
    y << YAML::Key << k << YAML::Value << D(v);
  y << YAML::Key << "translation" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int k = 0; k < 3; ++k) y << D(X.translation()[k]);
  y << YAML::EndSeq;
  y << YAML::Key << "rotation" << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) {
    y << YAML::Flow << YAML::BeginSeq;
    for (int j = 0; j < 3; ++j) y << D(X.linear()(i, j));
    y << YAML::EndSeq;
  }
  y << YAML::EndSeq << YAML::EndMap << YAML::EndMap;
  WriteFileAtomic(dir_ + "/" + kInfoFile, std::string(y.c_str()) + "\n");
  WriteFileAtomic(dir_ + "/" + kScenarioFile, ToYaml(s));

  PointCloud rest;
  rest.p_W = info.rest_cloud;
  WritePcd(dir_ + "/" + kRestCloudFile, rest);
  std::string region = "point\n";
  for (int j : info.region) region += std::to_string(j) + "\n";
  WriteFileAtomic(dir_ + "/" + kRegionFile, region);

  const std::string ev = dir_ + "/" + kEventsFile, fr = dir_ + "/" + kFramesFile;
  Open(events_, ev);
  events_ << "frame,event" << PoseHeader(grippers_) << "\n";
  Open(frames_, fr);
  frames_ << "frame,time_s,phase_time_s,phase,cloud,points,truth" << PoseHeader(grippers_) << "\n";
  Check(events_, ev);
  Check(frames_, fr);
}

void RecordingWriter::EventRow(std::uint64_t frame, const char* event, const std::vector<Isometry3>* X_WG) {
  events_ << frame << "," << event;
  for (int g = 0; g < grippers_; ++g)
    events_ << (X_WG ? PoseCells((*X_WG)[static_cast<size_t>(g)]) : std::string(12, ','));
  events_ << "\n";
  Check(events_, dir_ + "/" + kEventsFile);
}

void RecordingWriter::Grasp(std::uint64_t frame, const ctrl::Grasp& g) {
  EventRow(frame, g.regrasp ? kRegrasp : kGrasp, &g.X_WG);
}

void RecordingWriter::Event(std::uint64_t frame, const char* event) { EventRow(frame, event, nullptr); }

void RecordingWriter::Frame(std::uint64_t frame, const ctrl::Observation& obs, const Points* truth) {
  const long long k = static_cast<long long>(frame);
  std::string cloud, truth_file;
  const int n = obs.cloud ? obs.cloud->Size() : 0;
  if (n > 0) {
    cloud = FrameFile(kCloudDir, k);
    WritePcd(dir_ + "/" + cloud, *obs.cloud);
  }
  if (truth && truth->cols() > 0) {
    truth_file = FrameFile(kTruthDir, k);
    PointCloud t;
    t.p_W = *truth;
    WritePcd(dir_ + "/" + truth_file, t);
  }
  frames_ << k << "," << D(obs.time) << "," << D(obs.phase_time) << "," << obs.phase << "," << cloud << "," << n << ","
          << truth_file;
  for (const auto& X : obs.X_WG) frames_ << PoseCells(X);
  frames_ << "\n";
  Check(frames_, dir_ + "/" + kFramesFile);
}

}  // namespace sb::bench
