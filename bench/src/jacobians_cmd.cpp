// `softbench jacobians`: every Jacobian variant on the same tracked states of one episode
// (see jacobians.h for the metrics and files).
#include "softbench/bench/jacobians.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "softbench/bench/catalogue.h"
#include "softbench/bench/episode.h"
#include "softbench/bench/results_io.h"
#include "softbench/bench/scenario.h"

#if SOFTBENCH_HAVE_EPISODES
#include "sim_jacobian.h"
#include "softbench/servo/control.h"
#include "softbench/servo/partition.h"
#endif

namespace sb::bench {

void ParseFrameSpec(const std::string& text, int* every, std::vector<int>* list) {
  *every = 0;
  list->clear();
  auto bad = [&](const std::string& why) { throw std::invalid_argument("--frames = " + text + ": " + why); };
  if (text.empty()) bad("expected N (every N-th servo frame) or a list a,b,c");
  std::stringstream ss(text);
  std::string tok;
  std::vector<int> v;
  while (std::getline(ss, tok, ',')) {
    if (tok.empty()) continue;
    size_t pos = 0;
    int x = 0;
    try {
      x = std::stoi(tok, &pos);
    } catch (const std::exception&) {
      bad("'" + tok + "' is not an integer");
    }
    if (pos != tok.size() || x < 0) bad("'" + tok + "' must be an integer >= 0");
    v.push_back(x);
  }
  if (v.empty()) bad("no frame given");
  if (text.find(',') == std::string::npos) {
    if (v[0] < 1) bad("N must be >= 1");
    *every = v[0];
  } else {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    *list = v;
  }
}

#if SOFTBENCH_HAVE_EPISODES
namespace {

const std::vector<std::string>& VariantNames() {
  static const std::vector<std::string> v = {"paper", "exact", "numeric", "laplacian", "diminishing-rigidity", "sim"};
  return v;
}

double RelErr(const Eigen::MatrixXd& J, const Eigen::MatrixXd& ref) {
  if (J.size() == 0 || ref.size() == 0 || J.rows() != ref.rows() || J.cols() != ref.cols()) return NAN;
  const double n = ref.norm();
  return n > 0 ? (J - ref).norm() / n : NAN;
}
double Cos(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const double d = a.norm() * b.norm();
  return d > 0 ? a.dot(b) / d : NAN;
}
double Mean(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n ? s / n : NAN;
}
double Median(std::vector<double> v) { return FiniteMedian(std::move(v)); }

void WriteMtx(const std::string& path, const Eigen::MatrixXd& J) {
  std::string t = fmt::format("%%MatrixMarket matrix array real general\n% J_sp: 3 n_s x 6 m, column-major\n{} {}\n",
                              J.rows(), J.cols());
  for (int c = 0; c < J.cols(); ++c)
    for (int r = 0; r < J.rows(); ++r) t += fmt::format("{:.17g}\n", std::isfinite(J(r, c)) ? J(r, c) : 0.0);
  WriteFileAtomic(path, t);
}

const char* kMetrics[] = {"rel_err_vs_numeric", "rel_err_vs_sim", "mean_cos_vs_numeric", "mean_cos_vs_sim",
                          "sigma_min", "sigma_max", "ms"};

// The probe: evaluates every variant at the selected servo frames.
class Comparison {
 public:
  Comparison(int every, std::vector<int> list, int twists, bool dump, std::string dir, unsigned seed)
      : every_(every), list_(std::move(list)), K_(twists), dump_(dump), dir_(std::move(dir)), rng_(seed) {}

  void operator()(const ServoProbeContext& c) {
    if (every_ > 0 ? c.step % every_ != 0 : !std::binary_search(list_.begin(), list_.end(), c.step)) return;
    const auto& part = *c.partition;
    const int m = part.NumGrippers();
    if (providers_.empty()) {
      // The reference "numeric": the control loop's 6 m gripper DOFs, but a step and solver
      // tolerance that make it a reference (the loop's {60 it, 1e-7} stops short: measured
      // 0.5 relative error vs exact on T2.1, status not_converged).
      servo::JacobianOptions jo = ControlLoopJacobianOptions();
      jo.numeric.step = 1e-4;
      jo.numeric.solve = {1000, 1e-10};
      for (const auto& n : VariantNames())
        if (n != "sim") providers_[n] = servo::MakeJacobian(n, *c.model, part, jo);
      SimJacobianOptions so;
      so.stiffness_scale = c.scenario->servo.sim_stiffness_scale;
      sim_.emplace(*c.model, part.servoed, *c.samples, *c.p_u, so);
      mask_ = servo::MaskBasis(servo::ActionMaskFromString(c.scenario->servo.action_mask), Vec3::UnitZ());
      grippers_ = m;
      servoed_ = static_cast<int>(part.servoed.size());
    }
    servo::JacobianInput in;
    in.s = c.s;
    in.R = c.R;
    in.X_WG = c.X_WG;
    std::map<std::string, servo::JacobianResult> J;
    for (auto& [n, p] : providers_) J[n] = p->Compute(in);
    J["sim"] = sim_->Compute(*c.world);
    sim_steps_.push_back(sim_->LastSimSteps());

    // K random action-masked twists; rotations scaled by 1/0.1 m so both parts move points alike.
    std::normal_distribution<double> N(0.0, 1.0);
    std::vector<Eigen::VectorXd> xis;
    for (int k = 0; k < K_; ++k) {
      Eigen::VectorXd xi(6 * m);
      for (int g = 0; g < m; ++g) {
        Eigen::VectorXd z(mask_.cols());
        for (int i = 0; i < z.size(); ++i) z[i] = N(rng_);
        xi.segment<6>(6 * g) = mask_ * z;
        xi.segment<3>(6 * g + 3) *= 10.0;
      }
      xis.push_back(xi);
    }
    const std::vector<Response> truth = sim_->TrueMotions(*c.world, xis, 1.0);
    bool truth_ok = true;
    for (const auto& r : truth) truth_ok = truth_ok && r.status != servo::JacobianStatus::kNonFinite;

    const auto& Jn = J["numeric"];
    const auto& Js = J["sim"];
    const bool num_ok = Jn.status != servo::JacobianStatus::kNonFinite;
    const bool sim_ok = Js.status != servo::JacobianStatus::kNonFinite;
    nlohmann::json frame{{"step", c.step}, {"time", c.time}, {"sim_settle_steps", sim_->LastSimSteps()},
                         {"truth_status", truth_ok ? "ok" : "non_finite"}};
    nlohmann::json vars = nlohmann::json::array();
    for (const auto& n : VariantNames()) {
      const auto& r = J[n];
      const bool ok = r.status != servo::JacobianStatus::kNonFinite && r.J_sp.allFinite() && r.J_sp.size() > 0;
      all_finite_ = all_finite_ && ok;
      std::vector<double> cn, cs;
      for (size_t k = 0; ok && k < xis.size(); ++k) {
        const Eigen::VectorXd pred = r.J_sp * xis[k];
        if (num_ok) cn.push_back(Cos(pred, Jn.J_sp * xis[k]));
        if (truth_ok) cs.push_back(Cos(pred, truth[k].d));
      }
      nlohmann::json v{{"name", n},
                       {"status", servo::ToString(r.status)},
                       {"rel_err_vs_numeric", Num(ok && num_ok ? RelErr(r.J_sp, Jn.J_sp) : NAN)},
                       {"rel_err_vs_sim", Num(ok && sim_ok ? RelErr(r.J_sp, Js.J_sp) : NAN)},
                       {"mean_cos_vs_numeric", Num(Mean(cn))},
                       {"mean_cos_vs_sim", Num(Mean(cs))},
                       {"sigma_min", Num(ok ? r.sigma_min : NAN)},
                       {"sigma_max", Num(ok ? r.sigma_max : NAN)},
                       {"ms", Num(r.cost_ms)}};
      for (const char* k : kMetrics) per_variant_[n][k].push_back(v[k].is_number() ? v[k].get<double>() : NAN);
      csv_.NewRow();
      csv_.Add(c.step);
      csv_.Add(c.time);
      csv_.Add(n);
      csv_.Add(std::string(servo::ToString(r.status)));
      for (const char* k : kMetrics) csv_.Add(v[k].is_number() ? v[k].get<double>() : NAN);
      vars.push_back(v);
      if (dump_ && ok) WriteMtx(fmt::format("{}/matrices/step{}_{}.mtx", dir_, c.step, n), r.J_sp);
    }
    frame["variants"] = vars;
    frames_.push_back(frame);
    std::cerr << fmt::format("jacobians: frame {} (t {:.2f} s): exact {:.3g} / paper {:.3g} vs numeric, sim {:.0f} ms\n",
                             c.step, c.time, vars[1]["rel_err_vs_numeric"].is_number() ? vars[1]["rel_err_vs_numeric"].get<double>() : NAN,
                             vars[0]["rel_err_vs_numeric"].is_number() ? vars[0]["rel_err_vs_numeric"].get<double>() : NAN,
                             Js.cost_ms);
  }

  nlohmann::json Medians() const {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& n : VariantNames()) {
      nlohmann::json v{{"name", n}};
      auto it = per_variant_.find(n);
      for (const char* k : kMetrics) v[k] = Num(it == per_variant_.end() ? NAN : Median(it->second.at(k)));
      out.push_back(v);
    }
    return out;
  }

  CsvTable csv_{{"step", "time_s", "variant", "status", "rel_err_vs_numeric", "rel_err_vs_sim", "mean_cos_vs_numeric",
                 "mean_cos_vs_sim", "sigma_min", "sigma_max", "ms"}};
  nlohmann::json frames_ = nlohmann::json::array();
  bool all_finite_ = true;
  int grippers_ = 0, servoed_ = 0;
  std::vector<double> sim_steps_;

 private:
  int every_;
  std::vector<int> list_;
  int K_;
  bool dump_;
  std::string dir_;
  std::mt19937_64 rng_;
  std::map<std::string, std::unique_ptr<servo::JacobianProvider>> providers_;
  std::optional<SimJacobian> sim_;
  Eigen::MatrixXd mask_;
  std::map<std::string, std::map<std::string, std::vector<double>>> per_variant_;
};

struct RunSpec {
  std::string name, scenario, frames;
  int twists = 8;
  std::vector<std::string> set;
};

// One comparison run; returns the jacobians.json content.
nlohmann::json RunOne(const RunSpec& r, const JacobiansCommandOptions& o, const std::string& out, bool* finite) {
  std::vector<Override> ov;
  for (const auto& s : r.set) ov.push_back(ParseOverride(s));
  if (o.seed >= 0) ov.push_back({"seed", std::to_string(o.seed)});
  const Scenario s = LoadScenario(ResolveScenarioPath(r.scenario), ov);
  int every = 0;
  std::vector<int> list;
  ParseFrameSpec(r.frames, &every, &list);
  if (r.twists < 1) throw std::invalid_argument(fmt::format("--twists = {}: must be >= 1", r.twists));
  auto cmp = std::make_shared<Comparison>(every, list, r.twists, o.dump, out, s.seed);
  EpisodeOptions eo;
  eo.plots = o.plots;
  eo.figures = false;
  eo.servo_probe = [cmp](const ServoProbeContext& c) { (*cmp)(c); };
  const nlohmann::json summary = RunEpisode(s, out + "/episode", eo);
  nlohmann::json j{{"scenario", s.name},
                   {"seed", s.seed},
                   {"frames_spec", r.frames},
                   {"twists", r.twists},
                   {"grippers", cmp->grippers_},
                   {"servoed_nodes", cmp->servoed_},
                   {"lattice_nodes", summary.value("lattice_nodes", 0)},
                   {"object_points", summary.value("object_points", 0)},
                   {"sim_stiffness_scale", s.servo.sim_stiffness_scale},
                   {"sim_settle_steps_median", Num(Median(cmp->sim_steps_))},
                   {"episode", {{"status", summary["status"]}, {"steps", summary["steps"]}, {"jacobian", s.servo.jacobian},
                                {"message", summary["message"]}}},
                   {"variants", cmp->Medians()},
                   {"frames", cmp->frames_}};
  WriteFileAtomic(out + "/jacobians.json", DumpJson(j));
  cmp->csv_.Write(out + "/jacobians.csv");
  *finite = cmp->all_finite_ && !cmp->frames_.empty();
  if (cmp->frames_.empty()) std::cerr << "jacobians: no servo frame was evaluated (episode: " << summary["status"] << ")\n";
  return j;
}

std::vector<std::string> StringList(const YAML::Node& n, const std::string& where) {
  std::vector<std::string> v;
  if (!n) return v;
  if (!n.IsSequence()) throw std::invalid_argument(where + ": must be a list of key=value strings");
  for (const auto& x : n) v.push_back(x.as<std::string>());
  return v;
}

}  // namespace

int JacobiansCommand(const JacobiansCommandOptions& o) {
  std::vector<RunSpec> runs;
  std::string study_name;
  const std::string path = std::filesystem::exists(o.scenario) ? o.scenario : ResolveScenarioPath(o.scenario);
  const YAML::Node root = YAML::LoadFile(path);
  if (root.IsMap() && root["study"]) {
    for (const auto& kv : root) {
      const auto k = kv.first.as<std::string>();
      if (k != "study" && k != "description" && k != "set" && k != "frames" && k != "twists" && k != "runs")
        throw std::invalid_argument(path + ": unknown key '" + k + "' (study keys: study, description, set, frames, twists, runs)");
    }
    study_name = root["study"].as<std::string>();
    const auto common = StringList(root["set"], path + ": set");
    const std::string frames = root["frames"] ? root["frames"].as<std::string>() : "15";
    const int twists = root["twists"] ? root["twists"].as<int>() : 8;
    if (!root["runs"] || !root["runs"].IsSequence() || root["runs"].size() == 0)
      throw std::invalid_argument(path + ": runs: must be a non-empty list of {name, scenario, set}");
    for (const auto& rn : root["runs"]) {
      RunSpec r;
      if (!rn["name"] || !rn["scenario"]) throw std::invalid_argument(path + ": runs[]: needs name and scenario");
      r.name = rn["name"].as<std::string>();
      r.scenario = rn["scenario"].as<std::string>();
      r.set = common;
      for (const auto& s : StringList(rn["set"], path + ": runs[" + r.name + "].set")) r.set.push_back(s);
      r.frames = frames;
      r.twists = twists;
      runs.push_back(r);
    }
  } else {
    RunSpec r;
    r.name = "";
    r.scenario = path;
    r.frames = "15";
    runs.push_back(r);
  }
  for (auto& r : runs) {
    if (!o.frames.empty()) r.frames = o.frames;
    if (o.twists >= 0) r.twists = o.twists;
    for (const auto& s : o.set) r.set.push_back(s);
  }
  std::string out = o.out_dir;
  if (out.empty()) out = "results/jacobians_" + (study_name.empty() ? std::filesystem::path(path).stem().string() : study_name);

  bool all = true;
  CsvTable study({"run", "scenario", "grippers", "variant", "frames", "rel_err_vs_numeric", "rel_err_vs_sim",
                  "mean_cos_vs_numeric", "mean_cos_vs_sim", "sigma_min", "ms"});
  std::string md = fmt::format("# Jacobian study {}\n\nMedians over the evaluated frames.\n\n| run | variant | rel err vs numeric "
                               "| rel err vs sim | cos vs numeric | cos vs sim | sigma_min | ms |\n|---|---|---|---|---|---|---|---|\n",
                               study_name);
  for (const auto& r : runs) {
    bool finite = false;
    const std::string dir = r.name.empty() ? out : out + "/" + r.name;
    const nlohmann::json j = RunOne(r, o, dir, &finite);
    all = all && finite;
    auto cell = [](const nlohmann::json& x) { return x.is_number() ? fmt::format("{:.3g}", x.get<double>()) : "–"; };
    for (const auto& v : j["variants"]) {
      study.NewRow();
      study.Add(r.name.empty() ? j["scenario"].get<std::string>() : r.name);
      study.Add(j["scenario"].get<std::string>());
      study.Add(j["grippers"].get<int>());
      study.Add(v["name"].get<std::string>());
      study.Add(static_cast<int>(j["frames"].size()));
      for (const char* k : {"rel_err_vs_numeric", "rel_err_vs_sim", "mean_cos_vs_numeric", "mean_cos_vs_sim", "sigma_min", "ms"})
        study.Add(v[k].is_number() ? v[k].get<double>() : NAN);
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", r.name.empty() ? j["scenario"].get<std::string>() : r.name,
                        v["name"].get<std::string>(), cell(v["rel_err_vs_numeric"]), cell(v["rel_err_vs_sim"]),
                        cell(v["mean_cos_vs_numeric"]), cell(v["mean_cos_vs_sim"]), cell(v["sigma_min"]), cell(v["ms"]));
    }
    if (o.plots) RunPlotScript("jacobians", dir);
  }
  if (!study_name.empty()) {
    study.Write(out + "/study.csv");
    WriteFileAtomic(out + "/study.md", md);
    if (o.plots) RunPlotScript("jacobians", out);
  }
  std::cout << md << "results: " << out << "\n";
  return all ? 0 : 3;
}

#else
int JacobiansCommand(const JacobiansCommandOptions&) {
  std::cerr << "softbench jacobians: the episode runner is not built (needs softbench::sim, render, tracking, servo)\n";
  return 4;
}
#endif

}  // namespace sb::bench
