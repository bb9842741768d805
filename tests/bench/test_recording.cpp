// Recordings (docs/recordings.md): PCD files round-trip the controller's doubles exactly;
// an episode recorded with --save-clouds and replayed by `softbench track` gives the live
// tracked lattice bit for bit; a recording with one frame's cloud moved does not (the
// negative control: the comparison can fail).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "controller_factories.h"
#include "softbench/arap/arap_controller.h"
#include "softbench/bench/commands.h"
#include "softbench/bench/episode.h"
#include "softbench/bench/pcd.h"
#include "softbench/bench/scenario.h"
#include "softbench/render/export.h"

using namespace sb;
using namespace sb::bench;
namespace fs = std::filesystem;

namespace {

fs::path Scratch(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("softbench-recording-" + tag + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::vector<std::string>> ReadCsv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string c;
    std::istringstream is(line);
    while (std::getline(is, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

size_t Column(const std::vector<std::vector<std::string>>& t, const std::string& name) {
  for (size_t i = 0; i < t.at(0).size(); ++i)
    if (t[0][i] == name) return i;
  FAIL("no column " << name);
  return 0;
}

// lattice.csv of `softbench track`: frame -> 3×nl nodes.
std::map<long long, Points> ReadLattices(const fs::path& p) {
  const auto t = ReadCsv(p);
  std::map<long long, std::vector<Vec3>> cols;
  for (size_t r = 1; r < t.size(); ++r)
    cols[std::stoll(t[r][0])].push_back({std::stod(t[r][2]), std::stod(t[r][3]), std::stod(t[r][4])});
  std::map<long long, Points> out;
  for (const auto& [k, v] : cols) {
    Points P(3, static_cast<Eigen::Index>(v.size()));
    for (size_t j = 0; j < v.size(); ++j) P.col(static_cast<Eigen::Index>(j)) = v[j];
    out[k] = P;
  }
  return out;
}

// The arap controller, keeping its tracked lattice after every Observe (the live reference).
struct Capture : ctrl::Controller {
  std::unique_ptr<ctrl::Controller> inner;
  std::shared_ptr<std::vector<Points>> lattices = std::make_shared<std::vector<Points>>();
  explicit Capture(std::unique_ptr<ctrl::Controller> c) : inner(std::move(c)) {}
  const arap::ArapController& Arap() const { return dynamic_cast<const arap::ArapController&>(*inner); }
  void Begin(const ctrl::EpisodeInfo& i) override { inner->Begin(i); }
  void OnGrasp(const ctrl::Grasp& g) override { inner->OnGrasp(g); }
  ctrl::Report Observe(const ctrl::Observation& f) override {
    ctrl::Report r = inner->Observe(f);
    lattices->push_back(Arap().Tracking().LatticeShape());
    return r;
  }
  void OnDesiredShape() override { inner->OnDesiredShape(); }
  void OnServoStart() override { inner->OnServoStart(); }
  ctrl::Action Act(double t) override { return inner->Act(t); }
  const Points* ObjectEstimate() const override { return inner->ObjectEstimate(); }
  ctrl::Drawing Draw() const override { return inner->Draw(); }
};

double MaxDiff(const Points& a, const Points& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace

TEST_CASE("PCD files round-trip doubles exactly and read float32 clouds", "[recording]") {
  const fs::path d = Scratch("pcd");
  PointCloud c;
  c.p_W = Points::Random(3, 257) * 0.7;
  c.p_W(0, 3) = 1.0 / 3.0;  // not a float
  for (auto enc : {PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const std::string p = (d / "c.pcd").string();
    WritePcd(p, c, enc);
    const PointCloud r = ReadPcd(p);
    REQUIRE(r.Size() == c.Size());
    CHECK(r.height == 0);
    CHECK((r.p_W.array() == c.p_W.array()).all());  // bit-identical
  }
  // Organised with invalid pixels: width × height and the NaN kept.
  PointCloud o;
  o.width = 4, o.height = 3;
  o.p_W = Points::Random(3, 12);
  o.p_W.col(5).setConstant(std::numeric_limits<double>::quiet_NaN());
  WritePcd((d / "o.pcd").string(), o);
  const PointCloud ro = ReadPcd((d / "o.pcd").string());
  CHECK(ro.width == 4);
  CHECK(ro.height == 3);
  CHECK(std::isnan(ro.p_W(1, 5)));
  CHECK(ro.p_W.col(6) == o.p_W.col(6));
  // A float32 PCD as other tools (and SaveCloudPcd) write it: the floats, widened.
  render::SaveCloudPcd((d / "f.pcd").string(), c);
  const PointCloud rf = ReadPcd((d / "f.pcd").string());
  REQUIRE(rf.Size() == c.Size());
  CHECK(rf.p_W(0, 3) == static_cast<double>(static_cast<float>(1.0 / 3.0)));
  CHECK(rf.p_W(0, 3) != c.p_W(0, 3));
  // An ascii PCD with an extra field.
  {
    std::ofstream f(d / "a.pcd");
    f << "VERSION .7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0.5 -1 2 7\n0.25 0.125 3 9\n";
  }
  const PointCloud ra = ReadPcd((d / "a.pcd").string());
  REQUIRE(ra.Size() == 2);
  CHECK(ra.p_W.col(1) == Vec3(0.25, 0.125, 3));
  CHECK_THROWS_WITH(ReadPcd((d / "missing.pcd").string()), Catch::Contains("missing.pcd"));
  CHECK_THROWS_WITH(WritePcd((d / "e.pcd").string(), PointCloud{}), Catch::Contains("0 points"));
  fs::remove_all(d);
}

namespace {

// Runs `scenario` with `sets` live (the arap controller, lattices captured) into d/run with a
// recording, replays the recording into d/track, and checks the replay against the live run:
// every node of every frame equal, and the ground-truth columns equal cell for cell. Returns
// the live lattices.
std::shared_ptr<std::vector<Points>> RecordAndReplay(const std::string& scenario, const std::vector<std::string>& sets,
                                                     const fs::path& d) {
  std::vector<Override> ov;
  for (const auto& x : sets) ov.push_back(ParseOverride(x));
  const Scenario s = LoadScenario(std::string(SOFTBENCH_ASSETS_DIR) + "/scenarios/" + scenario + ".yaml", ov);
  auto cap = std::make_unique<Capture>(MakeArapController(s));
  const auto live = cap->lattices;
  EpisodeOptions eo;
  eo.plots = false, eo.figures = false;
  eo.recording_dir = (d / "run" / "recording").string();
  const nlohmann::json summary = RunEpisode(s, (d / "run").string(), eo, std::move(cap));
  REQUIRE(summary["status"] != "error");

  TrackCommandOptions to;
  to.recording = eo.recording_dir;
  to.out_dir = (d / "track").string();
  REQUIRE(TrackCommand(to) == 0);
  const auto replay = ReadLattices(d / "track" / "lattice.csv");
  REQUIRE(replay.size() == live->size());
  size_t equal = 0;
  for (const auto& [k, P] : replay) {
    REQUIRE(P.cols() == (*live)[static_cast<size_t>(k)].cols());
    equal += (P.array() == (*live)[static_cast<size_t>(k)].array()).all();
  }
  CHECK(equal == live->size());

  // The ground-truth metrics equal the live ones cell for cell (both written shortest round-trip).
  const auto steps = ReadCsv(d / "run" / "steps.csv"), track = ReadCsv(d / "track" / "track.csv");
  REQUIRE(steps.size() == track.size());
  for (const char* col : {"tracking_rmse_m", "shape_rmse_m", "estimate_rmse_m"}) {
    const size_t cs = Column(steps, col), ct = Column(track, col);
    size_t same = 0, filled = 0;
    for (size_t r = 1; r < steps.size(); ++r) same += steps[r][cs] == track[r][ct], filled += !track[r][ct].empty();
    INFO(col);
    CHECK(same == steps.size() - 1);
    CHECK(filled > 0);
  }
  return live;
}

}  // namespace

TEST_CASE("a recorded episode replays to the live tracked lattice, bit for bit", "[recording]") {
  // T2.1 at the ci suite's settings, cut to 2 s of servoing (285 frames).
  const fs::path d = Scratch("replay");
  const auto live =
      RecordAndReplay("T2.1", {"stop.duration=2", "object.surface_samples=600", "sim.dt=0.016666666666666666"}, d);
  REQUIRE(live->size() > 200);
  CHECK(MaxDiff(live->front(), live->back()) > 0.01);  // the sheet moved: the equality is not of a still lattice

  // Negative control: frame k's cloud moved by 2 mm along x. Frames before k still equal, frame
  // k's lattice moves (so the comparison above can fail).
  const long long k = 150;
  fs::copy(d / "run" / "recording", d / "perturbed", fs::copy_options::recursive);
  const std::string cloud = (d / "perturbed" / "clouds" / "000150.pcd").string();
  PointCloud c = ReadPcd(cloud);
  c.p_W.row(0).array() += 0.002;
  WritePcd(cloud, c);
  TrackCommandOptions to;
  to.recording = (d / "perturbed").string();
  to.out_dir = (d / "track-perturbed").string();
  REQUIRE(TrackCommand(to) == 0);
  const auto bad = ReadLattices(d / "track-perturbed" / "lattice.csv");
  REQUIRE(bad.size() == live->size());
  for (long long j = 0; j < k; ++j) REQUIRE(MaxDiff(bad.at(j), (*live)[static_cast<size_t>(j)]) == 0.0);
  CHECK(MaxDiff(bad.at(k), (*live)[static_cast<size_t>(k)]) > 1e-4);

  // A second replay into the same folder is refused unless --force.
  CHECK_THROWS_WITH(TrackCommand(to), Catch::Contains("--force"));
  to.force = true;
  CHECK(TrackCommand(to) == 0);
  fs::remove_all(d);
}

TEST_CASE("a recording with a regrasp replays exactly", "[recording]") {
  // T2.4 grasps a fresh sheet at other points for the initial phase: two grasp events.
  const fs::path d = Scratch("regrasp");
  RecordAndReplay("T2.4",
                  {"stop.duration=1", "object.surface_samples=300", "sim.dt=0.016666666666666666",
                   "desired_path.segments.0.duration=1", "initial_path.segments.0.duration=1"},
                  d);
  const auto events = ReadCsv(d / "run" / "recording" / "events.csv");
  std::vector<std::string> names;
  for (size_t r = 1; r < events.size(); ++r) names.push_back(events[r][1]);
  CHECK(names == std::vector<std::string>{"grasp", "desired_shape", "regrasp", "servo_start"});
  fs::remove_all(d);
}
