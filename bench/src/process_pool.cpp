// Child-process cell runner (see process_pool.h): fork/exec `softbench run`, a pool of at most
// `jobs` children, temp folder + rename per cell, timeouts, SIGINT/SIGTERM.
#include "softbench/bench/process_pool.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <thread>

#include <fmt/format.h>

#include "softbench/bench/episode.h"
#include "softbench/bench/results_io.h"

namespace sb::bench {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string SelfExe() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("softbench") : p.string();
}

double NumAt(const json& j, const char* a, const char* b) {
  if (!j.contains(a) || !j[a].is_object() || !j[a].contains(b) || !j[a][b].is_number()) return NAN;
  return j[a][b].get<double>();
}
std::string Mm(double v) { return std::isfinite(v) ? fmt::format("{:.1f}", v * 1e3) : "–"; }

struct Running {
  size_t index = 0;
  pid_t pid = -1;
  std::string tmp;
  Clock::time_point start;
  bool timed_out = false;
};

// The episode's own wall-time cap (status "timeout", partial steps.csv and summary kept);
// the pool kills the child only if it overruns this by a grace period (a hung child).
double KillAfter(double timeout) { return timeout * 1.1 + 30.0; }

pid_t Spawn(const CellJob& j, const std::string& tmp, bool plots, bool figures, double timeout) {
  std::vector<std::string> args = {SelfExe(), "run", j.scenario_path, "--out", tmp, "--seed", std::to_string(j.seed),
                                   "--timeout", fmt::format("{}", timeout)};
  if (!plots) args.push_back("--no-plots");
  if (!figures) args.push_back("--no-figures");
  for (const auto& s : j.set) {
    args.push_back("--set");
    args.push_back(s);
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (!j.requested_yaml.empty()) WriteFileAtomic(tmp + "/" + kRequestedScenarioFile, j.requested_yaml);
  const std::string log = tmp + "/log.txt";
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Die with the parent (kill -9 of the suite must not leave episodes writing into temp
    // folders that a --resume is about to delete).
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(126);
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

// The child's summary, or an "error" summary saying why there is none (written into tmp).
json CollectSummary(const CellJob& j, const Running& r, int wstatus, double timeout) {
  const std::string path = r.tmp + "/summary.json";
  const bool clean_exit = WIFEXITED(wstatus) && (WEXITSTATUS(wstatus) == 0 || WEXITSTATUS(wstatus) == 3);
  if (clean_exit && !r.timed_out) {
    try {
      return ReadJsonFile(path);
    } catch (const std::exception&) {
    }
  }
  Scenario s;
  s.name = fs::path(j.scenario_path).stem().string();
  s.seed = j.seed;
  for (const auto& o : j.set)  // the controller the cell asked for (the tables group by it)
    if (const Override ov = ParseOverride(o); ov.path == "controller.name") s.controller.name = ov.value;
  json sum = EmptySummary(s);
  if (r.timed_out)
    sum["message"] = fmt::format("episode overran its {} s wall-time cap by the grace period and was killed (see log.txt)", timeout);
  else if (WIFEXITED(wstatus) && (WEXITSTATUS(wstatus) == 128 + SIGINT || WEXITSTATUS(wstatus) == 128 + SIGTERM))
    sum["message"] = fmt::format("episode process interrupted by signal {} (see log.txt)", WEXITSTATUS(wstatus) - 128);
  else if (WIFSIGNALED(wstatus))
    sum["message"] = fmt::format("episode process killed by signal {} (see log.txt)", WTERMSIG(wstatus));
  else
    sum["message"] = fmt::format("episode process exited {} without a summary.json (see log.txt)",
                                 WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1);
  try {
    WriteFileAtomic(path, DumpJson(sum));
  } catch (const std::exception&) {
  }
  return sum;
}

// tmp -> final, replacing an older folder of the same cell (a rerun without --resume).
void Publish(const std::string& tmp, const std::string& final_dir) {
  std::error_code ec;
  fs::remove_all(final_dir, ec);
  fs::rename(tmp, final_dir, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot rename {} into place: {}", final_dir, tmp, ec.message()));
}

}  // namespace

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void OnStopSignal(int sig) { g_signal = sig; }
}  // namespace

StopSignals::StopSignals(bool second_kills) {
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sa.sa_flags = second_kills ? SA_RESETHAND : 0;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, &old_int_);
  ::sigaction(SIGTERM, &sa, &old_term_);
}
StopSignals::~StopSignals() {
  ::sigaction(SIGINT, &old_int_, nullptr);
  ::sigaction(SIGTERM, &old_term_, nullptr);
}
int StopSignals::Caught() { return g_signal; }

std::pair<int, int> ParseShard(const std::string& text) {
  const auto slash = text.find('/');
  int i = 0, n = 0;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    size_t p1 = 0, p2 = 0;
    i = std::stoi(text.substr(0, slash), &p1);
    n = std::stoi(text.substr(slash + 1), &p2);
    if (p1 != slash || p2 != text.size() - slash - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard " + text + ": expected i/N with 1 <= i <= N, e.g. 2/8");
  }
  if (n < 1 || i < 1 || i > n) throw std::invalid_argument("--shard " + text + ": expected i/N with 1 <= i <= N");
  return {i, n};
}

std::vector<size_t> ShardIndices(size_t num_cells, int i, int n) {
  if (n < 1 || i < 1 || i > n) throw std::invalid_argument(fmt::format("shard {}/{}: expected 1 <= i <= N", i, n));
  std::vector<size_t> out;
  for (size_t k = 0; k < num_cells; ++k)
    if (static_cast<int>(k % static_cast<size_t>(n)) == i - 1) out.push_back(k);
  return out;
}

std::string FormatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const int t = static_cast<int>(s + 0.5);
  return t >= 60 ? fmt::format("{}m{:02d}s", t / 60, t % 60) : fmt::format("{}s", t);
}

bool CellFinished(const std::string& out_dir, const std::string& id) {
  std::error_code ec;
  return fs::is_regular_file(fs::path(out_dir) / id / "summary.json", ec);
}

size_t RemoveStaleCellTemps(const std::string& out_dir, const std::vector<std::string>& ids) {
  size_t n = 0;
  std::error_code ec;
  if (!fs::is_directory(out_dir, ec)) return 0;
  for (const auto& e : fs::directory_iterator(out_dir, ec)) {
    const std::string name = e.path().filename().string();
    const auto pos = name.rfind(".tmp-");
    if (pos == std::string::npos || !e.is_directory()) continue;
    const std::string id = name.substr(0, pos);
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) continue;
    fs::remove_all(e.path(), ec);
    ++n;
  }
  return n;
}

CellPoolResult RunCells(const std::vector<CellJob>& jobs, const CellPoolOptions& opt) {
  CellPoolResult res;
  res.summaries.resize(jobs.size());
  std::vector<std::string> ids;
  for (const auto& j : jobs) ids.push_back(j.id);
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  const size_t stale = RemoveStaleCellTemps(opt.out_dir, ids);
  std::vector<size_t> todo;
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (opt.resume && CellFinished(opt.out_dir, jobs[i].id)) {
      try {
        res.summaries[i] = ReadJsonFile(opt.out_dir + "/" + jobs[i].id + "/summary.json");
        ++res.resumed;
        continue;
      } catch (const std::exception&) {  // unreadable: run it again
      }
    }
    todo.push_back(i);
  }
  const int max_jobs = opt.jobs > 0 ? opt.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::cerr << fmt::format("{}: {} cells, {} in parallel -> {}", opt.what, jobs.size(), max_jobs, opt.out_dir);
  if (opt.resume) std::cerr << fmt::format(" (resume: {} finished, {} to run, {} stale temp folders removed)", res.resumed,
                                           todo.size(), stale);
  std::cerr << "\n";

  StopSignals signals;
  const auto t0 = Clock::now();
  std::vector<Running> running;
  size_t next = 0, finished = 0;
  double busy_seconds = 0;
  while (finished < todo.size()) {
    if (g_signal) break;
    while (static_cast<int>(running.size()) < max_jobs && next < todo.size()) {
      Running r;
      r.index = todo[next++];
      r.tmp = fmt::format("{}/{}.tmp-{}", opt.out_dir, jobs[r.index].id, ::getpid());
      r.start = Clock::now();
      r.pid = Spawn(jobs[r.index], r.tmp, opt.plots, opt.figures, opt.timeout);
      running.push_back(r);
    }
    int wstatus = 0;
    const pid_t pid = ::waitpid(-1, &wstatus, WNOHANG);
    if (pid > 0) {
      auto it = std::find_if(running.begin(), running.end(), [&](const Running& r) { return r.pid == pid; });
      if (it == running.end()) continue;
      const Running r = *it;
      running.erase(it);
      // A child killed by SIGINT/SIGTERM was interrupted with us (Ctrl-C hits the process group).
      // `softbench run` catches them and exits 128 + signal after writing an "interrupted" summary.
      const bool interrupted =
          (WIFSIGNALED(wstatus) && (WTERMSIG(wstatus) == SIGINT || WTERMSIG(wstatus) == SIGTERM)) ||
          (WIFEXITED(wstatus) && (WEXITSTATUS(wstatus) == 128 + SIGINT || WEXITSTATUS(wstatus) == 128 + SIGTERM));
      // Our own handler may not have run yet when the child's death is seen: give it a moment,
      // so that an interrupted cell is never recorded as a finished "error" cell.
      if (interrupted && !g_signal) std::this_thread::sleep_for(std::chrono::milliseconds(200));
      if (g_signal) {
        fs::remove_all(r.tmp, ec);
        break;
      }
      const CellJob& j = jobs[r.index];
      const double secs = std::chrono::duration<double>(Clock::now() - r.start).count();
      json sum = CollectSummary(j, r, wstatus, opt.timeout);
      Publish(r.tmp, opt.out_dir + "/" + j.id);
      res.summaries[r.index] = sum;
      ++finished;
      busy_seconds += secs;
      const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
      const double eta = (todo.size() - finished) * (busy_seconds / finished) / max_jobs;
      std::cerr << fmt::format("[{}/{}] {}: {} (true RMSE {} → {} mm) in {:.1f} s, elapsed {}, ETA {}\n",
                               finished + res.resumed, jobs.size(), j.label, sum.value("status", std::string("error")),
                               Mm(NumAt(sum, "shape_rmse_m", "initial")), Mm(NumAt(sum, "shape_rmse_m", "final")), secs,
                               FormatDuration(elapsed), FormatDuration(eta));
      continue;
    }
    // Per-cell wall-time cap: kill the child; its cell becomes "error".
    for (auto& r : running) {
      const double secs = std::chrono::duration<double>(Clock::now() - r.start).count();
      if (secs > KillAfter(opt.timeout) && !r.timed_out) {
        r.timed_out = true;
        ::kill(r.pid, SIGKILL);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (g_signal) {
    res.signal = g_signal;
    for (auto& r : running) ::kill(r.pid, SIGKILL);
    for (auto& r : running) {
      int ws = 0;
      ::waitpid(r.pid, &ws, 0);
      fs::remove_all(r.tmp, ec);
    }
    std::cerr << fmt::format("{}: interrupted by signal {}: {} cells in flight discarded, {} of {} finished\n", opt.what,
                             res.signal, running.size(), finished + res.resumed, jobs.size());
  }
  return res;
}

}  // namespace sb::bench
