// `softbench track RECORDING`: a recording (docs/recordings.md) replayed through the arap
// controller's tracking, call for call as the episode runner made them (Begin, OnGrasp,
// Observe per frame, OnDesiredShape), so a recording of a simulated run reproduces the live
// tracked lattice bit for bit (tests/bench/test_recording.cpp).
#include "softbench/controller/jacobian_variants.h"
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include "controller_factories.h"
#include "episode_metrics.h"
#include "recording_format.h"
#include "softbench/arap/arap_controller.h"
#include "softbench/bench/commands.h"
#include "softbench/bench/pcd.h"
#include "softbench/bench/results_io.h"
#include "softbench/bench/scenario.h"

namespace sb::bench {

namespace {
namespace fs = std::filesystem;
using namespace recording;

// The files `track` writes (an earlier output is refused unless --force).
const std::vector<std::string> kTrackFiles = {"track.csv", "lattice.csv", "object.csv", "summary.json"};

[[noreturn]] void Bad(const std::string& where, const std::string& what) {
  throw std::invalid_argument(fmt::format("{}: {}", where, what));
}

// A CSV file without quoting (the recording's tables hold numbers, names and paths).
struct Csv {
  std::string path;
  std::map<std::string, size_t> column;
  std::vector<std::vector<std::string>> rows;
  bool Has(const std::string& c) const { return column.count(c) > 0; }
  size_t Col(const std::string& c) const {
    auto it = column.find(c);
    if (it == column.end()) Bad(path, fmt::format("no column '{}'", c));
    return it->second;
  }
  const std::string& Cell(size_t row, size_t col) const { return rows[row][col]; }
  // Line numbers in messages are 1-based with the header as line 1.
  double Number(size_t row, size_t col) const {
    const std::string& t = rows[row][col];
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v))
      Bad(fmt::format("{}:{}", path, row + 2), fmt::format("{} = '{}': expected a finite number", Name(col), t));
    return v;
  }
  long long Integer(size_t row, size_t col) const {
    const std::string& t = rows[row][col];
    char* end = nullptr;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (t.empty() || end != t.c_str() + t.size() || v < 0)
      Bad(fmt::format("{}:{}", path, row + 2), fmt::format("{} = '{}': expected an integer >= 0", Name(col), t));
    return v;
  }
  std::string Name(size_t col) const {
    for (const auto& [n, c] : column)
      if (c == col) return n;
    return "?";
  }
};

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

Csv ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) Bad(path, "cannot open (a recording needs it, docs/recordings.md)");
  Csv csv;
  csv.path = path;
  std::string line;
  if (!std::getline(in, line)) Bad(path, "empty file (expected a header line)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto header = Split(line);
  for (size_t i = 0; i < header.size(); ++i)
    if (!csv.column.emplace(header[i], i).second) Bad(path, fmt::format("duplicate column '{}'", header[i]));
  for (size_t n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    auto cells = Split(line);
    if (cells.size() != header.size())
      Bad(fmt::format("{}:{}", path, n), fmt::format("{} cells for {} columns", cells.size(), header.size()));
    csv.rows.push_back(std::move(cells));
  }
  return csv;
}

double YamlNumber(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n || !n.IsScalar()) Bad(file, fmt::format("{}: missing (expected a number)", key));
  char* end = nullptr;
  const std::string& t = n.Scalar();
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v))
    Bad(file, fmt::format("{} = {}: expected a finite number", key, t));
  return v;
}

// The 12 pose columns of every gripper of a table, located once.
struct PoseCols {
  std::vector<std::vector<size_t>> cols;  // per gripper: x y z r00 .. r22
  PoseCols(const Csv& csv, int grippers) {
    for (int g = 0; g < grippers; ++g) {
      std::vector<size_t> c;
      for (const auto& name : PoseColumns(g)) c.push_back(csv.Col(name));
      cols.push_back(std::move(c));
    }
  }
  std::vector<Isometry3> Poses(const Csv& csv, size_t row) const {
    std::vector<Isometry3> X(cols.size(), Isometry3::Identity());
    for (size_t g = 0; g < cols.size(); ++g) {
      for (int k = 0; k < 3; ++k) X[g].translation()[k] = csv.Number(row, cols[g][k]);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) X[g].linear()(i, j) = csv.Number(row, cols[g][3 + 3 * i + j]);
      if (!(X[g].linear().transpose() * X[g].linear() - Mat3::Identity()).isZero(1e-6))
        Bad(fmt::format("{}:{}", csv.path, row + 2), fmt::format("gripper {}: the rotation is not orthonormal", g));
    }
    return X;
  }
};

ctrl::CameraModel ReadCamera(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    Bad(file, fmt::format("cannot read: {}", e.msg));
  }
  if (!root.IsMap() || !root["format"] || root["format"].Scalar() != kFormat)
    Bad(file, fmt::format("format: expected '{}'", kFormat));
  if (!root["version"] || root["version"].Scalar() != std::to_string(kVersion))
    Bad(file, fmt::format("version = {}: this softbench reads version {}", root["version"] ? root["version"].Scalar() : "~",
                          kVersion));
  const YAML::Node c = root["camera"];
  if (!c || !c.IsMap()) Bad(file, "camera: missing (the camera model: intrinsics and pose X_WC)");
  ctrl::CameraModel cam;
  auto& K = cam.K;
  K.width = static_cast<int>(YamlNumber(c["width"], file, "camera.width"));
  K.height = static_cast<int>(YamlNumber(c["height"], file, "camera.height"));
  K.fx = YamlNumber(c["fx"], file, "camera.fx");
  K.fy = YamlNumber(c["fy"], file, "camera.fy");
  K.cx = YamlNumber(c["cx"], file, "camera.cx");
  K.cy = YamlNumber(c["cy"], file, "camera.cy");
  if (c["near"]) K.near = YamlNumber(c["near"], file, "camera.near");
  if (c["far"]) K.far = YamlNumber(c["far"], file, "camera.far");
  K.Validate(file + ": camera");
  const YAML::Node t = c["translation"], r = c["rotation"];
  if (!t || !t.IsSequence() || t.size() != 3) Bad(file, "camera.translation: expected [x, y, z] [m]");
  if (!r || !r.IsSequence() || r.size() != 3) Bad(file, "camera.rotation: expected 3 rows of 3 numbers (R_WC)");
  for (int k = 0; k < 3; ++k) cam.X_WC.translation()[k] = YamlNumber(t[k], file, fmt::format("camera.translation[{}]", k));
  for (int i = 0; i < 3; ++i) {
    if (!r[i].IsSequence() || r[i].size() != 3) Bad(file, fmt::format("camera.rotation[{}]: expected 3 numbers", i));
    for (int j = 0; j < 3; ++j)
      cam.X_WC.linear()(i, j) = YamlNumber(r[i][j], file, fmt::format("camera.rotation[{}][{}]", i, j));
  }
  if (!(cam.X_WC.linear().transpose() * cam.X_WC.linear() - Mat3::Identity()).isZero(1e-6))
    Bad(file, "camera.rotation: not orthonormal");
  return cam;
}

// A results table streamed to path.tmp and renamed when complete (large: one row per node or
// point per frame).
class Stream {
 public:
  Stream(std::string path, const std::string& header) : path_(std::move(path)), f_(path_ + ".tmp") {
    if (!f_) throw std::runtime_error(path_ + ": cannot write");
    f_ << header << "\n";
  }
  void Points3(long long frame, const Points& P) {
    for (Eigen::Index j = 0; j < P.cols(); ++j)
      f_ << frame << "," << j << "," << CsvTable::Cell(P(0, j)) << "," << CsvTable::Cell(P(1, j)) << ","
         << CsvTable::Cell(P(2, j)) << "\n";
  }
  void Close() {
    f_.close();
    if (!f_) throw std::runtime_error(path_ + ": write failed");
    fs::rename(path_ + ".tmp", path_);
  }

 private:
  std::string path_;
  std::ofstream f_;
};

}  // namespace

int TrackCommand(const TrackCommandOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  if (!PcdAvailable())
    throw std::invalid_argument("track: this softbench was built without PCL (SOFTBENCH_WITH_PCL=OFF) and reads no "
                                "PCD files; install libpcl-dev and reconfigure with -DSOFTBENCH_WITH_PCL=ON");
  const fs::path rec(o.recording);
  if (!fs::is_directory(rec)) Bad(o.recording, "not a recording folder (docs/recordings.md)");
  std::string out = o.out_dir;
  if (out.empty()) out = (rec.has_filename() ? rec : rec.parent_path()).string() + "-track";
  std::vector<std::string> old;
  for (const auto& f : kTrackFiles)
    if (fs::exists(fs::path(out) / f)) old.push_back(f);
  if (!old.empty() && !o.force)
    throw std::invalid_argument(fmt::format("--out {}: holds an earlier track output ({}); pass --force to replace it",
                                            out, fmt::join(old, ", ")));

  // The controller's settings: the scenario keys it is built from. The tracker runs without
  // the servo, so the simulator's Jacobian (which needs the engine) is not wanted here.
  Scenario s = LoadScenario((rec / kScenarioFile).string());
  if (servo::JacobianHas(s.servo.jacobian, servo::kRunnerProvided)) s.servo.jacobian = ServoSpec{}.jacobian;
  auto ctrl = MakeArapController(s);
  auto* arap = dynamic_cast<arap::ArapController*>(ctrl.get());
  const int grippers = static_cast<int>(s.grippers.size());

  ctrl::EpisodeInfo info;
  info.object_kind = s.object.kind;
  info.rest_cloud = ReadPcd((rec / kRestCloudFile).string()).p_W;
  if (info.rest_cloud.cols() == 0 || !info.rest_cloud.allFinite())
    Bad((rec / kRestCloudFile).string(), "the rest cloud p^u needs finite points");
  if (fs::exists(rec / kRegionFile)) {
    const Csv r = ReadCsv((rec / kRegionFile).string());
    const size_t c = r.Col("point");
    for (size_t i = 0; i < r.rows.size(); ++i) {
      const long long j = r.Integer(i, c);
      if (j >= info.rest_cloud.cols())
        Bad(fmt::format("{}:{}", r.path, i + 2), fmt::format("point = {}: rest_cloud has {} points", j, info.rest_cloud.cols()));
      info.region.push_back(static_cast<int>(j));
    }
  } else {
    for (int j = 0; j < info.rest_cloud.cols(); ++j) info.region.push_back(j);
  }
  info.camera = ReadCamera((rec / kInfoFile).string());
  info.num_grippers = grippers;
  for (const auto& g : s.grippers) info.gripper_names.push_back(g.name);
  {
    const YAML::Node root = YAML::LoadFile((rec / kInfoFile).string());
    info.dt = YamlNumber(root["dt"], (rec / kInfoFile).string(), "dt");
  }
  info.threshold = s.stop.threshold;
  info.seed = s.seed;

  const Csv events = ReadCsv((rec / kEventsFile).string());
  const Csv frames = ReadCsv((rec / kFramesFile).string());
  const PoseCols event_poses(events, grippers), frame_poses(frames, grippers);
  const size_t c_ev_frame = events.Col("frame"), c_event = events.Col("event");
  const size_t c_frame = frames.Col("frame"), c_time = frames.Col("time_s"), c_phase = frames.Col("phase"),
               c_cloud = frames.Col("cloud");
  const bool has_phase_time = frames.Has("phase_time_s"), has_truth = frames.Has("truth");

  ctrl->Begin(info);
  fs::create_directories(out);
  Stream lattice_csv(out + "/lattice.csv", "frame,node,x,y,z"), object_csv(out + "/object.csv", "frame,point,x,y,z");
  CsvTable track({"frame", "time_s", "phase", "status", "cloud_points", "matched_points", "estimate_rmse_m",
                  "tracking_rmse_m", "shape_rmse_m", "ms_tracking"});
  std::vector<double> tracking_rmse, ms;
  std::map<std::string, int> statuses;
  size_t next_event = 0;
  long long last_frame = -1;
  std::string last_phase;
  double phase_start = 0;
  Points truth, truth_star;
  bool have_star = false;
  PointCloud cloud;
  for (size_t row = 0; row < frames.rows.size(); ++row) {
    const long long k = frames.Integer(row, c_frame);
    if (k <= last_frame)
      Bad(fmt::format("{}:{}", frames.path, row + 2), fmt::format("frame = {}: frames must increase", k));
    last_frame = k;
    // The events before this frame, in file order.
    for (; next_event < events.rows.size() && events.Integer(next_event, c_ev_frame) <= k; ++next_event) {
      const std::string& e = events.Cell(next_event, c_event);
      if (e == kGrasp || e == kRegrasp) {
        ctrl::Grasp g;
        g.regrasp = e == kRegrasp;
        g.X_WG = event_poses.Poses(events, next_event);
        g.held.assign(static_cast<size_t>(grippers), {});  // the arap controller takes the nodes nearest each gripper
        ctrl->OnGrasp(g);
      } else if (e == kDesiredShape) {
        ctrl->OnDesiredShape();
        truth_star = truth;
        have_star = truth.cols() > 0;
      } else if (e != kServoStart) {  // servo_start: no servo runs here, the tracker does not see it
        Bad(fmt::format("{}:{}", events.path, next_event + 2),
            fmt::format("event = '{}': expected grasp, regrasp, desired_shape or servo_start", e));
      }
    }
    ctrl::Observation obs;
    obs.time = frames.Number(row, c_time);
    obs.phase = frames.Cell(row, c_phase);
    if (obs.phase != last_phase) last_phase = obs.phase, phase_start = obs.time - info.dt;
    obs.phase_time = has_phase_time ? frames.Number(row, frames.Col("phase_time_s")) : obs.time - phase_start;
    obs.X_WG = frame_poses.Poses(frames, row);
    const std::string& cf = frames.Cell(row, c_cloud);
    cloud = cf.empty() ? PointCloud{} : ReadPcd((rec / cf).string());
    obs.cloud = &cloud;
    const ctrl::Report rep = ctrl->Observe(obs);
    ++statuses[rep.status];
    const Points& p_c = arap->Tracking().ObjectShape();
    lattice_csv.Points3(k, arap->Tracking().LatticeShape());
    object_csv.Points3(k, p_c);

    double trk = NAN, shape = NAN, ms_tracking = NAN, cloud_points = NAN, matched = NAN;
    for (const auto& [n, v] : rep.diagnostics.values) {
      if (n == "ms_tracking") ms_tracking = v;
      if (n == "cloud_points") cloud_points = v;
      if (n == "matched_points") matched = v;
    }
    if (has_truth && !frames.Cell(row, frames.Col("truth")).empty()) {
      truth = ReadPcd((rec / frames.Cell(row, frames.Col("truth"))).string()).p_W;
      if (truth.cols() != p_c.cols())
        Bad(frames.Cell(row, frames.Col("truth")),
            fmt::format("{} true points for {} rest-cloud points", truth.cols(), p_c.cols()));
      trk = Rms(p_c, truth);
      tracking_rmse.push_back(trk);
      if (have_star) shape = Rms(truth, truth_star, &info.region);
    }
    if (std::isfinite(ms_tracking)) ms.push_back(ms_tracking);
    track.NewRow();
    track.Add(k), track.Add(obs.time), track.Add(obs.phase), track.Add(rep.status), track.Add(cloud_points);
    track.Add(matched), track.Add(rep.estimate), track.Add(trk), track.Add(shape), track.Add(ms_tracking);
  }
  lattice_csv.Close();
  object_csv.Close();
  track.Write(out + "/track.csv");

  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  nlohmann::json j;
  j["recording"] = fs::absolute(rec).lexically_normal().string();
  j["frames"] = frames.rows.size();
  j["lattice_nodes"] = arap->Tracking().LatticeShape().cols();
  j["object_points"] = info.rest_cloud.cols();
  j["ground_truth"] = !tracking_rmse.empty();
  j["tracking_rmse_m"] = {{"mean", Num(Mean(tracking_rmse))}, {"max", Num(Max(tracking_rmse))}};
  j["statuses"] = statuses;
  j["fps"] = {{"tracking", Num(1000.0 / Mean(ms))}, {"replay", Num(frames.rows.size() / wall)}};
  j["wall_seconds"] = wall;
  WriteFileAtomic(out + "/summary.json", DumpJson(j));
  std::cout << fmt::format("{}: {} frames tracked ({}), tracking RMSE mean {} mm; {}\n", o.recording,
                           frames.rows.size(), j["statuses"].dump(),
                           tracking_rmse.empty() ? std::string("- (no ground truth)")
                                                 : fmt::format("{:.2f}", 1e3 * Mean(tracking_rmse)),
                           out);
  return 0;
}

}  // namespace sb::bench
