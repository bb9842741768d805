#include "episode_runner.h"

#include <algorithm>
#include <cmath>
#include <iostream>

#include <fmt/format.h>

#include "episode_metrics.h"
#include "recording_format.h"
#include "sim_jacobian.h"
#include "softbench/arap/arap_controller.h"
#include "softbench/arap/arap_region.h"
#include "softbench/bench/controllers.h"
#include "softbench/bench/results_io.h"
#include "softbench/controller/jacobian_variants.h"
#include "softbench/servo/partition.h"

namespace sb::bench {

namespace {

double Ms(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// A path segment as one constant world twist per gripper.
std::vector<Twist> SegmentTwists(const PathSegment& seg, int grippers) {
  std::vector<Twist> t(grippers);
  for (int g = 0; g < grippers && g < static_cast<int>(seg.grippers.size()); ++g) {
    t[g].v = V(seg.grippers[g].translate) / seg.duration;
    t[g].w = V(seg.grippers[g].rotate) / seg.duration;
  }
  return t;
}

std::vector<bool> AllowedComponents(const std::string& mask) {
  if (mask == "translation") return {true, true, true, false, false, false};
  if (mask == "planar") return {true, true, false, false, false, true};
  return std::vector<bool>(6, true);
}

}  // namespace

EpisodeRunner::EpisodeRunner(const Scenario& s, std::string dir, EpisodeOptions eo,
                             std::unique_ptr<ctrl::Controller> controller)
    : s_(s),
      dir_(std::move(dir)),
      eo_(std::move(eo)),
      ctrl_(std::move(controller)),
      ctrl_name_(ctrl_ ? s.controller.name : "external"),
      steps_(static_cast<int>(s.grippers.size())),
      summary_(EmptySummary(s)) {}

std::string EpisodeRunner::Who() const { return fmt::format("controller '{}'", ctrl_name_); }

// Every call into a controller: its exceptions become status `error` naming it.
template <class F>
auto EpisodeRunner::Call(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const EpisodeError&) {
    throw;
  } catch (const std::exception& e) {
    // The first line goes to summary.json; the rest (e.g. a Python traceback) to stderr,
    // which is the episode's log.txt in suites and sweeps.
    const std::string w = e.what();
    const size_t nl = w.find('\n');
    if (nl != std::string::npos) std::cerr << Who() << ": " << w << "\n";
    throw EpisodeError("error", fmt::format("{}: {}", Who(), w.substr(0, nl)));
  }
}

nlohmann::json EpisodeRunner::Run() {
  try {
    Start();
    while (ServoFrame(nullptr)) {
    }
  } catch (const EpisodeError& e) {
    Fail(e.status, e.what());
  } catch (const std::invalid_argument&) {
    // The engine rejected the scenario (e.g. a gripper that grasps no node): a configuration
    // error for the caller (the CLI exits 2 naming the key), not an episode outcome. Controller
    // exceptions never get here: Call() turns them into EpisodeError.
    throw;
  } catch (const std::exception& e) {
    Fail("error", e.what());
  }
  return Finish();
}

void EpisodeRunner::Fail(const std::string& status, const std::string& message) { End(status, message); }

void EpisodeRunner::End(const std::string& status, const std::string& message) {
  if (ended_) return;
  ended_ = true;
  status_ = status;
  message_ = message;
}

void EpisodeRunner::Start() {
  t_start_ = Clock::now();
  Setup();
  DesiredPhase();
  InitialPhase();
  ServoStart();
}

// ---- set-up --------------------------------------------------------------------------
void EpisodeRunner::Setup() {
  scene_.emplace(s_);
  const Points& p_u = scene_->RestSamples();
  info_.object_kind = s_.object.kind;
  info_.rest_cloud = p_u;
  info_.camera.K = scene_->Intrinsics();
  info_.camera.X_WC = scene_->X_WC();
  info_.num_grippers = static_cast<int>(s_.grippers.size());
  for (const auto& g : s_.grippers) info_.gripper_names.push_back(g.name);
  info_.dt = scene_->FrameDt();
  info_.allowed = AllowedComponents(s_.servo.action_mask);
  info_.threshold = s_.stop.threshold;
  info_.seed = s_.seed;

  // The task's servoed region: the scenario's region on the scenario's lattice over p^u,
  // without the 8 nodes nearest each gripper; its points are the ones scored.
  lattice::LatticeOptions lo;
  lo.nodes = s_.lattice.nodes;
  lo.margin = s_.lattice.margin;
  lo.weights = s_.lattice.weights == "cotangent" ? lattice::EdgeWeights::kCotangent : lattice::EdgeWeights::kUniform;
  lo.prune_empty_cells = s_.lattice.prune_empty_cells;
  const lattice::LatticeModel ref = lattice::LatticeModel::Build(p_u, lo);
  const auto& r = s_.servo.region;
  const arap::RegionOptions ro{r.kind, r.axis, r.of, r.sections, r.nodes, r.half_axis, r.half_side};
  const auto gripped = servo::NearestNodes(ref.RestNodes(), scene_->GraspOrigins(false), 8);
  const auto servoed = servo::Without(arap::RegionNodes(ref, ro), gripped);
  if (servoed.empty()) throw EpisodeError("error", "servo.region selects no node outside the gripped ones");
  region_points_ = arap::PointsOfNodes(ref, servoed, r.kind == "full");
  info_.region = region_points_;

  if (!eo_.recording_dir.empty()) {
    recording_.emplace(eo_.recording_dir);
    recording_->Begin(s_, info_);
  }
  if (ctrl_) {
    if (auto* a = dynamic_cast<arap::ArapController*>(ctrl_.get()); a && servo::JacobianHas(s_.servo.jacobian, servo::kRunnerProvided)) {
      // The simulator's own Jacobian: finite differences on clones of the ground truth with
      // the model stiffness (sim_jacobian.h); privileged, read-only.
      const SimJacobianOptions jo = SimJacobianOptionsFor(s_.servo);
      a->SetJacobianFactory([this, jo](const lattice::LatticeModel& m, const servo::NodePartition& part) {
        auto sj = std::make_shared<SimJacobian>(m, part.servoed, scene_->Samples(), scene_->RestSamples(), jo);
        auto fn = [this, sj](const servo::JacobianInput&) { return sj->Compute(scene_->World()); };
        return servo::MakeFunctionJacobian("sim", fn);
      });
    }
    Call([&] { ctrl_->Begin(info_); });
  }
}

void EpisodeRunner::Grasp(bool regrasp) {
  ctrl::Grasp g;
  g.regrasp = regrasp;
  g.X_WG = scene_->GripperPoses();
  const Points& p_u = scene_->RestSamples();
  for (size_t i = 0; i < s_.grippers.size(); ++i) {
    const auto& gs = s_.grippers[i];
    const Vec3 o = g.X_WG[i].translation();
    std::vector<std::pair<double, int>> d;
    for (int j = 0; j < p_u.cols(); ++j) d.emplace_back((p_u.col(j) - o).norm(), j);
    std::vector<int> held;
    if (gs.k_nearest > 0) {
      const size_t k = std::min<size_t>(gs.k_nearest, d.size());
      std::partial_sort(d.begin(), d.begin() + k, d.end());
      for (size_t q = 0; q < k; ++q) held.push_back(d[q].second);
      std::sort(held.begin(), held.end());
    } else {
      for (const auto& [dist, j] : d)
        if (dist <= gs.radius) held.push_back(j);
    }
    g.held.push_back(std::move(held));
  }
  lost_frames_ = 0;
  if (recording_) recording_->Grasp(frame_, g);
  if (ctrl_) Call([&] { ctrl_->OnGrasp(g); });
}

// ---- one frame: sim -> render -> controller -> metrics ---------------------------------
void EpisodeRunner::Frame(const std::vector<Twist>& twists, StepRow* row) {
  // The servo loop checks the cap itself (to keep its summary); other phases end here.
  if (!in_servo_ && TimedOut()) throw EpisodeError("timeout", TimeoutMessage());
  if (eo_.interrupted && eo_.interrupted())
    throw EpisodeError("interrupted", fmt::format("interrupted at t = {:.2f} s (simulated)", time_));
  const SceneFrame f = scene_->Step(twists, frame_++);
  row->ms_sim = f.ms_sim;
  row->sim_status = sim::ToString(f.step.status);
  if (f.step.status == sim::SimStatus::kDiverged)
    throw EpisodeError("diverged", "simulation diverged: " + f.step.message);
  time_ += scene_->FrameDt();
  phase_time_ += scene_->FrameDt();
  row->time = time_;
  row->twists = twists;
  for (const auto& tw : twists) {
    row->v_max = std::max(row->v_max, tw.v.norm());
    row->w_max = std::max(row->w_max, tw.w.norm());
  }
  row->ms_render = f.ms_render;
  row->X_WG = f.X_WG;

  const bool seen = f.capture.status == render::RenderStatus::kOk && f.capture.num_points > 0;
  last_obs_.time = time_;
  last_obs_.phase_time = phase_time_;
  last_obs_.phase = row->phase;
  last_obs_.cloud = seen ? &scene_->Camera().cloud() : &no_points_;
  const auto& depth = scene_->Camera().depth();
  last_obs_.depth = {depth.width, depth.height, depth.z.empty() ? nullptr : depth.z.data()};
  last_obs_.X_WG = f.X_WG;
  truth_ = scene_->Truth();
  if (recording_) recording_->Frame(frame_ - 1, last_obs_, &truth_);
  if (ctrl_) {
    const auto t0 = Clock::now();
    ctrl::Report rep = Call([&] { return ctrl_->Observe(last_obs_); });
    row->ms_observe = Ms(t0, Clock::now());
    observe_ms_.push_back(row->ms_observe);
    row->controller_status = rep.status;
    row->estimate_rmse = rep.estimate;
    last_estimate_ = rep.estimate;
    for (auto& v : rep.diagnostics.values) row->diagnostics.values.push_back(std::move(v));
    for (auto& v : rep.diagnostics.labels) row->diagnostics.labels.push_back(std::move(v));
    if (rep.lost) {
      ++lost_frames_;
      lost_reason_ = rep.reason;
    } else {
      lost_frames_ = 0;
    }
    if (lost_frames_ > 15) throw EpisodeError("tracking_lost", "tracking lost for 15 frames: " + lost_reason_);
  }

  if (ctrl_)
    if (const Points* est = Call([&] { return ctrl_->ObjectEstimate(); }); est && est->cols() == truth_.cols()) {
      row->tracking_rmse = Rms(*est, truth_);
      tracking_rmse_.push_back(row->tracking_rmse);
    }
  if (have_star_) row->shape_rmse = Rms(truth_, truth_star_, &region_points_);
  if (eo_.on_frame) eo_.on_frame({row->phase, static_cast<int>(frame_), time_, row->shape_rmse});
  for (const auto& [n, v] : row->diagnostics.values) {
    auto it = std::find_if(diag_values_.begin(), diag_values_.end(), [&](const auto& p) { return p.first == n; });
    if (it == diag_values_.end()) it = diag_values_.insert(diag_values_.end(), {n, {}});
    if (std::isfinite(v)) it->second.push_back(v);
  }
}

void EpisodeRunner::Hold(double seconds, const std::string& phase) {
  phase_time_ = 0;
  const int n = static_cast<int>(std::lround(seconds / scene_->FrameDt()));
  for (int i = 0; i < n; ++i) {
    StepRow r;
    r.phase = phase;
    Frame(std::vector<Twist>(s_.grippers.size()), &r);
    steps_.Add(std::move(r));
  }
}

void EpisodeRunner::RunPath(const PathSpec& p, const std::string& phase) {
  phase_time_ = 0;
  for (const auto& seg : p.segments) {
    const auto tw = SegmentTwists(seg, static_cast<int>(s_.grippers.size()));
    const int n = std::max(1, static_cast<int>(std::lround(seg.duration / scene_->FrameDt())));
    for (int i = 0; i < n; ++i) {
      StepRow r;
      r.phase = phase;
      Frame(tw, &r);
      steps_.Add(std::move(r));
    }
  }
  Hold(p.settle, phase + "_settle");
}

// ---- phases ----------------------------------------------------------------------------
void EpisodeRunner::DesiredPhase() {
  Grasp(false);
  Hold(0.5, "grasp");
  RunPath(s_.desired_path, "desired");
  if (recording_) recording_->Event(frame_, recording::kDesiredShape);
  if (ctrl_) Call([&] { ctrl_->OnDesiredShape(); });
  truth_star_ = scene_->Truth();
  have_star_ = true;
  if (eo_.figures) fig_.desired = Snapshot();
}

void EpisodeRunner::InitialPhase() {
  if (s_.initial_path.from == "rest") {
    bool regrasp = false;
    for (const auto& g : s_.grippers) regrasp = regrasp || g.regrasp.has_value();
    scene_->NewWorld(regrasp);
    Grasp(true);
    Hold(0.5, "regrasp");
  }
  RunPath(s_.initial_path, "initial");
}

void EpisodeRunner::ServoStart() {
  if (recording_) recording_->Event(frame_, recording::kServoStart);
  if (ctrl_) Call([&] { ctrl_->OnServoStart(); });
  in_servo_ = true;
  phase_time_ = 0;
  if (eo_.figures) fig_.initial = Snapshot();
  max_steps_ = s_.MaxServoSteps();
  t_servo0_ = time_;
  servo_steps_ = 0;
  End("stalled", fmt::format("servo-phase cap reached ({} steps)", max_steps_));
  ended_ = false;  // the default outcome, should nothing else end the episode
}

std::vector<Twist> EpisodeRunner::CheckedTwists(const ctrl::Action& a) const {
  if (a.twists.size() != s_.grippers.size())
    throw EpisodeError("error", fmt::format("{}: returned {} twists for {} grippers", Who(), a.twists.size(),
                                            s_.grippers.size()));
  std::vector<Twist> t = a.twists;
  for (size_t g = 0; g < t.size(); ++g) {
    if (!t[g].IsFinite())
      throw EpisodeError("error", fmt::format("{}: non-finite twist for gripper {} ({})", Who(), g, s_.grippers[g].name));
    // The task's action mask: forbidden components never reach the grippers.
    for (int k = 0; k < 3; ++k) {
      if (!info_.allowed[k]) t[g].v[k] = 0;
      if (!info_.allowed[3 + k]) t[g].w[k] = 0;
    }
  }
  return t;
}

bool EpisodeRunner::ServoFrame(const std::vector<Twist>* external) {
  if (ended_) return false;
  if (servo_steps_ >= max_steps_) {
    ended_ = true;
    return false;
  }
  // Scoring: the ground truth decides. The controller's estimate is recorded beside it.
  const double t = time_ - t_servo0_;
  const double est = last_estimate_;
  const double shape = Rms(truth_, truth_star_, &region_points_);
  const double thr = s_.stop.threshold;
  if (servo_steps_ == 0) initial_estimate_ = est, initial_shape_ = shape;
  last_estimate_scored_ = est, last_shape_ = shape;
  if (TimedOut()) {
    End("timeout", TimeoutMessage());
    return false;
  }
  if (shape < thr) {
    if (!std::isfinite(first_crossing_)) {
      first_crossing_ = t;
      summary_["time_to_threshold_s"] = t;
      summary_["steps_to_threshold"] = servo_steps_;
    }
    if (!std::isfinite(band_start_)) band_start_ = t;
  } else {
    band_start_ = NAN;
  }
  // Sustained: below the threshold over stop.hold (the frames in between all below).
  if (std::isfinite(band_start_) && t - band_start_ >= s_.stop.hold - 1e-9) {
    summary_["time_to_converged_s"] = band_start_;
    End("converged", stopped_reason_.empty() ? "" : "controller stopped: " + stopped_reason_);
    return false;
  }
  if (shape > s_.stop.diverge_factor * initial_shape_ && shape > 2 * thr) {
    End("diverged", fmt::format("true shape RMSE {:.1f} mm > {} x initial", shape * 1e3, s_.stop.diverge_factor));
    return false;
  }
  // After the controller stopped, the grippers hold still for stop.hold: converged if the
  // truth settles below the threshold for that long, else stalled.
  if (stopped_ && t - stopped_at_ >= s_.stop.hold - 1e-9 && !std::isfinite(band_start_)) {
    End("stalled", fmt::format("controller stopped: {}; true shape RMSE {:.1f} mm after {} s still", stopped_reason_,
                               shape * 1e3, s_.stop.hold));
    return false;
  }
  if (eo_.servo_probe && !stopped_) Probe();  // before the timed part: a probe's cost is not servo cost
  StepRow row;
  row.phase = stopped_ ? "servo_hold" : "servo";
  std::vector<Twist> twists(s_.grippers.size());
  if (external) {
    ctrl::Action a;
    a.twists = *external;
    twists = CheckedTwists(a);
  } else if (!stopped_) {
    const auto t0 = Clock::now();
    ctrl::Action a = Call([&] { return ctrl_->Act(t); });
    row.ms_act = Ms(t0, Clock::now());
    act_ms_.push_back(row.ms_act);
    twists = CheckedTwists(a);
    row.diagnostics = std::move(a.diagnostics);
    if (a.done) {
      stopped_ = true;
      stopped_at_ = t;
      stopped_reason_ = a.reason.empty() ? "done" : a.reason;
      summary_["controller_stop"] = {{"time_s", t}, {"reason", stopped_reason_}};
      twists.assign(s_.grippers.size(), Twist{});
      row.phase = "servo_hold";
    }
  }
  Frame(twists, &row);
  if (eo_.verbose)
    std::cerr << fmt::format("t {:.2f} true {:.1f} mm estimate {:.1f} mm\n", time_, 1e3 * row.shape_rmse,
                             1e3 * row.estimate_rmse);
  steps_.Add(std::move(row));
  ++servo_steps_;
  return true;
}

double EpisodeRunner::LastShapeRmse() const { return have_star_ ? Rms(truth_, truth_star_, &region_points_) : NAN; }

void EpisodeRunner::Probe() {
  const auto* a = dynamic_cast<const arap::ArapController*>(ctrl_.get());
  if (!a) throw EpisodeError("error", "the Jacobian study probes the arap controller; this episode runs " + Who());
  ServoProbeContext pc;
  pc.step = servo_steps_, pc.time = time_ - t_servo0_, pc.scenario = &s_, pc.model = &a->Model();
  pc.partition = &a->Partition();
  pc.s = &a->Tracking().LatticeShape(), pc.R = &a->Tracking().NodeRotations(), pc.target = a->Target();
  pc.X_WG = scene_->GripperPoses(), pc.world = &scene_->World(), pc.samples = &scene_->Samples();
  pc.p_u = &scene_->RestSamples();
  eo_.servo_probe(pc);
}

// ---- caps and figures --------------------------------------------------------------------
bool EpisodeRunner::TimedOut() const {
  return eo_.max_wall_seconds > 0 &&
         std::chrono::duration<double>(Clock::now() - t_start_).count() > eo_.max_wall_seconds;
}
std::string EpisodeRunner::TimeoutMessage() const {
  return fmt::format("wall-time cap of {} s exceeded at t = {:.2f} s (simulated)", eo_.max_wall_seconds, time_);
}

ShapeSnapshot EpisodeRunner::Snapshot() const {
  ShapeSnapshot sn;
  sn.surface_W = scene_->World().SurfaceMesh();
  sn.X_WG = scene_->GripperPoses();
  if (ctrl_) sn.lattice_W = ctrl_->Draw().nodes;
  return sn;
}

void EpisodeRunner::WriteFigures() {
  summary_["figures"] = nlohmann::json::array();
  if (!eo_.figures || dir_.empty()) return;
  // An episode that stopped mid-servo (timeout, divergence) still gets its final figure.
  if (fig_.initial && !fig_.final && scene_) {
    try {
      fig_.final = Snapshot();
    } catch (const std::exception&) {
    }
  }
  if (ctrl_) {
    try {
      fig_.lattice_edges = ctrl_->Draw().edges;
    } catch (const std::exception&) {
    }
  }
  fig_.eye_W = V(s_.camera.eye), fig_.target_W = V(s_.camera.target), fig_.up_W = V(s_.camera.up);
  fig_.table = s_.table.enabled;
  // Objects on a table deform in its plane (T1.x): keep the camera's view; others from 30°.
  fig_.elevation_deg = s_.table.enabled ? 0.0 : 30.0;
  fig_.table_height = s_.table.height;
  fig_.title = fmt::format("{} seed {}{}", s_.name, s_.seed, ctrl_name_ == "arap" ? "" : " (" + ctrl_name_ + ")");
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

nlohmann::json EpisodeRunner::Finish() {
  ended_ = true;
  if (in_servo_ && eo_.figures && !fig_.final && scene_) {
    try {
      fig_.final = Snapshot();
    } catch (const std::exception&) {
    }
  }
  summary_["status"] = status_;
  summary_["message"] = message_;
  summary_["controller"] = ctrl_name_;
  summary_["threshold_m"] = s_.stop.threshold;
  summary_["hold_s"] = s_.stop.hold;
  summary_["privileged"] =
      (ctrl_ && FindController(ctrl_name_).privileged) || servo::JacobianHas(s_.servo.jacobian, servo::kPrivileged);
  if (in_servo_) {
    summary_["steps"] = servo_steps_;
    summary_["estimate_rmse_m"] = {{"initial", Num(initial_estimate_)}, {"final", Num(last_estimate_scored_)}};
    summary_["shape_rmse_m"] = {{"initial", Num(initial_shape_)}, {"final", Num(last_shape_)}};
    summary_["servo_seconds"] = time_ - t_servo0_;
  }
  summary_["tracking_rmse_m"] = {{"mean", Num(Mean(tracking_rmse_))}, {"max", Num(Max(tracking_rmse_))}};
  const double tm = Mean(observe_ms_), sm = Mean(act_ms_);
  summary_["fps"] = {{"tracking", Num(1000.0 / tm)}, {"servoing", Num(1000.0 / sm)}, {"total", Num(1000.0 / (tm + sm))}};
  nlohmann::json diag = nlohmann::json::object();
  for (const auto& [n, v] : diag_values_) {
    double lo = NAN;
    for (double x : v) lo = std::isfinite(lo) ? std::min(lo, x) : x;
    diag[n] = {{"mean", Num(Mean(v))}, {"min", Num(lo)}};
  }
  if (diag.contains("jacobian_sigma_min")) summary_["jacobian_sigma_min"] = diag["jacobian_sigma_min"];
  summary_["object_points"] = scene_ ? scene_->RestSamples().cols() : 0;
  summary_["scored_points"] = region_points_.size();
  // Nodes of the controller's model as it draws it (arap: its lattice); 0 = none.
  summary_["lattice_nodes"] = 0;
  if (ctrl_) try {
      summary_["lattice_nodes"] = ctrl_->Draw().nodes.cols();
    } catch (const std::exception&) {
    }
  summary_["wall_seconds"] = std::chrono::duration<double>(Clock::now() - t_start_).count();
  if (!dir_.empty()) {
    try {
      steps_.Write(dir_ + "/steps.csv");
    } catch (const std::exception& e) {
      std::cerr << "warning: " << e.what() << "\n";
    }
    WriteFigures();
    WriteFileAtomic(dir_ + "/summary.json", DumpJson(summary_));
    if (eo_.plots) RunPlotScript("episode", dir_);
  }
  return summary_;
}

}  // namespace sb::bench
