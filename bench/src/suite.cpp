// Suite runner: children `softbench run ...` (crash-isolated, own GL context each), a pool of
// at most `jobs` at a time, then the summary table and gates.
#include "softbench/bench/suite.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "softbench/bench/catalogue.h"
#include "softbench/bench/episode.h"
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

const std::vector<std::string> kStatuses = {"converged", "stalled", "diverged", "tracking_lost", "error"};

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

std::string SelfExe() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("softbench") : p.string();
}

struct Job {
  std::string name, scenario_path, dir;
  unsigned seed = 1;
  std::vector<std::string> set;
  GateSpec gate;
  pid_t pid = -1;
  std::chrono::steady_clock::time_point start;
  bool done = false;
  json summary;
};

std::string Hms(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const int t = static_cast<int>(s + 0.5);
  return t >= 60 ? fmt::format("{}m{:02d}s", t / 60, t % 60) : fmt::format("{}s", t);
}

pid_t Spawn(const Job& j) {
  std::vector<std::string> args = {SelfExe(), "run", j.scenario_path, "--out", j.dir, "--seed", std::to_string(j.seed)};
  for (const auto& s : j.set) {
    args.push_back("--set");
    args.push_back(s);
  }
  std::error_code ec;
  fs::create_directories(j.dir, ec);
  const std::string log = j.dir + "/log.txt";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

}  // namespace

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
  yamlio::Reader::ReadStruct(file, root, "", s);
  if (s.episodes.empty()) throw std::invalid_argument(file + ": episodes = []: a suite needs at least one episode");
  if (s.seeds.empty()) throw std::invalid_argument(file + ": seeds = []: need at least one seed");
  auto check_gate = [&](const GateSpec& g, const std::string& key) {
    for (size_t i = 0; i < g.status.size(); ++i)
      if (std::find(kStatuses.begin(), kStatuses.end(), g.status[i]) == kStatuses.end())
        throw std::invalid_argument(fmt::format("{}: {}.status[{}] = {}: must be one of converged, stalled, "
                                                "diverged, tracking_lost, error", file, key, i, g.status[i]));
  };
  check_gate(s.gates, "gates");
  for (size_t i = 0; i < s.episodes.size(); ++i) {
    auto& e = s.episodes[i];
    if (e.scenario.empty()) throw std::invalid_argument(fmt::format("{}: episodes[{}].scenario is required", file, i));
    if (e.gates) check_gate(*e.gates, fmt::format("episodes[{}].gates", i));
    // Resolve now so a typo fails before any episode runs.
    const fs::path rel = fs::path(file).parent_path() / ".." / "scenarios" / e.scenario;
    e.scenario = fs::exists(rel) ? rel.lexically_normal().string() : ResolveScenarioPath(e.scenario);
    for (const auto& o : e.set) ParseOverride(o);
  }
  for (const auto& o : s.set) ParseOverride(o);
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

bool WriteSuiteSummary(const std::string& out, const std::string& suite_name, const std::vector<json>& summaries,
                       const std::vector<std::string>& fails) {
  std::ostringstream md;
  md << "# Suite `" << suite_name << "`\n\n";
  md << "| task | seed | status | lattice RMSE [mm] init → final | true RMSE [mm] init → final | time to threshold [s] "
        "| FPS track / servo / total | jacobian | gate |\n";
  md << "|---|---|---|---|---|---|---|---|---|\n";
  CsvTable csv({"task", "seed", "status", "lattice_rmse_initial_m", "lattice_rmse_final_m", "shape_rmse_initial_m",
                "shape_rmse_final_m", "tracking_rmse_mean_m", "tracking_rmse_max_m", "time_to_threshold_s", "steps",
                "fps_tracking", "fps_servoing", "fps_total", "jacobian", "gate_passed", "gate_message"});
  json failures = json::array();
  bool all = true;
  for (size_t i = 0; i < summaries.size(); ++i) {
    const json& s = summaries[i];
    const std::string task = s.value("task", s.value("scenario", std::string("?")));
    const bool pass = fails[i].empty();
    all = all && pass;
    if (!pass) failures.push_back({{"task", task}, {"seed", s.value("seed", 0u)}, {"reason", fails[i]}});
    md << fmt::format("| {} | {} | {} | {} → {} | {} → {} | {} | {} / {} / {} | {} | {} |\n", task, s.value("seed", 0u),
                      s.value("status", std::string("error")), Mm(NumOr(s, "lattice_rmse_m", "initial")),
                      Mm(NumOr(s, "lattice_rmse_m", "final")), Mm(NumOr(s, "shape_rmse_m", "initial")),
                      Mm(NumOr(s, "shape_rmse_m", "final")), Fixed(NumOr(s, "time_to_threshold_s"), 2),
                      Fixed(NumOr(s, "fps", "tracking"), 0), Fixed(NumOr(s, "fps", "servoing"), 0),
                      Fixed(NumOr(s, "fps", "total"), 0), s.value("jacobian", std::string("?")),
                      pass ? "pass" : "**FAIL**: " + fails[i]);
    csv.NewRow();
    csv.Add(task);
    csv.Add(static_cast<long long>(s.value("seed", 0u)));
    csv.Add(s.value("status", std::string("error")));
    csv.Add(NumOr(s, "lattice_rmse_m", "initial"));
    csv.Add(NumOr(s, "lattice_rmse_m", "final"));
    csv.Add(NumOr(s, "shape_rmse_m", "initial"));
    csv.Add(NumOr(s, "shape_rmse_m", "final"));
    csv.Add(NumOr(s, "tracking_rmse_m", "mean"));
    csv.Add(NumOr(s, "tracking_rmse_m", "max"));
    csv.Add(NumOr(s, "time_to_threshold_s"));
    csv.Add(static_cast<long long>(s.value("steps", 0)));
    csv.Add(NumOr(s, "fps", "tracking"));
    csv.Add(NumOr(s, "fps", "servoing"));
    csv.Add(NumOr(s, "fps", "total"));
    csv.Add(s.value("jacobian", std::string("?")));
    csv.Add(pass ? 1 : 0);
    csv.Add(fails[i]);
  }
  md << fmt::format("\nGates: {} ({} of {} passed)\n", all ? "**passed**" : "**FAILED**",
                    summaries.size() - failures.size(), summaries.size());
  WriteFileAtomic(out + "/summary.md", md.str());
  csv.Write(out + "/summary.csv");
  json j = {{"suite", suite_name},
            {"meta", ToJson(CollectProvenance())},
            {"episodes", summaries},
            {"gates", {{"passed", all}, {"failures", failures}}}};
  WriteFileAtomic(out + "/summary.json", DumpJson(j));
  return all;
}

int RunSuite(const SuiteSpec& suite, const SuiteRunOptions& opt) {
  std::vector<Job> jobs;
  for (const auto& e : suite.episodes) {
    const std::vector<unsigned>& seeds = e.seeds.empty() ? suite.seeds : e.seeds;
    std::string name = e.name.empty() ? fs::path(e.scenario).stem().string() : e.name;
    for (unsigned seed : seeds) {
      Job j;
      j.name = name;
      j.scenario_path = e.scenario;
      j.seed = seed;
      j.dir = seeds.size() > 1 ? fmt::format("{}/{}-s{}", opt.out_dir, name, seed) : opt.out_dir + "/" + name;
      j.set = suite.set;
      j.set.insert(j.set.end(), e.set.begin(), e.set.end());
      j.set.insert(j.set.end(), opt.set.begin(), opt.set.end());
      j.gate = e.gates ? *e.gates : suite.gates;
      jobs.push_back(std::move(j));
    }
  }
  const int max_jobs = opt.jobs > 0 ? opt.jobs : std::max(1u, std::thread::hardware_concurrency());
  const bool tty = ::isatty(2);
  const auto t0 = std::chrono::steady_clock::now();
  std::cerr << fmt::format("suite {}: {} episodes, {} in parallel -> {}\n", suite.name, jobs.size(), max_jobs, opt.out_dir);
  size_t next = 0, finished = 0;
  int running = 0;
  double busy_seconds = 0;
  auto finish = [&](Job& j, int wstatus) {
    j.done = true;
    --running;
    ++finished;
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - j.start).count();
    busy_seconds += secs;
    try {
      j.summary = ReadJsonFile(j.dir + "/summary.json");
    } catch (const std::exception&) {
      Scenario s;
      s.name = j.name;
      s.seed = j.seed;
      j.summary = EmptySummary(s);
      j.summary["message"] =
          WIFSIGNALED(wstatus) ? fmt::format("episode process killed by signal {} (see log.txt)", WTERMSIG(wstatus))
                               : fmt::format("episode process exited {} without summary.json (see log.txt)",
                                             WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1);
      try {
        WriteFileAtomic(j.dir + "/summary.json", DumpJson(j.summary));
      } catch (const std::exception&) {
      }
    }
    j.summary["task"] = j.name;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = (jobs.size() - finished) * (busy_seconds / finished) / max_jobs;
    std::cerr << fmt::format("[{}/{}] {} seed {}: {} (true RMSE {} → {} mm) in {:.1f} s{}\n", finished, jobs.size(),
                             j.name, j.seed, j.summary.value("status", std::string("error")),
                             Mm(NumOr(j.summary, "shape_rmse_m", "initial")), Mm(NumOr(j.summary, "shape_rmse_m", "final")),
                             secs, tty ? fmt::format(", elapsed {}, ETA {}", Hms(elapsed), Hms(eta)) : fmt::format(", elapsed {}", Hms(elapsed)));
  };
  while (finished < jobs.size()) {
    while (running < max_jobs && next < jobs.size()) {
      Job& j = jobs[next++];
      j.start = std::chrono::steady_clock::now();
      j.pid = Spawn(j);
      ++running;
    }
    int wstatus = 0;
    const pid_t pid = ::waitpid(-1, &wstatus, WNOHANG);
    if (pid > 0) {
      for (auto& j : jobs)
        if (j.pid == pid && !j.done) finish(j, wstatus);
      continue;
    }
    // Per-episode wall-time cap: kill the child; its cell becomes "error".
    for (auto& j : jobs) {
      if (j.done || j.pid <= 0) continue;
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - j.start).count();
      if (secs > suite.timeout) ::kill(j.pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::vector<json> summaries;
  std::vector<std::string> fails;
  for (auto& j : jobs) {
    summaries.push_back(j.summary);
    fails.push_back(CheckGate(j.gate, j.summary));
  }
  const bool ok = WriteSuiteSummary(opt.out_dir, suite.name, summaries, fails);
  if (opt.plots) RunPlotScript("suite", opt.out_dir);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << fmt::format("suite {}: gates {} in {}; see {}/summary.md\n", suite.name, ok ? "passed" : "FAILED",
                           Hms(total), opt.out_dir);
  return ok ? 0 : 1;
}

}  // namespace sb::bench
