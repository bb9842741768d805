// The episode runner (paper §VI-A). Ground truth (engine) reaches only the metrics; the
// controller side (tracker, servo) sees the camera cloud, the gripper poses and p^u.
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>

#include <fmt/format.h>

#include "softbench/bench/episode.h"
#include "softbench/bench/figures.h"
#include "softbench/bench/results_io.h"
#include "sim_jacobian.h"
#include "softbench/common/camera.h"
#include "softbench/lattice/lattice.h"
#include "softbench/render/depth_camera.h"
#include "softbench/render/primitives.h"
#include "softbench/servo/partition.h"
#include "softbench/servo/planner.h"
#include "softbench/servo/servo.h"
#include "softbench/sim/object_mesh.h"
#include "softbench/sim/world.h"
#include "softbench/tracking/tracker.h"

namespace sb::bench {

bool EpisodesAvailable() { return true; }

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

Vec3 V(const Vec3d& a) { return Vec3(a[0], a[1], a[2]); }
Vec3d A(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

Mat3 Rpy(const Vec3d& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Vec3::UnitZ()) * Eigen::AngleAxisd(rpy[1], Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy[0], Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 BoxCentre(const Points& P) {
  const Aabb b = BoundingBox(P);
  return 0.5 * (b.min + b.max);
}

// The engine spec of the scenario's object: kind defaults, then every explicit field.
// Placement: the rest bounding-box centre goes to object.position, rotated by rpy about it.
sim::ObjectSpec MakeObjectSpec(const ObjectSpec& o, Vec3* centre_W) {
  sim::ObjectSpec spec = sim::DefaultSpec(sim::ParseObjectKind(o.kind));
  for (int i = 0; i < 3; ++i) {
    if (o.size[i] > 0) spec.size[i] = o.size[i];
    if (o.resolution[i] > 0) spec.nodes[i] = o.resolution[i];
  }
  auto& m = spec.material;
  if (o.stiffness.youngs_modulus > 0) m.youngs_modulus = o.stiffness.youngs_modulus;
  if (o.stiffness.poisson > 0) m.poisson_ratio = o.stiffness.poisson;
  if (o.stiffness.stretch > 0) m.stretch_stiffness = o.stiffness.stretch;
  if (o.stiffness.bending >= 0) m.bend_stiffness = o.stiffness.bending;
  if (o.density > 0) m.density = o.density;
  if (o.mass > 0) m.total_mass = o.mass;
  if (o.mass_damping >= 0) m.mass_damping = o.mass_damping;
  const Vec3 c = BoxCentre(sim::BuildObjectMesh(spec).rest_nodes_W);
  const Vec3 target = o.position ? V(*o.position) : c;
  Isometry3 place = Isometry3::Identity();
  place.linear() = Rpy(o.rpy);
  place.translation() = target - place.linear() * c;
  spec.X_WO = place * spec.X_WO;
  *centre_W = target;
  return spec;
}

// Fills every "engine default" sentinel with the value actually used, so the resolved YAML
// states the real stiffness, size and placement.
void ResolveEngineDefaults(Scenario* s) {
  Vec3 c;
  const sim::ObjectSpec spec = MakeObjectSpec(s->object, &c);
  auto& o = s->object;
  for (int i = 0; i < 3; ++i) {
    o.size[i] = spec.size[i];
    o.resolution[i] = spec.nodes[i];
  }
  const auto& m = spec.material;
  o.stiffness.youngs_modulus = m.youngs_modulus;
  o.stiffness.poisson = m.poisson_ratio;
  o.stiffness.stretch = m.stretch_stiffness;
  o.stiffness.bending = m.bend_stiffness;
  o.density = m.density;
  o.mass = m.total_mass;
  o.mass_damping = m.mass_damping;
  o.position = A(c);
  if (s->sim.dt <= 0) s->sim.dt = sim::WorldOptions{}.dt;
  // Auto: the sim Jacobian costs 1 + 12·m settles, so it is reused for 20 frames (2/3 s).
  if (s->servo.jacobian_every == 0) s->servo.jacobian_every = s->servo.jacobian == "sim" ? 20 : 1;
}

struct Twists {
  std::vector<Twist> v;
};

// A path segment as one constant world twist per gripper.
std::vector<Twist> SegmentTwists(const PathSegment& seg, int grippers) {
  std::vector<Twist> t(grippers);
  for (int g = 0; g < grippers && g < static_cast<int>(seg.grippers.size()); ++g) {
    t[g].v = V(seg.grippers[g].translate) / seg.duration;
    t[g].w = V(seg.grippers[g].rotate) / seg.duration;
  }
  return t;
}

struct Row {
  double time = 0;
  std::string phase;
  double lattice_rmse = NAN, shape_rmse = NAN, tracking_rmse = NAN;
  int target_index = 0;
  double v_max = 0, w_max = 0;
  std::string track_status, servo_status, sim_status;
  double sigma_min = NAN;
  int cloud_points = 0, matched_points = 0;
  double ms_sim = 0, ms_render = 0, ms_filter = 0, ms_visibility = 0, ms_icp = 0, ms_corr = 0, ms_arap = 0,
         ms_track = 0, ms_jacobian = NAN, ms_control = NAN;
};

CsvTable MakeStepsTable() {
  return CsvTable({"time_s", "phase", "lattice_rmse_m", "shape_rmse_m", "tracking_rmse_m", "target_index",
                   "gripper_v_max_mps", "gripper_w_max_radps", "track_status", "servo_status", "sim_status",
                   "jacobian_sigma_min", "cloud_points", "matched_points", "ms_sim", "ms_render", "ms_filter",
                   "ms_visibility", "ms_icp", "ms_correspondences", "ms_arap", "ms_tracking", "ms_jacobian",
                   "ms_control"});
}

void AddRow(CsvTable* t, const Row& r) {
  t->NewRow();
  t->Add(r.time);
  t->Add(r.phase);
  t->Add(r.lattice_rmse);
  t->Add(r.shape_rmse);
  t->Add(r.tracking_rmse);
  t->Add(r.target_index);
  t->Add(r.v_max);
  t->Add(r.w_max);
  t->Add(r.track_status);
  t->Add(r.servo_status);
  t->Add(r.sim_status);
  t->Add(r.sigma_min);
  t->Add(r.cloud_points);
  t->Add(r.matched_points);
  t->Add(r.ms_sim);
  t->Add(r.ms_render);
  t->Add(r.ms_filter);
  t->Add(r.ms_visibility);
  t->Add(r.ms_icp);
  t->Add(r.ms_corr);
  t->Add(r.ms_arap);
  t->Add(r.ms_track);
  t->Add(r.ms_jacobian);
  t->Add(r.ms_control);
}

double Rms(const Points& a, const Points& b, const std::vector<int>* cols = nullptr) {
  double s = 0;
  int n = 0;
  if (cols) {
    for (int j : *cols) s += (a.col(j) - b.col(j)).squaredNorm(), ++n;
  } else {
    s = (a - b).colwise().squaredNorm().sum();
    n = static_cast<int>(a.cols());
  }
  return n ? std::sqrt(s / n) : NAN;
}

std::vector<int> Intersect(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> out;
  for (int x : a)
    if (std::find(b.begin(), b.end(), x) != b.end()) out.push_back(x);
  return out;
}

struct EpisodeError : std::runtime_error {
  std::string status;
  EpisodeError(std::string st, const std::string& msg) : std::runtime_error(msg), status(std::move(st)) {}
};

// Everything one episode owns.
class Runner {
 public:
  Runner(const Scenario& s, const std::string& dir, const EpisodeOptions& eo)
      : s_(s), dir_(dir), eo_(eo), steps_(MakeStepsTable()), summary_(EmptySummary(s)) {}

  nlohmann::json Run() {
    const auto t0 = Clock::now();
    t_start_ = t0;
    try {
      Setup();
      DesiredPhase();
      InitialPhase();
      ServoPhase();
    } catch (const EpisodeError& e) {
      summary_["status"] = e.status;
      summary_["message"] = e.what();
    } catch (const std::exception& e) {
      summary_["status"] = "error";
      summary_["message"] = e.what();
    }
    summary_["wall_seconds"] = std::chrono::duration<double>(Clock::now() - t0).count();
    Finish();
    return summary_;
  }

 private:
  // ---- set-up ----------------------------------------------------------------------
  void Setup() {
    spec_ = MakeObjectSpec(s_.object, &centre_W_);
    wopt_.dt = s_.sim.dt;
    wopt_.gravity_W = Vec3(0, 0, -s_.sim.gravity);
    wopt_.table.enabled = s_.table.enabled;
    wopt_.table.height = s_.table.height;
    wopt_.table.friction = s_.table.friction;
    frame_dt_ = 1.0 / s_.sim.control_rate;
    NewWorld(false);

    sim::SurfaceSampleOptions so;
    so.count = s_.object.surface_samples;
    so.seed = s_.seed;
    if (s_.object.surface_facing == "up") so.facing_W = Vec3::UnitZ();
    samples_ = world_->SampleRestSurface(so);
    p_u_ = world_->Evaluate(samples_);  // rest surface samples (before any step): p^u

    lattice::LatticeOptions lo;
    lo.nodes = s_.lattice.nodes;
    lo.margin = s_.lattice.margin;
    lo.weights = s_.lattice.weights == "cotangent" ? lattice::EdgeWeights::kCotangent : lattice::EdgeWeights::kUniform;
    lo.prune_empty_cells = s_.lattice.prune_empty_cells;
    model_.emplace(lattice::LatticeModel::Build(p_u_, lo));
    tracking::TrackerOptions to;
    // Linear objects: the surface data leave the slide along the axis unobservable, and one
    // match-then-fit round per frame (the paper) lets the lattice stretch in the middle and
    // compress at the ends while the Bullet rope stays inextensible (T1.2 seed 3, ci settings:
    // tracked segment lengths 0.8-1.12 x rest, 12 mm tracking RMSE, 11.7 mm of it tangential;
    // the servo then chased the slip and stalled at 46 mm true RMSE). Re-matching from the
    // deformed shape (3 rounds) halved the slip there and the episode converged (8.0 mm true,
    // 94 % reduction); other objects keep the paper's single round.
    // They also take a stiffer ARAP prior (scenario tracking.weights = auto: Γ = 1, λ = 2,
    // tracking::LinearObjectFit() in tracker.h): the paper's Γ = 0.1 let the tracked lattice
    // drift in the modes the thin rope's surface barely observes, so s* and the servoed
    // lattice disagreed where the true shapes agreed (T1.3 seed 3: lattice 11.6 mm at true
    // 2.7 mm, stalled; Γ 1 λ 2: converged, tracking RMSE mean 7.1 -> 3.6 mm).
    const bool linear = s_.object.kind == "rope" || s_.object.kind == "string";
    if (linear) to.correspondence_rounds = eo_.linear_correspondence_rounds;
    const std::string& w = s_.tracking.weights;
    if (w == "linear" || (w == "auto" && linear)) to.fit = tracking::LinearObjectFit();
    else if (w == "camera") to.fit = tracking::LatticeFitOptions::CameraTuned();  // "paper": the defaults
    tracker_.emplace(*model_, to, Isometry3::Identity());

    // Camera: D435 noise scaled by noise.scale.
    render::DepthCameraConfig cc;
    const auto& I = s_.camera.intrinsics;
    cc.K.width = I.width, cc.K.height = I.height, cc.K.fx = I.fx, cc.K.fy = I.fy, cc.K.cx = I.cx, cc.K.cy = I.cy;
    cc.K.near = I.near, cc.K.far = I.far;
    cc.K.Validate("camera.intrinsics");
    if (s_.camera.noise.enabled) {
      cc.noise = render::NoiseOptions::ForStream(cc.K);
      cc.noise.subpixel_rms *= s_.camera.noise.scale;
      cc.noise.dropout = s_.camera.noise.dropout;
    } else {
      cc.noise = render::NoiseOptions::Off();
    }
    cc.seed = s_.seed;
    cc.keep_ids = {1};  // the object's pixels: segmentation as in the paper's setup
    camera_.emplace(cc);
    X_WC_ = LookAt(V(s_.camera.eye), V(s_.camera.target), V(s_.camera.up));
    view_.K = cc.K;
    view_.X_WC = X_WC_;
    gripper_box_ = render::MakeBox(Vec3(0.02, 0.02, 0.02));
    table_mesh_ = render::MakePlane(2.0, 2.0);
  }

  // A fresh world at rest, grasped with the desired (false) or initial-phase (true) points.
  void NewWorld(bool regrasp) {
    world_ = std::make_unique<sim::SimWorld>(spec_, wopt_);
    const Mat3 R_WO = Rpy(s_.object.rpy);  // object axes in W (engine default frames are axis-aligned)
    for (const auto& g : s_.grippers) {
      sim::GripperSpec gs;
      gs.name = g.name;
      const Vec3d p = regrasp && g.regrasp ? *g.regrasp : g.grasp;
      gs.X_WG.translation() = centre_W_ + R_WO * V(p);
      if (g.k_nearest > 0)
        gs.grasp.k_nearest = g.k_nearest;
      else
        gs.grasp.radius = g.radius;
      world_->AddGripper(gs);
    }
  }

  std::vector<Isometry3> GripperPoses() const {
    std::vector<Isometry3> X;
    for (int g = 0; g < world_->NumGrippers(); ++g) X.push_back(world_->GripperPose(g));
    return X;
  }

  // Tracker reset to the rest lattice; the 8 nearest lattice nodes of each gripper become known.
  void StartTracking() {
    tracker_->Reset(model_->RestNodes());
    std::vector<Vec3> origins;
    for (const auto& X : GripperPoses()) origins.push_back(X.translation());
    gripped_ = servo::NearestNodes(model_->RestNodes(), origins, 8);
    const auto X = GripperPoses();
    for (size_t g = 0; g < gripped_.size(); ++g) tracker_->SetKnownNodes(static_cast<int>(g), gripped_[g], X[g]);
    lost_frames_ = 0;
  }

  // ---- one frame: sim -> render -> track -------------------------------------------
  void Frame(const std::vector<Twist>& twists, Row* row) {
    // The servo loop checks the cap itself (to keep its summary); other phases end here.
    if (!in_servo_ && TimedOut()) throw EpisodeError("timeout", TimeoutMessage());
    if (eo_.interrupted && eo_.interrupted())
      throw EpisodeError("interrupted", fmt::format("interrupted at t = {:.2f} s (simulated)", time_));
    auto t = Clock::now();
    world_->SetAllGripperTwists(twists);
    sim::StepResult sr = s_.sim.mode == "quasi_static" ? world_->Command(twists, frame_dt_) : world_->Advance(frame_dt_);
    auto t1 = Clock::now();
    row->ms_sim = Ms(t, t1);
    row->sim_status = sim::ToString(sr.status);
    if (sr.status == sim::SimStatus::kDiverged) throw EpisodeError("diverged", "simulation diverged: " + sr.message);
    time_ += frame_dt_;
    row->time = time_;
    for (const auto& tw : twists) {
      row->v_max = std::max(row->v_max, tw.v.norm());
      row->w_max = std::max(row->w_max, tw.w.norm());
    }

    // Render the object (id 1), the grippers as occluders, the table.
    const TriangleMesh surf = world_->SurfaceMesh();
    std::vector<render::MeshInstance> scene;
    scene.push_back({&surf, Isometry3::Identity(), 1});
    const auto X = GripperPoses();
    for (size_t g = 0; g < X.size(); ++g) scene.push_back({&gripper_box_, X[g], static_cast<std::uint16_t>(10 + g)});
    Isometry3 X_WT = Isometry3::Identity();
    X_WT.translation().z() = s_.table.height - 0.001;
    if (s_.table.enabled) scene.push_back({&table_mesh_, X_WT, 100});
    const render::CaptureResult cr = camera_->Capture(X_WC_, scene, frame_++);
    auto t2 = Clock::now();
    row->ms_render = Ms(t1, t2);

    std::vector<tracking::GripperPose> gp;
    for (size_t g = 0; g < X.size(); ++g) gp.push_back({static_cast<int>(g), X[g]});
    if (cr.status != render::RenderStatus::kOk || cr.num_points == 0) {
      row->track_status = "no_points";
      lost_reason_ = "the camera saw no object pixel";
      ++lost_frames_;
    } else {
      const tracking::TrackResult tr = tracker_->Track(camera_->cloud(), X_WC_.translation(), gp, &view_);
      row->track_status = tracking::ToString(tr.status);
      row->cloud_points = tr.cloud_points;
      row->matched_points = tr.matched_points;
      row->ms_filter = tr.ms.filter;
      row->ms_visibility = tr.ms.visibility;
      row->ms_icp = tr.ms.icp;
      row->ms_corr = tr.ms.correspondences;
      row->ms_arap = tr.ms.deformation;
      row->ms_track = tr.ms.total;
      track_ms_.push_back(tr.ms.total);
      if (tr.status == tracking::TrackStatus::kTrackingLost || tr.status == tracking::TrackStatus::kSolveFailed) {
        ++lost_frames_;
        lost_reason_ = tr.reason;
      }
      else
        lost_frames_ = 0;
    }
    if (lost_frames_ > 15) throw EpisodeError("tracking_lost", "tracking lost for 15 frames: " + lost_reason_);

    truth_ = world_->Evaluate(samples_);
    const double trk = Rms(tracker_->ObjectShape(), truth_);
    row->tracking_rmse = trk;
    tracking_rmse_.push_back(trk);
    if (s_star_) {
      row->lattice_rmse = servo::LatticeRmse(tracker_->LatticeShape(), *s_star_, servoed_);
      row->shape_rmse = Rms(truth_, truth_star_, &region_points_);
    }
    if (eo_.on_frame) eo_.on_frame({row->phase, static_cast<int>(frame_), time_, row->shape_rmse});
  }

  void Hold(double seconds, const std::string& phase) {
    const int n = static_cast<int>(std::lround(seconds / frame_dt_));
    for (int i = 0; i < n; ++i) {
      Row r;
      r.phase = phase;
      Frame(std::vector<Twist>(s_.grippers.size()), &r);
      AddRow(&steps_, r);
    }
  }

  // Runs a path; calls at(t_along_path) after each frame (for planner snapshots).
  template <class F>
  void RunPath(const PathSpec& p, const std::string& phase, F&& at) {
    double t = 0;
    for (const auto& seg : p.segments) {
      const auto tw = SegmentTwists(seg, static_cast<int>(s_.grippers.size()));
      const int n = std::max(1, static_cast<int>(std::lround(seg.duration / frame_dt_)));
      for (int i = 0; i < n; ++i) {
        Row r;
        r.phase = phase;
        Frame(tw, &r);
        AddRow(&steps_, r);
        t += frame_dt_;
        at(t);
      }
    }
    Hold(p.settle, phase + "_settle");
  }

  // ---- phases ----------------------------------------------------------------------
  void DesiredPhase() {
    StartTracking();
    Hold(0.5, "grasp");
    RunPath(s_.desired_path, "desired", [](double) {});
    s_star_ = tracker_->LatticeShape();
    truth_star_ = world_->Evaluate(samples_);
    if (eo_.figures) fig_.desired = Snapshot();
    MakeRegion();
  }

  // ---- caps and figures --------------------------------------------------------------
  bool TimedOut() const {
    return eo_.max_wall_seconds > 0 &&
           std::chrono::duration<double>(Clock::now() - t_start_).count() > eo_.max_wall_seconds;
  }
  std::string TimeoutMessage() const {
    return fmt::format("wall-time cap of {} s exceeded at t = {:.2f} s (simulated)", eo_.max_wall_seconds, time_);
  }
  ShapeSnapshot Snapshot() const {
    ShapeSnapshot sn;
    sn.surface_W = world_->SurfaceMesh();
    sn.X_WG = GripperPoses();
    sn.lattice_W = tracker_->LatticeShape();
    return sn;
  }
  void WriteFigures() {
    summary_["figures"] = nlohmann::json::array();
    if (!eo_.figures) return;
    // An episode that stopped mid-servo (timeout, divergence) still gets its final figure.
    if (fig_.initial && !fig_.final && world_) {
      try {
        fig_.final = Snapshot();
      } catch (const std::exception&) {
      }
    }
    if (model_) fig_.lattice_edges = GraphEdges(model_->NeighbourOffsets(), model_->NeighbourIndices());
    fig_.eye_W = V(s_.camera.eye), fig_.target_W = V(s_.camera.target), fig_.up_W = V(s_.camera.up);
    fig_.table = s_.table.enabled;
    // Objects on a table deform in its plane (T1.x): keep the camera's view; others from 30°.
    fig_.elevation_deg = s_.table.enabled ? 0.0 : 30.0;
    fig_.table_height = s_.table.height;
    fig_.title = fmt::format("{} seed {}", s_.name, s_.seed);
    fig_.final_caption = FinalCaption(summary_);
    std::vector<std::string> files;
    const std::string warn = WriteShapeFigures(dir_, fig_, &files);
    summary_["figures"] = files;
    if (!warn.empty()) {
      std::cerr << "warning: " << warn << "\n";
      std::string m = summary_.value("message", std::string());
      summary_["message"] = m.empty() ? warn : m + "; " + warn;
    }
  }

  void InitialPhase() {
    if (s_.initial_path.from == "rest") {
      bool regrasp = false;
      for (const auto& g : s_.grippers) regrasp = regrasp || g.regrasp.has_value();
      NewWorld(regrasp);
      StartTracking();
      Hold(0.5, "regrasp");
    }
    std::vector<double> wanted = s_.planner.targets;
    std::sort(wanted.begin(), wanted.end());
    size_t next = 0;
    RunPath(s_.initial_path, "initial", [&](double t) {
      while (next < wanted.size() && t + 1e-9 >= wanted[next]) {
        snapshots_.push_back(tracker_->LatticeShape());
        ++next;
      }
    });
    while (snapshots_.size() < wanted.size()) snapshots_.push_back(tracker_->LatticeShape());
  }

  void MakeRegion() {
    const RegionSpec& r = s_.servo.region;
    std::vector<int> nodes;
    const int nl = model_->NumNodes();
    if (r.kind == "full") {
      for (int i = 0; i < nl; ++i) nodes.push_back(i);
    } else if (r.kind == "sections") {
      nodes = servo::NodesInSections(*model_, r.axis, r.of, r.sections);
    } else if (r.kind == "quarter") {
      const int other = r.axis == 0 ? 1 : 0;
      nodes = Intersect(servo::NodesInSections(*model_, r.axis, 2, {1}), servo::NodesInSections(*model_, other, 2, {1}));
    } else if (r.kind == "outer_surface") {
      nodes = servo::OuterSurfaceNodes(*model_);
    } else {
      nodes = r.nodes;
    }
    if (r.half_axis >= 0)
      nodes = Intersect(nodes, servo::NodesInSections(*model_, r.half_axis, 2, {r.half_side < 0 ? 1 : 2}));
    servoed_ = servo::Without(nodes, gripped_);
    if (servoed_.empty()) throw EpisodeError("error", "servo.region selects no node outside the gripped ones");
    // Object points of the region: those whose dominant binding node is servoed (or all, for full).
    std::vector<char> is_servoed(nl, 0);
    for (int i : servoed_) is_servoed[i] = 1;
    region_points_.clear();
    const auto& B = model_->Bindings();
    for (int j = 0; j < static_cast<int>(B.size()); ++j) {
      int k;
      B[j].bary.maxCoeff(&k);
      if (r.kind == "full" || is_servoed[B[j].nodes[k]]) region_points_.push_back(j);
    }
    if (region_points_.empty())
      for (int j = 0; j < static_cast<int>(B.size()); ++j) region_points_.push_back(j);
  }

  void ServoPhase() {
    servo::ServoOptions so;
    so.jacobian = s_.servo.jacobian;
    so.control.gain = s_.servo.gain;
    so.control.ramp_time = s_.servo.ramp;
    so.control.damping = s_.servo.damping;
    so.control.max_linear_speed = s_.servo.max_linear_speed;
    so.control.max_angular_speed = s_.servo.max_angular_speed;
    so.control.mask = servo::ActionMaskFromString(s_.servo.action_mask);
    so.converged_rmse = s_.stop.threshold;
    so.stall_window = s_.stop.stall_window;
    so.stall_min_progress = s_.stop.stall_ratio;
    so.jacobian_every = std::max(1, s_.servo.jacobian_every);
    so.jacobian_options = ControlLoopJacobianOptions();  // numeric: ARAP-SS style, see sim_jacobian.h
    // Gripped nodes for the servo: the tracker's known nodes of the current grasp.
    std::vector<Vec3> origins;
    for (const auto& X : GripperPoses()) origins.push_back(X.translation());
    servo::NodePartition part = servo::MakePartition(*model_, gripped_, servo::Without(servoed_, gripped_));
    servo::ShapeServo servo = MakeServo(part, so);

    std::vector<Points> targets(snapshots_.rbegin(), snapshots_.rend());
    targets.push_back(*s_star_);
    servo::PlannerOptions po;
    po.switch_rmse = s_.planner.switch_threshold;
    if (s_.planner.mode == "auto") {
      po.max_step_angle = 0.5;
      po.unwrap_on_stall = true;
    }
    const bool use_planner = s_.planner.mode != "none";
    std::optional<servo::TargetPlanner> planner;
    if (use_planner) planner.emplace(*model_, targets, servoed_, po);

    in_servo_ = true;
    if (eo_.figures) fig_.initial = Snapshot();
    const int max_steps = s_.MaxServoSteps();
    const double t_servo0 = time_;
    double initial_lattice = NAN, initial_shape = NAN;
    std::vector<Twist> twists(s_.grippers.size());
    const Points* target = &*s_star_;
    int target_index = 0;
    bool at_final = !use_planner;
    std::string status = "stalled";
    std::string message = fmt::format("servo-phase cap reached ({} steps)", max_steps);
    int steps = 0;
    double last_lattice = NAN, last_shape = NAN;
    for (; steps < max_steps; ++steps) {
      const double lat_final = servo::LatticeRmse(tracker_->LatticeShape(), *s_star_, servoed_);
      const double shape = Rms(truth_, truth_star_, &region_points_);
      if (steps == 0) initial_lattice = lat_final, initial_shape = shape;
      last_lattice = lat_final, last_shape = shape;
      if (TimedOut()) {
        status = "timeout";
        message = TimeoutMessage();
        break;
      }
      if (lat_final < s_.stop.threshold) {
        status = "converged";
        message.clear();
        summary_["time_to_threshold_s"] = time_ - t_servo0;
        summary_["steps_to_threshold"] = steps;
        break;
      }
      if (lat_final > s_.stop.diverge_factor * initial_lattice && lat_final > 2 * s_.stop.threshold) {
        status = "diverged";
        message = fmt::format("lattice RMSE {:.1f} mm > {} x initial", lat_final * 1e3, s_.stop.diverge_factor);
        break;
      }
      if (eo_.servo_probe) {  // before the timed part: a probe's cost is not servo cost
        ServoProbeContext pc;
        pc.step = steps, pc.time = time_ - t_servo0, pc.scenario = &s_, pc.model = &*model_, pc.partition = &part;
        pc.s = &tracker_->LatticeShape(), pc.R = &tracker_->NodeRotations(), pc.target = target;
        pc.X_WG = GripperPoses(), pc.world = world_.get(), pc.samples = &samples_, pc.p_u = &p_u_;
        eo_.servo_probe(pc);
      }
      Row row;
      row.phase = "servo";
      const auto t0 = Clock::now();
      bool stalled_before = false;
      if (planner) {
        const servo::PlannerUpdate u = planner->Update(tracker_->LatticeShape(), last_servo_stalled_);
        target = u.target;
        target_index = u.index;
        at_final = u.is_final;
        if (u.switched) servo.Reset();
        stalled_before = last_servo_stalled_ && !u.switched;
      }
      servo::ServoInput in;
      in.s = &tracker_->LatticeShape();
      in.R = &tracker_->NodeRotations();
      in.X_WG = GripperPoses();
      in.target = target;
      in.time = time_ - t_servo0;
      const servo::ServoResult res = servo.Step(in);
      const auto t1 = Clock::now();
      row.ms_jacobian = res.jacobian_ms;
      row.ms_control = std::max(0.0, Ms(t0, t1) - res.jacobian_ms);
      servo_ms_.push_back(Ms(t0, t1));
      row.servo_status = servo::ToString(res.status);
      row.sigma_min = res.sigma_min;
      row.target_index = target_index;
      if (std::isfinite(res.sigma_min)) sigma_.push_back(res.sigma_min);
      last_servo_stalled_ = res.status == servo::ServoStatus::kStalled;
      if (res.status == servo::ServoStatus::kNonFinite) {
        status = "error";
        message = "servo: non-finite input";
        break;
      }
      if (res.status == servo::ServoStatus::kStalled && at_final && !planner) {
        status = "stalled";
        message = fmt::format("no progress over {} s at lattice RMSE {:.1f} mm", s_.stop.stall_window, lat_final * 1e3);
        break;
      }
      if (stalled_before && at_final) {
        status = "stalled";
        message = fmt::format("stalled at the final target, lattice RMSE {:.1f} mm", lat_final * 1e3);
        break;
      }
      twists = res.twists;
      Frame(twists, &row);
      AddRow(&steps_, row);
      if (eo_.verbose) {
        std::string tw;
        for (const auto& t : twists)
          tw += fmt::format(" | v {:+.3f} {:+.3f} {:+.3f} w {:+.3f} {:+.3f} {:+.3f}", t.v.x(), t.v.y(), t.v.z(), t.w.x(),
                            t.w.y(), t.w.z());
        std::cerr << fmt::format("t {:.2f} {} trk {:.1f} mm{}\n", time_, res.Report(), 1e3 * row.tracking_rmse, tw);
      }
    }
    summary_["status"] = status;
    summary_["message"] = message;
    summary_["steps"] = steps;
    summary_["lattice_rmse_m"] = {{"initial", Num(initial_lattice)}, {"final", Num(last_lattice)}};
    summary_["shape_rmse_m"] = {{"initial", Num(initial_shape)}, {"final", Num(last_shape)}};
    summary_["servo_seconds"] = time_ - t_servo0;
    summary_["servoed_nodes"] = servoed_.size();
    if (eo_.figures) fig_.final = Snapshot();
  }

  // The controller; for `sim` its Jacobian is finite differences on clones of world_ with
  // the model stiffness (sim_jacobian.h); the world is read, never stepped, by the provider.
  servo::ShapeServo MakeServo(const servo::NodePartition& part, const servo::ServoOptions& so) {
    if (s_.servo.jacobian != "sim") return servo::ShapeServo(*model_, part, so);
    SimJacobianOptions jo;
    jo.stiffness_scale = s_.servo.sim_stiffness_scale;
    auto sj = std::make_shared<SimJacobian>(*model_, part.servoed, samples_, p_u_, jo);
    auto fn = [this, sj](const servo::JacobianInput&) { return sj->Compute(*world_); };
    return servo::ShapeServo(*model_, part, so, servo::MakeFunctionJacobian("sim", fn));
  }

  void Finish() {
    auto mean = [](const std::vector<double>& v) {
      double s = 0;
      for (double x : v) s += x;
      return v.empty() ? NAN : s / v.size();
    };
    double tmax = NAN;
    for (double x : tracking_rmse_) tmax = std::isfinite(tmax) ? std::max(tmax, x) : x;
    summary_["tracking_rmse_m"] = {{"mean", Num(mean(tracking_rmse_))}, {"max", Num(tmax)}};
    const double tm = mean(track_ms_), sm = mean(servo_ms_);
    summary_["fps"] = {{"tracking", Num(1000.0 / tm)}, {"servoing", Num(1000.0 / sm)}, {"total", Num(1000.0 / (tm + sm))}};
    double smin = NAN;
    for (double x : sigma_) smin = std::isfinite(smin) ? std::min(smin, x) : x;
    summary_["jacobian_sigma_min"] = {{"mean", Num(mean(sigma_))}, {"min", Num(smin)}};
    summary_["object_points"] = p_u_.cols();
    summary_["lattice_nodes"] = model_ ? model_->NumNodes() : 0;
    try {
      steps_.Write(dir_ + "/steps.csv");
    } catch (const std::exception& e) {
      std::cerr << "warning: " << e.what() << "\n";
    }
    WriteFigures();
    WriteFileAtomic(dir_ + "/summary.json", DumpJson(summary_));
    if (eo_.plots) RunPlotScript("episode", dir_);
  }

  Scenario s_;
  std::string dir_;
  EpisodeOptions eo_;
  CsvTable steps_;
  nlohmann::json summary_;

  sim::ObjectSpec spec_;
  sim::WorldOptions wopt_;
  Vec3 centre_W_ = Vec3::Zero();
  std::unique_ptr<sim::SimWorld> world_;
  std::vector<sim::SurfaceSample> samples_;
  Points p_u_, truth_, truth_star_;
  std::optional<lattice::LatticeModel> model_;
  std::optional<tracking::Tracker> tracker_;
  std::optional<render::DepthCamera> camera_;
  tracking::CameraView view_;
  Isometry3 X_WC_ = Isometry3::Identity();
  TriangleMesh gripper_box_, table_mesh_;
  double frame_dt_ = 1.0 / 30, time_ = 0;
  std::uint64_t frame_ = 0;
  int lost_frames_ = 0;
  std::string lost_reason_;
  bool last_servo_stalled_ = false;
  bool in_servo_ = false;
  Clock::time_point t_start_ = Clock::now();
  ShapeFigureInputs fig_;
  std::vector<std::vector<int>> gripped_;
  std::vector<int> servoed_, region_points_;
  std::optional<Points> s_star_;
  std::vector<Points> snapshots_;
  std::vector<double> tracking_rmse_, track_ms_, servo_ms_, sigma_;
};

}  // namespace

nlohmann::json RunEpisode(const Scenario& scenario, const std::string& dir, const EpisodeOptions& options) {
  if (options.linear_correspondence_rounds < 1)
    throw std::invalid_argument(fmt::format("linear_correspondence_rounds = {}: must be >= 1",
                                            options.linear_correspondence_rounds));
  if (!(options.max_wall_seconds >= 0))
    throw std::invalid_argument(fmt::format("max_wall_seconds = {}: must be >= 0 (0 = no cap)", options.max_wall_seconds));
  Scenario s = scenario;
  ResolveEngineDefaults(&s);  // throws std::invalid_argument for a bad object spec
  s.Validate(s.name + " (resolved)");  // rules that need the engine's sizes (grasp points on the object)
  WriteEpisodeHeader(s, dir);
  Runner r(s, dir, options);
  return r.Run();
}

}  // namespace sb::bench
