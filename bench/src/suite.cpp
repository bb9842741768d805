// Suite runner: the episodes run as child processes through the cell pool (process_pool.h:
// crash-isolated, temp folder + rename, --resume, SIGINT/SIGTERM), then the summary table and gates.
#include "softbench/bench/suite.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "softbench/bench/catalogue.h"
#include "softbench/bench/episode.h"
#include "softbench/bench/process_pool.h"
#include "softbench/bench/provenance.h"
#include "softbench/bench/results_io.h"
#include "softbench/bench/scenario.h"
#include "yaml_archive.h"

namespace sb::bench {

template <class Ar>
void Describe(Ar& ar, GateSpec& g) {
  ar.Field("status", g.status);
  ar.Field("max_final_shape_rmse", g.max_final_shape_rmse, yamlio::NonNegative());
  ar.Field("min_reduction", g.min_reduction, yamlio::InRange(0.0, 1.0));
  ar.Field("expect_failure", g.expect_failure);
}
template <class Ar>
void Describe(Ar& ar, SuiteEpisodeSpec& e) {
  ar.Field("scenario", e.scenario);
  ar.Field("name", e.name);
  ar.Field("seeds", e.seeds);
  ar.Field("set", e.set);
  ar.Field("gates", e.gates);
}
template <class Ar>
void Describe(Ar& ar, SuiteSpec& s) {
  ar.Field("name", s.name);
  ar.Field("description", s.description);
  ar.Field("seeds", s.seeds);
  ar.Field("set", s.set);
  ar.Field("gates", s.gates);
  ar.Field("timeout", s.timeout, yamlio::Positive());
  ar.Field("episodes", s.episodes);
}

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

const std::vector<std::string> kStatuses = {"converged", "stalled", "diverged", "tracking_lost", "timeout", "error"};

double NumOr(const json& j, const char* a, const char* b = nullptr) {
  const json* x = &j;
  if (!x->contains(a)) return NAN;
  x = &(*x)[a];
  if (b) {
    if (!x->is_object() || !x->contains(b)) return NAN;
    x = &(*x)[b];
  }
  return x->is_number() ? x->get<double>() : NAN;
}

std::string Mm(double v) { return std::isfinite(v) ? fmt::format("{:.1f}", v * 1e3) : "–"; }
std::string Fixed(double v, int d) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, d) : "–"; }

}  // namespace

// Sweep files read their `gates:` with the same schema (declared in sweep.cpp).
template void Describe<yamlio::Reader>(yamlio::Reader&, GateSpec&);

void ValidateGate(const GateSpec& g, const std::string& file, const std::string& key) {
  for (size_t i = 0; i < g.status.size(); ++i)
    if (std::find(kStatuses.begin(), kStatuses.end(), g.status[i]) == kStatuses.end())
      throw std::invalid_argument(fmt::format("{}: {}.status[{}] = {}: must be one of converged, stalled, "
                                              "diverged, tracking_lost, error", file, key, i, g.status[i]));
}

SuiteSpec LoadSuite(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file + ": cannot open suite file");
  std::stringstream ss;
  ss << in.rdbuf();
  YAML::Node root;
  try {
    root = YAML::Load(ss.str());
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(fmt::format("{}:{}:{}: malformed YAML: {}", file, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  SuiteSpec s;
  s.file = file;
  try {
    yamlio::Reader::ReadStruct(file, root, "", s);
  } catch (const YAML::Exception& e) {  // e.g. a non-scalar map key
    throw std::invalid_argument(fmt::format("{}:{}:{}: {}", file, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  if (s.episodes.empty()) throw std::invalid_argument(file + ": episodes = []: a suite needs at least one episode");
  if (s.seeds.empty()) throw std::invalid_argument(file + ": seeds = []: need at least one seed");
  auto check_gate = [&](const GateSpec& g, const std::string& key) { ValidateGate(g, file, key); };
  check_gate(s.gates, "gates");
  for (size_t i = 0; i < s.episodes.size(); ++i) {
    auto& e = s.episodes[i];
    if (e.scenario.empty()) throw std::invalid_argument(fmt::format("{}: episodes[{}].scenario is required", file, i));
    if (e.gates) check_gate(*e.gates, fmt::format("episodes[{}].gates", i));
    // Resolve now so a typo fails before any episode runs: a relative path is relative to the
    // suite file first (a suite anywhere can name its own scenarios), then to the shipped
    // layout's assets/scenarios, then a shipped name (or a path from the working directory).
    const fs::path here = fs::path(file).parent_path() / e.scenario;
    const fs::path rel = fs::path(file).parent_path() / ".." / "scenarios" / e.scenario;
    std::error_code ec;  // exists() throws on e.g. a name too long for a path
    try {
      if (fs::path(e.scenario).is_relative() && fs::is_regular_file(here, ec))
        e.scenario = here.lexically_normal().string();
      else
        e.scenario = fs::is_regular_file(rel, ec) ? rel.lexically_normal().string() : ResolveScenarioPath(e.scenario);
      for (const auto& o : e.set) ParseOverride(o);
    } catch (const std::invalid_argument& x) {
      throw std::invalid_argument(fmt::format("{}: episodes[{}]: {}", file, i, x.what()));
    }
  }
  // Two episodes with one name would write the same result folders, the later one over the
  // earlier (e.g. two variants of one scenario without `name:`).
  std::map<std::string, size_t> names;
  for (size_t i = 0; i < s.episodes.size(); ++i) {
    const auto& e = s.episodes[i];
    const std::string name = e.name.empty() ? fs::path(e.scenario).stem().string() : e.name;
    const auto [it, fresh] = names.emplace(name, i);
    if (!fresh)
      throw std::invalid_argument(fmt::format("{}: episodes[{}].name = {}: also the name of episodes[{}] (both would "
                                              "write its result folders); give one a distinct `name:`",
                                              file, i, name, it->second));
  }
  try {
    for (const auto& o : s.set) ParseOverride(o);
  } catch (const std::invalid_argument& x) {
    throw std::invalid_argument(fmt::format("{}: set: {}", file, x.what()));
  }
  return s;
}

namespace {
std::string CheckGateCriteria(const GateSpec& g, const json& summary);
}

std::string CheckGate(const GateSpec& g, const json& summary) {
  const std::string why = CheckGateCriteria(g, summary);
  if (!g.expect_failure) return why;
  if (summary.value("status", std::string("error")) == "error") return "episode error (expected a servo failure)";
  return why.empty() ? "expected the task to fail, but it met the gate" : "";
}

namespace {
std::string CheckGateCriteria(const GateSpec& g, const json& summary) {
  const std::string status = summary.value("status", std::string("error"));
  if (std::find(g.status.begin(), g.status.end(), status) == g.status.end()) {
    std::string allowed;
    for (const auto& s : g.status) allowed += (allowed.empty() ? "" : "|") + s;
    return fmt::format("status {} (expected {})", status, allowed);
  }
  const bool check_abs = g.max_final_shape_rmse > 0, check_red = g.min_reduction > 0;
  if (!check_abs && !check_red) return "";
  const double fin = NumOr(summary, "shape_rmse_m", "final"), ini = NumOr(summary, "shape_rmse_m", "initial");
  const double red = (std::isfinite(fin) && std::isfinite(ini) && ini > 0) ? 1.0 - fin / ini : NAN;
  if (check_abs && std::isfinite(fin) && fin <= g.max_final_shape_rmse) return "";
  if (check_red && std::isfinite(red) && red >= g.min_reduction) return "";
  return fmt::format("final true RMSE {} mm (gate ≤ {} mm or ≥ {:.0f} % reduction; got {:.0f} %)", Mm(fin),
                     Mm(g.max_final_shape_rmse), g.min_reduction * 100, std::isfinite(red) ? red * 100 : NAN);
}
}  // namespace

// With several controllers: one row per scenario (and seed), one column per controller, each
// cell "status, final true RMSE, time to the sustained threshold, total FPS".
static std::string ControllerTable(const std::vector<json>& summaries) {
  std::vector<std::string> ctrls, rows;
  std::map<std::pair<std::string, std::string>, std::string> cell;
  for (const json& s : summaries) {
    const std::string c = s.value("controller", std::string("arap"));
    const std::string r = fmt::format("{} (seed {})", s.value("scenario", std::string("?")), s.value("seed", 0u));
    if (std::find(ctrls.begin(), ctrls.end(), c) == ctrls.end()) ctrls.push_back(c);
    if (std::find(rows.begin(), rows.end(), r) == rows.end()) rows.push_back(r);
    const std::string st = s.value("status", std::string("error"));
    cell[{r, c}] = fmt::format("{} {} mm{}, {} fps", st == "converged" ? "✓" : "✗ " + st, Mm(NumOr(s, "shape_rmse_m", "final")),
                               st == "converged" ? fmt::format(" at {} s", Fixed(NumOr(s, "time_to_converged_s"), 1)) : "",
                               Fixed(NumOr(s, "fps", "total"), 0));
  }
  if (ctrls.size() < 2) return "";
  std::string md = "\n## Controllers\n\nStatus, final true shape RMSE, servo time to the sustained threshold, "
                   "track + servo FPS.\n\n| task |";
  for (const auto& c : ctrls) md += " " + c + " |";
  md += "\n|---|";
  for (size_t i = 0; i < ctrls.size(); ++i) md += "---|";
  md += "\n";
  for (const auto& r : rows) {
    md += "| " + r + " |";
    for (const auto& c : ctrls) md += " " + (cell.count({r, c}) ? cell[{r, c}] : std::string("–")) + " |";
    md += "\n";
  }
  md += "| converged |";
  for (const auto& c : ctrls) {
    int n = 0, total = 0;
    for (const json& s : summaries)
      if (s.value("controller", std::string("arap")) == c) ++total, n += s.value("status", std::string()) == "converged";
    md += fmt::format(" {} of {} |", n, total);
  }
  return md + "\n";
}

bool WriteSuiteSummary(const std::string& out, const std::string& suite_name, const std::vector<json>& summaries,
                       const std::vector<std::string>& fails, const SuiteProgress& progress) {
  std::ostringstream md;
  md << "# Suite `" << suite_name << "`\n\n";
  md << "| task | controller | seed | status | true RMSE [mm] init → final | first crossing / converged [s] "
        "| estimate [mm] init → final | FPS track / servo / total | jacobian | gate |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|\n";
  CsvTable csv({"task", "controller", "seed", "status", "estimate_rmse_initial_m", "estimate_rmse_final_m",
                "shape_rmse_initial_m", "shape_rmse_final_m", "tracking_rmse_mean_m", "tracking_rmse_max_m",
                "time_to_threshold_s", "time_to_converged_s", "steps", "fps_tracking", "fps_servoing", "fps_total",
                "jacobian", "gate_passed", "gate_message"});
  json failures = json::array();
  bool all = true;
  for (size_t i = 0; i < summaries.size(); ++i) {
    const json& s = summaries[i];
    const std::string task = s.value("task", s.value("scenario", std::string("?")));
    const bool pass = fails[i].empty();
    all = all && pass;
    if (!pass) failures.push_back({{"task", task}, {"seed", s.value("seed", 0u)}, {"reason", fails[i]}});
    const std::string controller = s.value("controller", std::string("arap"));
    const std::string jac = s.contains("jacobian") && s["jacobian"].is_string() ? s["jacobian"].get<std::string>() : "–";
    md << fmt::format("| {} | {}{} | {} | {} | {} → {} | {} / {} | {} → {} | {} / {} / {} | {} | {} |\n", task, controller,
                      s.value("privileged", false) ? " (privileged)" : "", s.value("seed", 0u),
                      s.value("status", std::string("error")), Mm(NumOr(s, "shape_rmse_m", "initial")),
                      Mm(NumOr(s, "shape_rmse_m", "final")), Fixed(NumOr(s, "time_to_threshold_s"), 2),
                      Fixed(NumOr(s, "time_to_converged_s"), 2), Mm(NumOr(s, "estimate_rmse_m", "initial")),
                      Mm(NumOr(s, "estimate_rmse_m", "final")), Fixed(NumOr(s, "fps", "tracking"), 0),
                      Fixed(NumOr(s, "fps", "servoing"), 0), Fixed(NumOr(s, "fps", "total"), 0), jac,
                      pass ? "pass" : "**FAIL**: " + fails[i]);
    csv.NewRow();
    csv.Add(task);
    csv.Add(controller);
    csv.Add(static_cast<long long>(s.value("seed", 0u)));
    csv.Add(s.value("status", std::string("error")));
    csv.Add(NumOr(s, "estimate_rmse_m", "initial"));
    csv.Add(NumOr(s, "estimate_rmse_m", "final"));
    csv.Add(NumOr(s, "shape_rmse_m", "initial"));
    csv.Add(NumOr(s, "shape_rmse_m", "final"));
    csv.Add(NumOr(s, "tracking_rmse_m", "mean"));
    csv.Add(NumOr(s, "tracking_rmse_m", "max"));
    csv.Add(NumOr(s, "time_to_threshold_s"));
    csv.Add(NumOr(s, "time_to_converged_s"));
    csv.Add(static_cast<long long>(s.value("steps", 0)));
    csv.Add(NumOr(s, "fps", "tracking"));
    csv.Add(NumOr(s, "fps", "servoing"));
    csv.Add(NumOr(s, "fps", "total"));
    csv.Add(jac);
    csv.Add(pass ? 1 : 0);
    csv.Add(fails[i]);
  }
  // An incomplete suite (interrupted, or episodes missing) never passes, whatever its rows say.
  const size_t planned = std::max(progress.planned, summaries.size());
  const bool complete = summaries.size() == planned;
  const bool passed = all && complete;
  std::string missing;
  for (size_t i = 0; i < progress.missing.size() && i < 10; ++i) missing += (i ? ", " : "") + progress.missing[i];
  if (progress.missing.size() > 10) missing += fmt::format(", … ({} more)", progress.missing.size() - 10);
  std::string head = fmt::format("Episodes: {} planned, {} finished", planned, summaries.size());
  if (progress.resumed) head += fmt::format(" ({} from an earlier run)", progress.resumed);
  if (!complete) head += fmt::format(", **{} missing**{}", planned - summaries.size(), missing.empty() ? "" : ": " + missing);
  md << "\n" << head << "\n";
  if (!complete)
    md << fmt::format("\nGates: **INCOMPLETE** ({} of {} planned episodes finished{}; {} of the finished passed)\n",
                      summaries.size(), planned, progress.interrupted ? ", interrupted" : "",
                      summaries.size() - failures.size());
  else
    md << fmt::format("\nGates: {} ({} of {} passed)\n", all ? "**passed**" : "**FAILED**",
                      summaries.size() - failures.size(), summaries.size());
  md << ControllerTable(summaries);
  WriteFileAtomic(out + "/summary.md", md.str());
  csv.Write(out + "/summary.csv");
  json missing_json = progress.missing;
  json j = {{"suite", suite_name},
            {"meta", ToJson(CollectProvenance())},
            {"episodes_planned", planned},
            {"episodes_finished", summaries.size()},
            {"episodes_resumed", progress.resumed},
            {"episodes_missing", missing_json},
            {"complete", complete},
            {"interrupted", progress.interrupted},
            {"episodes", summaries},
            {"gates", {{"passed", passed}, {"failures", failures}}}};
  WriteFileAtomic(out + "/summary.json", DumpJson(j));
  return passed;
}

namespace {

// "a.b[0].c" -> scalar text, for every leaf of a YAML tree (in document order).
void Flatten(const YAML::Node& n, const std::string& path, std::vector<std::pair<std::string, std::string>>* out) {
  if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it)
      Flatten(it->second, path.empty() ? it->first.Scalar() : path + "." + it->first.Scalar(), out);
  } else if (n.IsSequence()) {
    if (n.size() == 0) out->emplace_back(path, "[]");
    for (size_t i = 0; i < n.size(); ++i) Flatten(n[i], fmt::format("{}[{}]", path, i), out);
  } else {
    out->emplace_back(path, n.IsNull() ? "~" : n.Scalar());
  }
}

// "" when equal, else the first key (in the wanted scenario's order) whose value differs.
std::string FirstDifference(const std::string& wanted_yaml, const std::string& had_yaml) {
  std::vector<std::pair<std::string, std::string>> a, b;
  Flatten(YAML::Load(wanted_yaml), "", &a);
  Flatten(YAML::Load(had_yaml), "", &b);
  std::map<std::string, std::string> bm(b.begin(), b.end());
  for (const auto& [k, v] : a) {
    const auto it = bm.find(k);
    if (it == bm.end()) return fmt::format("{} (now {}, absent in the earlier run)", k, v);
    if (it->second != v) return fmt::format("{} (now {}, earlier {})", k, v, it->second);
  }
  std::map<std::string, std::string> am(a.begin(), a.end());
  for (const auto& [k, v] : b)
    if (!am.count(k)) return fmt::format("{} (earlier {}, absent now)", k, v);
  return "";
}

}  // namespace

bool WriteReport(const std::string& dir) { return RunPlotScript("report", dir); }

std::vector<SuiteCell> PlanSuite(const SuiteSpec& suite, const std::vector<std::string>& cli_set) {
  std::vector<SuiteCell> cells;
  const std::string file = suite.file.empty() ? "suite " + suite.name : suite.file;
  for (size_t ei = 0; ei < suite.episodes.size(); ++ei) {
    const auto& e = suite.episodes[ei];
    const std::vector<unsigned>& seeds = e.seeds.empty() ? suite.seeds : e.seeds;
    std::string name = e.name.empty() ? fs::path(e.scenario).stem().string() : e.name;
    for (unsigned seed : seeds) {
      SuiteCell c;
      CellJob& j = c.job;
      j.label = fmt::format("{} seed {}", name, seed);
      j.scenario_path = e.scenario;
      j.seed = seed;
      j.id = seeds.size() > 1 ? fmt::format("{}-s{}", name, seed) : name;
      // Every episode's resolved scenario is loaded now: a bad key or value in the last row
      // fails before the first episode runs, naming the row and where the override came from.
      std::vector<SourcedOverride> ov;
      // (The message starts with the suite file and the row; sources name the key within it.)
      for (size_t k = 0; k < suite.set.size(); ++k) ov.push_back({suite.set[k], fmt::format("set[{}]", k)});
      for (size_t k = 0; k < e.set.size(); ++k) ov.push_back({e.set[k], fmt::format("episodes[{}].set[{}]", ei, k)});
      for (const auto& x : cli_set) ov.push_back({x, "--set"});
      for (const auto& o : ov) j.set.push_back(o.text);
      ov.push_back({fmt::format("seed={}", seed), "seed"});
      try {
        j.requested_yaml = ToYaml(LoadScenarioWithSources(e.scenario, ov));
      } catch (const std::invalid_argument& x) {
        throw std::invalid_argument(fmt::format("{}: episodes[{}] ({}): {}", file, ei, j.label, x.what()));
      }
      c.gate = e.gates ? *e.gates : suite.gates;
      c.name = name;
      cells.push_back(std::move(c));
    }
  }
  return cells;
}

void CheckResumable(const std::vector<SuiteCell>& cells, const std::string& out_dir) {
  for (const auto& c : cells) {
    if (!CellFinished(out_dir, c.job.id)) continue;
    const fs::path had = fs::path(out_dir) / c.job.id / kRequestedScenarioFile;
    std::ifstream in(had);
    if (!in)
      throw std::invalid_argument(fmt::format("--resume: {}/{} holds no {} (its settings are unknown); rerun "
                                              "without --resume, or use another --out",
                                              out_dir, c.job.id, kRequestedScenarioFile));
    std::stringstream ss;
    ss << in.rdbuf();
    std::string diff;
    try {
      diff = FirstDifference(c.job.requested_yaml, ss.str());
    } catch (const YAML::Exception& e) {
      diff = fmt::format("(unreadable {}: {})", had.string(), e.what());
    }
    if (!diff.empty())
      throw std::invalid_argument(fmt::format("--resume: {}/{} was run with other settings: first differing key {}; "
                                              "rerun without --resume to replace it, or use another --out",
                                              out_dir, c.job.id, diff));
  }
}

int RunSuite(const SuiteSpec& suite, const SuiteRunOptions& opt) {
  const std::vector<SuiteCell> cells = PlanSuite(suite, opt.set);
  if (opt.resume) CheckResumable(cells, opt.out_dir);
  std::vector<size_t> mine;  // indices into cells run here
  if (opt.shard.empty()) {
    for (size_t k = 0; k < cells.size(); ++k) mine.push_back(k);
  } else {
    const auto [i, n] = ParseShard(opt.shard);
    mine = ShardIndices(cells.size(), i, n);
  }
  std::vector<CellJob> jobs;
  for (size_t k : mine) jobs.push_back(cells[k].job);
  CellPoolOptions po;
  po.out_dir = opt.out_dir;
  po.what = "suite " + suite.name;
  po.jobs = opt.jobs;
  po.timeout = suite.timeout;
  po.resume = opt.resume;
  po.plots = opt.plots;
  po.figures = opt.figures;
  const auto t0 = std::chrono::steady_clock::now();
  const CellPoolResult res = RunCells(jobs, po);
  // Tables hold the finished cells (all of them, unless interrupted; with a shard, also the
  // other shards' cells found finished in the folder).
  std::vector<std::optional<json>> found(cells.size());
  for (size_t j = 0; j < mine.size(); ++j) found[mine[j]] = res.summaries[j];
  if (!opt.shard.empty())
    for (size_t k = 0; k < cells.size(); ++k)
      if (!found[k] && CellFinished(opt.out_dir, cells[k].job.id)) try {
          found[k] = ReadJsonFile(opt.out_dir + "/" + cells[k].job.id + "/summary.json");
        } catch (const std::exception&) {
        }
  std::vector<json> summaries;
  std::vector<std::string> fails;
  SuiteProgress progress;
  progress.planned = cells.size();
  progress.resumed = res.resumed;
  progress.interrupted = res.signal != 0;
  for (size_t i = 0; i < cells.size(); ++i) {
    if (!found[i]) {
      progress.missing.push_back(cells[i].job.id);
      continue;
    }
    json s = *found[i];
    s["task"] = cells[i].name;
    s["folder"] = cells[i].job.id;
    fails.push_back(CheckGate(cells[i].gate, s));
    summaries.push_back(std::move(s));
  }
  const bool ok = WriteSuiteSummary(opt.out_dir, suite.name, summaries, fails, progress);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (res.signal) {
    std::cerr << fmt::format("suite {}: INCOMPLETE, interrupted after {}; {} of {} episodes in {}/summary.md; rerun "
                             "with --resume\n",
                             suite.name, FormatDuration(total), summaries.size(), jobs.size(), opt.out_dir);
    if (opt.report && opt.shard.empty()) WriteReport(opt.out_dir);
    return 128 + res.signal;
  }
  if (!opt.shard.empty()) {
    std::cerr << fmt::format("suite {} shard {}: {} episodes ran in {}; {} of {} finished in {} (a final `--resume` "
                             "run writes the whole table and judges the gates)\n",
                             suite.name, opt.shard, jobs.size(), FormatDuration(total), summaries.size(), cells.size(),
                             opt.out_dir);
    return 0;
  }
  if (opt.plots) RunPlotScript("suite", opt.out_dir);
  if (opt.report) WriteReport(opt.out_dir);
  std::cerr << fmt::format("suite {}: gates {} in {}; see {}/summary.md, {}/report.html\n", suite.name,
                           ok ? "passed" : "FAILED", FormatDuration(total), opt.out_dir, opt.out_dir);
  return ok ? 0 : 1;
}

}  // namespace sb::bench
