// `softbench jacobians`: every Jacobian variant on the same tracked states of one episode
// (see jacobians.h for the metrics and files).
#include "softbench/bench/jacobians.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <type_traits>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "softbench/bench/catalogue.h"
#include "softbench/bench/episode.h"
#include "softbench/bench/results_io.h"
#include "softbench/bench/scenario.h"
#include "softbench/common/camera.h"
#include "softbench/controller/jacobian_variants.h"

#if SOFTBENCH_HAVE_EPISODES
#include "jacobian_same_point.h"
#include "sim_jacobian.h"
#include "yaml_archive.h"
#include <Eigen/Eigenvalues>

#include "softbench/lattice/arap.h"
#include "softbench/servo/arap_hessian.h"
#include "softbench/servo/grasp.h"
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

// Every registered variant (softbench/controller/jacobian_variants.h), in registry order.
const std::vector<std::string>& VariantNames() {
  static const std::vector<std::string> v = servo::JacobianVariantNames();
  return v;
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
                          "sigma_min", "sigma_max", "ms", "rel_err_vs_exact", "rel_err_at_equilibrium",
                          "col_cos_at_equilibrium", "rel_err_fixed_residual", "col_cos_fixed_residual"};

// The reference "numeric": the control loop's 6 m gripper DOFs, but a step and solver
// tolerance that make it a reference (the loop's {60 it, 1e-7} stops short: measured 0.5
// relative error vs exact on T2.1, status not_converged). Its flip-flop solves need
// 2000–5000 iterations on the rope; a frame where one still stops at the cap is flagged
// (reference_status not_converged) and left out of the medians. max_iterations > 0
// overrides the cap (--reference-max-iterations).
servo::NumericJacobianOptions ReferenceNumericOptions(int max_iterations = 0) {
  servo::NumericJacobianOptions n = ControlLoopJacobianOptions().numeric;
  n.step = 1e-4;
  n.solve = {max_iterations > 0 ? max_iterations : 20000, 1e-12};
  return n;
}

// An extra "numeric" variant with its own step / ARAP solve (study key numeric_checks): shows
// whether the reference's distance from exact / sim is a step-or-tolerance artefact.
struct NumericCheck {
  std::string name;
  servo::NumericJacobianOptions options;
};

// The probe: evaluates every variant at the selected servo frames.
class Comparison {
 public:
  Comparison(int every, std::vector<int> list, int twists, bool dump, std::string dir, unsigned seed,
             std::vector<NumericCheck> checks, bool hessian_check, bool paper_readings, int reference_max_iterations)
      : every_(every), list_(std::move(list)), K_(twists), dump_(dump), dir_(std::move(dir)), rng_(seed),
        checks_(std::move(checks)), hessian_check_(hessian_check), paper_readings_(paper_readings),
        reference_max_iterations_(reference_max_iterations) {
    names_ = VariantNames();
    if (hessian_check_) names_.push_back("exact_abs");
    for (const auto& c : checks_) names_.push_back(c.name);
  }
  const std::vector<std::string>& Names() const { return names_; }

  void operator()(const ServoProbeContext& c) {
    if (every_ > 0 ? c.step % every_ != 0 : !std::binary_search(list_.begin(), list_.end(), c.step)) return;
    const auto& part = *c.partition;
    const int m = part.NumGrippers();
    if (providers_.empty()) {
      servo::JacobianOptions jo = ControlLoopJacobianOptions();
      jo.numeric = ReferenceNumericOptions(reference_max_iterations_);
      for (const auto& n : VariantNames())
        if (!servo::JacobianHas(n, servo::kRunnerProvided)) providers_[n] = servo::MakeJacobian(n, *c.model, part, jo);
      fixed_residual_ = servo::MakeNumericJacobian(*c.model, part, FixedResidualOptions());
      for (const auto& ck : checks_) providers_[ck.name] = servo::MakeNumericJacobian(*c.model, part, ck.options);
      arap_.emplace(*c.model, part.AllGripped());
      const SimJacobianOptions so = SimJacobianOptionsFor(c.scenario->servo);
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
    const nlohmann::json hessian = hessian_check_ ? HessianCheck(c, J) : nlohmann::json();
    // Like with like: every variant and a converged numeric reference at the same point.
    const EquilibriumPoint eq = EquilibriumFrom(*c.model, part, *c.s);
    servo::JacobianInput in_eq;
    in_eq.s = &eq.s;
    in_eq.R = &eq.R;
    in_eq.X_WG = c.X_WG;
    const servo::JacobianResult ref_eq = fixed_residual_->Compute(in_eq);  // the equilibrium's derivative
    const servo::JacobianResult ref_sc = fixed_residual_->Compute(in);     // exact's linearisation at s^c
    const bool ref_eq_ok = eq.converged && ref_eq.status == servo::JacobianStatus::kOk;
    const bool ref_sc_ok = ref_sc.status == servo::JacobianStatus::kOk;
    std::map<std::string, servo::JacobianResult> J_eq;
    for (auto& [n, p] : providers_)
      if (servo::FindJacobianVariant(n) && !servo::JacobianHas(n, servo::kNumericSolve)) J_eq[n] = p->Compute(in_eq);
    if (dump_) {
      const Isometry3 X_WC = LookAt(V3(c.scenario->camera.eye), V3(c.scenario->camera.target), V3(c.scenario->camera.up));
      DumpJacobianInputs(fmt::format("{}/matrices/step{}_inputs", dir_, c.step), *c.model, part, *c.s, *c.R, c.X_WG, X_WC);
    }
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
    // A reference that did not converge is never a reference: flagged, left out of the medians.
    const bool num_ok = Jn.status == servo::JacobianStatus::kOk || Jn.status == servo::JacobianStatus::kSingular;
    if (!num_ok) ++numeric_not_converged_;
    if (!ref_eq_ok) ++equilibrium_not_converged_;
    if (!ref_sc_ok) ++fixed_residual_not_converged_;
    const bool sim_ok = Js.status != servo::JacobianStatus::kNonFinite;
    const auto& Je = J["exact"];
    const bool exact_ok = Je.status != servo::JacobianStatus::kNonFinite;
    nlohmann::json frame{{"step", c.step}, {"time", c.time}, {"sim_settle_steps", sim_->LastSimSteps()},
                         {"truth_status", truth_ok ? "ok" : "non_finite"}, {"arap_equilibrium", Equilibrium(c)},
                         {"numeric_status", servo::ToString(Jn.status)},
                         {"same_point",
                          {{"equilibrium", {{"status", eq.converged ? "converged" : "not_converged"},
                                            {"drift_rms_m", Num(eq.drift_rms_m)},
                                            {"residual_m", Num(eq.residual_m)},
                                            {"flipflop_iterations", eq.flipflop_iterations},
                                            {"residual_iterations", eq.residual_iterations}}},
                           {"reference_at_equilibrium", ref_eq_ok ? "ok" : "not_converged"},
                           {"reference_fixed_residual", ref_sc_ok ? "ok" : servo::ToString(ref_sc.status)}}}};
    if (paper_readings_) frame["paper_readings"] = Readings(c, eq, ref_eq, ref_eq_ok);
    if (hessian_check_) frame["exact_hessian"] = hessian;
    nlohmann::json vars = nlohmann::json::array();
    for (const auto& n : names_) {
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
                       {"ms", Num(r.cost_ms)},
                       {"rel_err_vs_exact", Num(ok && exact_ok ? RelErr(r.J_sp, Je.J_sp) : NAN)}};
      // Same point: the variant at the equilibrium vs the equilibrium's derivative, and at s^c
      // vs the fixed-residual derivative there (closed forms only: numeric ones are references).
      const auto ie = J_eq.find(n);
      const bool eq_ok = ref_eq_ok && ie != J_eq.end() && ie->second.status != servo::JacobianStatus::kNonFinite;
      v["rel_err_at_equilibrium"] = Num(eq_ok ? RelErr(ie->second.J_sp, ref_eq.J_sp) : NAN);
      v["col_cos_at_equilibrium"] = Num(eq_ok ? MeanColumnCosine(ie->second.J_sp, ref_eq.J_sp) : NAN);
      const bool sc_ok = ok && ref_sc_ok && ie != J_eq.end();
      v["rel_err_fixed_residual"] = Num(sc_ok ? RelErr(r.J_sp, ref_sc.J_sp) : NAN);
      v["col_cos_fixed_residual"] = Num(sc_ok ? MeanColumnCosine(r.J_sp, ref_sc.J_sp) : NAN);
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
    auto vs_numeric = [&](const std::string& name) {
      for (const auto& v : vars)
        if (v["name"] == name && v["rel_err_vs_numeric"].is_number()) return v["rel_err_vs_numeric"].get<double>();
      return double(NAN);
    };
    std::cerr << fmt::format("jacobians: frame {} (t {:.2f} s): exact {:.3g} / paper {:.3g} vs numeric, sim {:.0f} ms\n",
                             c.step, c.time, vs_numeric("exact"), vs_numeric("paper"), Js.cost_ms);
  }

  nlohmann::json Medians() const {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& n : names_) {
      nlohmann::json v{{"name", n}};
      auto it = per_variant_.find(n);
      for (const char* k : kMetrics) v[k] = Num(it == per_variant_.end() ? NAN : Median(it->second.at(k)));
      out.push_back(v);
    }
    return out;
  }

  CsvTable csv_{{"step", "time_s", "variant", "status", "rel_err_vs_numeric", "rel_err_vs_sim", "mean_cos_vs_numeric",
                 "mean_cos_vs_sim", "sigma_min", "sigma_max", "ms", "rel_err_vs_exact", "rel_err_at_equilibrium",
                 "col_cos_at_equilibrium", "rel_err_fixed_residual", "col_cos_fixed_residual"}};
  int numeric_not_converged_ = 0, equilibrium_not_converged_ = 0, fixed_residual_not_converged_ = 0;
  /// Per reading name: rel err / column cosine vs the equilibrium's derivative, per frame.
  std::map<std::string, std::map<std::string, std::vector<double>>> readings_;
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
  std::vector<NumericCheck> checks_;
  bool hessian_check_;
  bool paper_readings_;
  int reference_max_iterations_;
  std::vector<std::string> names_;
  std::map<std::string, std::unique_ptr<servo::JacobianProvider>> providers_;
  std::unique_ptr<servo::JacobianProvider> fixed_residual_;

  static Vec3 V3(const Vec3d& v) { return Vec3(v[0], v[1], v[2]); }

  // The paper's Jacobian under every reading (jacobian_same_point.h) at the equilibrium, vs
  // the equilibrium's derivative.
  nlohmann::json Readings(const ServoProbeContext& c, const EquilibriumPoint& eq, const servo::JacobianResult& ref,
                          bool ref_ok) {
    const Isometry3 X_WC = LookAt(V3(c.scenario->camera.eye), V3(c.scenario->camera.target), V3(c.scenario->camera.up));
    nlohmann::json out = nlohmann::json::array();
    for (const auto& rd : PaperReadings()) {
      const servo::JacobianResult r = PaperReadingJacobian(*c.model, *c.partition, eq.s, eq.R, c.X_WG, rd.reading,
                                                           ReadingFrame(rd.frame, X_WC, *c.model));
      const bool ok = ref_ok && r.status == servo::JacobianStatus::kOk;
      const double e = ok ? RelErr(r.J_sp, ref.J_sp) : NAN, cs = ok ? MeanColumnCosine(r.J_sp, ref.J_sp) : NAN;
      readings_[rd.name]["rel_err"].push_back(e);
      readings_[rd.name]["col_cos"].push_back(cs);
      out.push_back({{"name", rd.name}, {"status", servo::ToString(r.status)}, {"rel_err_at_equilibrium", Num(e)},
                     {"col_cos_at_equilibrium", Num(cs)}});
    }
    return out;
  }

 public:
  nlohmann::json ReadingMedians() const {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& rd : PaperReadings()) {
      const auto it = readings_.find(rd.name);
      if (it == readings_.end()) continue;
      out.push_back({{"name", rd.name},
                     {"rel_err_at_equilibrium", Num(Median(it->second.at("rel_err")))},
                     {"col_cos_at_equilibrium", Num(Median(it->second.at("col_cos")))}});
    }
    return out;
  }

 private:
  std::optional<lattice::ArapSolver> arap_;
  std::optional<SimJacobian> sim_;

  // Why "exact" can point the wrong way: J = −H_rr⁻¹ H_rg (r = servoed ∪ free, servoed
  // first) is the response of a MINIMISER only where H_rr ≻ 0; at a tracked shape far from
  // an ARAP equilibrium (e.g. a rope drooping under gravity, which ARAP does not model) H_rr
  // can be indefinite and the solve (LDLᵀ with negative pivots) flips the response along
  // those eigenvectors. Dense, so only for 3 n_r ≤ 3000: the spectrum ends of H_rr, the
  // count of negative eigenvalues, a dense re-derivation of exact (rel_err_dense_vs_exact:
  // checks this diagnostic, ~1e-10) and "exact_abs" = the same with |λ| (saddle-free Newton),
  // added to J so it is compared like any variant.
  nlohmann::json HessianCheck(const ServoProbeContext& c, std::map<std::string, servo::JacobianResult>& J) const {
    const auto& part = *c.partition;
    std::vector<int> r(part.servoed.begin(), part.servoed.end());
    r.insert(r.end(), part.free.begin(), part.free.end());
    const std::vector<int> g = part.AllGripped();
    const int nr = static_cast<int>(r.size()), ng = static_cast<int>(g.size()), ns = static_cast<int>(part.servoed.size());
    servo::JacobianResult abs;
    abs.status = servo::JacobianStatus::kSingular;
    abs.J_sp = Eigen::MatrixXd::Zero(3 * ns, 6 * part.NumGrippers());
    nlohmann::json out{{"status", "skipped"}};
    servo::ArapHessian hess(*c.model);
    if (3 * nr > 3000) {
      out["status"] = "too_large";
    } else if (!hess.Assemble(*c.s, *c.R)) {
      out["status"] = "singular";
    } else {
      const auto t0 = std::chrono::steady_clock::now();
      const Eigen::MatrixXd H(hess.H());
      Eigen::MatrixXd Hrr(3 * nr, 3 * nr), Hrg(3 * nr, 3 * ng);
      for (int a = 0; a < nr; ++a) {
        for (int b = 0; b < nr; ++b) Hrr.block<3, 3>(3 * a, 3 * b) = H.block<3, 3>(3 * r[a], 3 * r[b]);
        for (int b = 0; b < ng; ++b) Hrg.block<3, 3>(3 * a, 3 * b) = H.block<3, 3>(3 * r[a], 3 * g[b]);
      }
      std::vector<Vec3> origins;
      for (const auto& X : c.X_WG) origins.push_back(X.translation());
      const Eigen::MatrixXd B = Hrg * servo::GraspMatrix(part, *c.s, origins);
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Hrr + Hrr.transpose()));
      const Eigen::VectorXd lam = es.eigenvalues();
      const double lmax = lam.cwiseAbs().maxCoeff();
      int negative = 0;
      for (int i = 0; i < lam.size(); ++i) negative += lam[i] < -1e-12 * lmax;
      Eigen::VectorXd inv(lam.size()), inv_abs(lam.size());
      bool ok = lmax > 0;
      for (int i = 0; i < lam.size(); ++i) {
        const double a = std::abs(lam[i]);
        ok = ok && a > 1e-14 * lmax;
        inv[i] = a > 0 ? 1.0 / lam[i] : 0.0;
        inv_abs[i] = a > 0 ? 1.0 / a : 0.0;
      }
      const Eigen::MatrixXd VtB = es.eigenvectors().transpose() * B;
      const Eigen::MatrixXd Jd = -(es.eigenvectors() * inv.asDiagonal() * VtB).topRows(3 * ns);
      out = {{"status", ok ? "ok" : "singular"},
             {"min_eig", Num(lam[0])},
             {"max_eig", Num(lam[lam.size() - 1])},
             {"negative_eigs", negative},
             {"size", 3 * nr},
             {"rel_err_dense_vs_exact", Num(ok ? RelErr(Jd, J["exact"].J_sp) : NAN)}};
      if (ok) {
        abs.J_sp = -(es.eigenvectors() * inv_abs.asDiagonal() * VtB).topRows(3 * ns);
        abs.status = servo::JacobianStatus::kOk;
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(abs.J_sp);
        abs.sigma_min = svd.singularValues().minCoeff();
        abs.sigma_max = svd.singularValues().maxCoeff();
      }
      abs.cost_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    J["exact_abs"] = abs;
    return out;
  }

  // How far the tracked lattice s is from an ARAP equilibrium for its own gripped positions:
  // "numeric" differentiates the solves started from s, i.e. it is the Jacobian at that
  // equilibrium, while "exact" linearises at s itself. RMS over the servoed nodes of the
  // reference solve's displacement, and of a long solve (20000 it, 1e-13 m).
  nlohmann::json Equilibrium(const ServoProbeContext& c) const {
    const auto& part = *c.partition;
    const std::vector<int> g = part.AllGripped();
    Points sg(3, static_cast<int>(g.size()));
    for (size_t k = 0; k < g.size(); ++k) sg.col(static_cast<int>(k)) = c.s->col(g[k]);
    nlohmann::json out;
    const std::pair<const char*, lattice::ArapSolveOptions> runs[] = {{"reference", ReferenceNumericOptions().solve},
                                                                      {"long", {20000, 1e-13}}};
    for (const auto& [key, opt] : runs) {
      Points e = *c.s;
      const lattice::ArapSolveResult r = arap_->Solve(sg, &e, nullptr, opt);
      double ss = 0.0;
      for (int a : part.servoed) ss += (e.col(a) - c.s->col(a)).squaredNorm();
      const double rms = part.servoed.empty() ? NAN : std::sqrt(ss / part.servoed.size());
      out[key] = {{"drift_rms_m", Num(rms)}, {"status", lattice::ToString(r.status)}, {"iterations", r.iterations},
                  {"last_change_m", Num(r.last_change)}};
    }
    return out;
  }
  Eigen::MatrixXd mask_;
  std::map<std::string, std::map<std::string, std::vector<double>>> per_variant_;
};

struct RunSpec {
  std::string name, scenario, frames;
  int twists = 8;
  std::vector<std::string> set;
  std::vector<NumericCheck> checks;
  bool hessian_check = false;
  bool paper_readings = false;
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
  auto cmp = std::make_shared<Comparison>(every, list, r.twists, o.dump, out, s.seed, r.checks, r.hessian_check,
                                          r.paper_readings, o.reference_max_iterations);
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
                   {"references",
                    {{"numeric_not_converged_frames", cmp->numeric_not_converged_},
                     {"equilibrium_not_converged_frames", cmp->equilibrium_not_converged_},
                     {"fixed_residual_not_converged_frames", cmp->fixed_residual_not_converged_}}},
                   {"variants", cmp->Medians()},
                   {"frames", cmp->frames_}};
  if (r.paper_readings) j["paper_readings"] = cmp->ReadingMedians();
  WriteFileAtomic(out + "/jacobians.json", DumpJson(j));
  cmp->csv_.Write(out + "/jacobians.csv");
  *finite = cmp->all_finite_ && !cmp->frames_.empty();
  if (cmp->frames_.empty()) std::cerr << "jacobians: no servo frame was evaluated (episode: " << summary["status"] << ")\n";
  return j;
}

// A map key as a string; a non-scalar key (YAML `? [a, b]: ...`) is an error naming where
// (yaml-cpp's own bad-conversion exception would not).
std::string KeyName(const YAML::Node& key, const std::string& where) {
  if (!key.IsScalar()) throw std::invalid_argument(where + ": key " + yamlio::FlowText(key) + ": expected a plain key name");
  return key.Scalar();
}

// A scalar value of type T at `where`, or an error naming the field, the value and `expected`.
template <class T>
T ScalarAs(const YAML::Node& n, const std::string& where, const char* expected) {
  if (n.IsScalar()) {
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
    }
  }
  throw std::invalid_argument(where + " = " + yamlio::FlowText(n) + ": " + expected);
}

std::vector<std::string> StringList(const YAML::Node& n, const std::string& where) {
  std::vector<std::string> v;
  if (!n) return v;
  if (!n.IsSequence()) throw std::invalid_argument(where + ": must be a list of key=value strings");
  for (size_t i = 0; i < n.size(); ++i)
    v.push_back(ScalarAs<std::string>(n[i], where + "[" + std::to_string(i) + "]", "must be a key=value string"));
  return v;
}

// numeric_checks: [{step: H, max_iterations: N, tolerance: T}, ...] -> variants
// "numeric_h<H>_it<N>_tol<T>" (per_node false, like the reference).
std::vector<NumericCheck> ParseNumericChecks(const YAML::Node& n, const std::string& where) {
  std::vector<NumericCheck> v;
  if (!n) return v;
  if (!n.IsSequence()) throw std::invalid_argument(where + ": must be a list of {step, max_iterations, tolerance}");
  for (const auto& x : n) {
    if (!x.IsMap()) throw std::invalid_argument(where + "[]: must be a map {step, max_iterations, tolerance}");
    for (const auto& kv : x) {
      const auto k = KeyName(kv.first, where + "[]");
      if (k != "step" && k != "max_iterations" && k != "tolerance")
        throw std::invalid_argument(where + "[]: unknown key '" + k + "' (keys: step, max_iterations, tolerance)");
    }
    NumericCheck c;
    c.options = ReferenceNumericOptions();
    auto get = [&](const char* key, auto* out) {
      if (!x[key]) return;
      try {
        *out = x[key].as<std::decay_t<decltype(*out)>>();
      } catch (const YAML::Exception&) {
        throw std::invalid_argument(fmt::format("{}[].{} = {}: must be a number", where, key, YAML::Dump(x[key])));
      }
    };
    get("step", &c.options.step);
    get("max_iterations", &c.options.solve.max_iterations);
    get("tolerance", &c.options.solve.tolerance);
    c.options.Validate(where);
    c.name = fmt::format("numeric_h{:g}_it{}_tol{:g}", c.options.step, c.options.solve.max_iterations,
                         c.options.solve.tolerance);
    v.push_back(c);
  }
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
      const auto k = KeyName(kv.first, path);
      if (k != "study" && k != "description" && k != "set" && k != "frames" && k != "twists" && k != "runs" &&
          k != "numeric_checks" && k != "hessian_check" && k != "paper_readings")
        throw std::invalid_argument(path + ": unknown key '" + k +
                                    "' (study keys: study, description, set, frames, twists, runs, numeric_checks, "
                                    "hessian_check, paper_readings)");
    }
    const std::vector<NumericCheck> checks = ParseNumericChecks(root["numeric_checks"], path + ": numeric_checks");
    auto flag = [&](const char* key) {
      if (!root[key]) return false;
      try {
        return root[key].as<bool>();
      } catch (const YAML::Exception&) {
        throw std::invalid_argument(path + ": " + key + " = " + YAML::Dump(root[key]) + ": must be true or false");
      }
    };
    const bool hessian_check = flag("hessian_check");
    const bool paper_readings = flag("paper_readings");
    study_name = ScalarAs<std::string>(root["study"], path + ": study", "must be a name");
    const auto common = StringList(root["set"], path + ": set");
    const std::string frames =
        root["frames"] ? ScalarAs<std::string>(root["frames"], path + ": frames", "must be a frame spec") : "15";
    const int twists = root["twists"] ? ScalarAs<int>(root["twists"], path + ": twists", "must be an integer") : 8;
    if (!root["runs"] || !root["runs"].IsSequence() || root["runs"].size() == 0)
      throw std::invalid_argument(path + ": runs: must be a non-empty list of {name, scenario, set}");
    for (size_t i = 0; i < root["runs"].size(); ++i) {
      const YAML::Node rn = root["runs"][i];
      const std::string where = path + ": runs[" + std::to_string(i) + "]";
      RunSpec r;
      if (!rn.IsMap() || !rn["name"] || !rn["scenario"]) throw std::invalid_argument(where + ": needs name and scenario");
      r.name = ScalarAs<std::string>(rn["name"], where + ".name", "must be a name");
      r.scenario = ScalarAs<std::string>(rn["scenario"], where + ".scenario", "must be a scenario name or path");
      r.set = common;
      for (const auto& s : StringList(rn["set"], path + ": runs[" + r.name + "].set")) r.set.push_back(s);
      r.frames = frames;
      r.twists = twists;
      r.checks = checks;
      r.hessian_check = hessian_check;
      r.paper_readings = paper_readings;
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
  const char* kStudyMetrics[] = {"rel_err_at_equilibrium", "col_cos_at_equilibrium", "rel_err_fixed_residual",
                                 "rel_err_vs_numeric", "rel_err_vs_sim", "mean_cos_vs_numeric", "mean_cos_vs_sim",
                                 "sigma_min", "ms", "rel_err_vs_exact"};
  CsvTable study({"run", "scenario", "grippers", "variant", "frames", "rel_err_at_equilibrium", "col_cos_at_equilibrium",
                  "rel_err_fixed_residual", "rel_err_vs_numeric", "rel_err_vs_sim", "mean_cos_vs_numeric",
                  "mean_cos_vs_sim", "sigma_min", "ms", "rel_err_vs_exact", "references"});
  std::string md = fmt::format(
      "# Jacobian study {}\n\nMedians over the evaluated frames. Same point: \"@eq\" = the variant at the ARAP "
      "equilibrium reached from the tracked shape vs the derivative there; \"@s^c\" = the variant at the tracked "
      "shape vs the numeric derivative that keeps the free nodes' ARAP residual fixed (exact's linearisation). "
      "\"vs numeric\" = vs the flip-flop numeric started from s^c (its equilibrium's Jacobian); frames where a "
      "reference did not converge are left out and counted in the last column.\n\n"
      "| run | variant | rel err @eq | col cos @eq | rel err @s^c | rel err vs numeric | rel err vs sim | cos vs "
      "numeric | cos vs sim | sigma_min | ms | rel err vs exact | references |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
      study_name);
  std::string readings_md;
  for (const auto& r : runs) {
    bool finite = false;
    const std::string dir = r.name.empty() ? out : out + "/" + r.name;
    const nlohmann::json j = RunOne(r, o, dir, &finite);
    all = all && finite;
    auto cell = [](const nlohmann::json& x) { return x.is_number() ? fmt::format("{:.3g}", x.get<double>()) : "–"; };
    const std::string run = r.name.empty() ? j["scenario"].get<std::string>() : r.name;
    const int nf = static_cast<int>(j["frames"].size());
    const auto& refs = j["references"];
    auto flagged = [&](const char* key, const char* what) {
      const int k = refs[key].get<int>();
      return k > 0 ? fmt::format("{} not_converged {}/{}", what, k, nf) : std::string();
    };
    std::string ref_note;
    for (const auto& f : {flagged("numeric_not_converged_frames", "numeric"),
                          flagged("equilibrium_not_converged_frames", "equilibrium"),
                          flagged("fixed_residual_not_converged_frames", "fixed-residual")})
      if (!f.empty()) ref_note += (ref_note.empty() ? "" : "; ") + f;
    if (ref_note.empty()) ref_note = "ok";
    for (const auto& v : j["variants"]) {
      study.NewRow();
      study.Add(run);
      study.Add(j["scenario"].get<std::string>());
      study.Add(j["grippers"].get<int>());
      study.Add(v["name"].get<std::string>());
      study.Add(nf);
      std::string row = fmt::format("| {} | {} |", run, v["name"].get<std::string>());
      for (const char* k : kStudyMetrics) {
        study.Add(v[k].is_number() ? v[k].get<double>() : NAN);
        row += " " + cell(v[k]) + " |";
      }
      study.Add(ref_note);
      md += row + " " + ref_note + " |\n";
    }
    if (j.contains("paper_readings")) {
      if (readings_md.empty())
        readings_md = "\n## The paper's Jacobian under each reading, at the equilibrium\n\ncoordinates/rows/frame "
                      "(docs/paper-jacobian.md); vs the equilibrium's derivative.\n\n| run | reading | rel err | col cos "
                      "|\n|---|---|---|---|\n";
      for (const auto& v : j["paper_readings"])
        readings_md += fmt::format("| {} | {} | {} | {} |\n", run, v["name"].get<std::string>(),
                                   cell(v["rel_err_at_equilibrium"]), cell(v["col_cos_at_equilibrium"]));
    }
    if (o.plots) RunPlotScript("jacobians", dir);
  }
  md += readings_md;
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
