// Sweep files: parsing and validation, the cartesian plan (cell ids, shards) and the runner.
// Tables and merge live in sweep_table.cpp.
#include "softbench/bench/sweep.h"

#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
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
void Describe(Ar& ar, GateSpec& g);  // suite.cpp (instantiated there for the reader)

namespace fs = std::filesystem;

// The fixed-schema part of a sweep file; `parameters` and `zip` are free-form maps read by hand.
// (Not in the anonymous namespace: the archive finds Describe by argument-dependent lookup.)
struct SweepFields {
  std::string name = "sweep";
  std::string description;
  std::string scenario;
  std::vector<std::string> scenarios;
  std::vector<unsigned> seeds = {1};
  std::vector<std::string> set;
  double timeout = 900.0;
  GateSpec gates;
};

template <class Ar>
void Describe(Ar& ar, SweepFields& s) {
  ar.Field("name", s.name);
  ar.Field("description", s.description);
  ar.Field("scenario", s.scenario);
  ar.Field("scenarios", s.scenarios);
  ar.Field("seeds", s.seeds);
  ar.Field("set", s.set);
  ar.Field("timeout", s.timeout, yamlio::Positive());
  ar.Field("gates", s.gates);
}

namespace {

const std::vector<std::string> kTopKeys = {"name", "description", "scenario", "scenarios", "seeds", "set",
                                           "parameters", "zip", "timeout", "gates"};

[[noreturn]] void Fail(const std::string& file, const std::string& path, const std::string& value,
                       const std::string& expected) {
  throw std::invalid_argument(fmt::format("{}: {} = {}: {}", file, path, value, expected));
}

// A map key as a string; a non-scalar key (YAML `? [a, b]: ...`) is an error at `where`.
std::string KeyOf(const std::string& file, const std::string& where, const YAML::Node& key) {
  if (!key.IsScalar()) Fail(file, where, yamlio::FlowText(key), "expected a plain key name");
  return key.Scalar();
}

void RejectUnknownTop(const std::string& file, const YAML::Node& root) {
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string k = KeyOf(file, "(top level)", it->first);
    if (std::find(kTopKeys.begin(), kTopKeys.end(), k) != kTopKeys.end()) continue;
    std::string best;
    int best_d = 1 << 30;
    for (const auto& kk : kTopKeys) {
      const int d = EditDistance(k, kk);
      if (d < best_d) best_d = d, best = kk;
    }
    std::string msg = fmt::format("{}: unknown key '{}'", file, k);
    if (best_d <= std::max<int>(2, static_cast<int>(k.size()) / 3)) msg += fmt::format(" (did you mean '{}'?)", best);
    else msg += "; known keys: name, description, scenario, scenarios, seeds, set, parameters, zip, timeout, gates";
    throw std::invalid_argument(msg);
  }
}

// One swept value: a scalar or flow list becomes the --set text; ~ means "leave unset".
std::optional<std::string> ValueText(const std::string& file, const std::string& path, const YAML::Node& n) {
  if (n.IsNull()) return std::nullopt;
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) return yamlio::FlowText(n);
  Fail(file, path, yamlio::FlowText(n), "expected a value (number, string, flow list) or ~ for 'unset'");
}

void CheckKey(const std::string& file, const std::string& where, const std::string& key,
              std::set<std::string>& seen) {
  if (key.empty() || key.find('=') != std::string::npos || key.find(' ') != std::string::npos)
    Fail(file, where, key, "expected a scenario key path like object.stiffness.youngs_modulus");
  if (key == "seed") Fail(file, where, key, "sweep seeds with the top-level `seeds:` list");
  if (!seen.insert(key).second) Fail(file, where, key, "key swept twice (in parameters and/or zip groups)");
}

std::vector<std::optional<std::string>> ReadList(const std::string& file, const std::string& path, const YAML::Node& n) {
  if (!n.IsSequence()) Fail(file, path, yamlio::FlowText(n), "expected a list of values");
  if (n.size() == 0) Fail(file, path, "[]", "needs at least one value");
  std::vector<std::optional<std::string>> out;
  for (size_t i = 0; i < n.size(); ++i) out.push_back(ValueText(file, fmt::format("{}[{}]", path, i), n[i]));
  return out;
}

std::string ResolveScenarioFor(const std::string& sweep_file, const std::string& s) {
  const fs::path rel = fs::path(sweep_file).parent_path() / ".." / "scenarios" / s;
  if (fs::exists(rel) && fs::is_regular_file(rel)) return rel.lexically_normal().string();
  const fs::path rel_yaml = fs::path(sweep_file).parent_path() / ".." / "scenarios" / (s + ".yaml");
  if (fs::exists(rel_yaml)) return rel_yaml.lexically_normal().string();
  return ResolveScenarioPath(s);
}

std::vector<Override> ToOverrides(const std::vector<std::string>& set) {
  std::vector<Override> out;
  for (const auto& s : set) out.push_back(ParseOverride(s));
  return out;
}

// Overrides of one axis level (unset values skipped).
void AppendLevel(const SweepAxis& a, size_t level, std::vector<std::string>& out) {
  for (size_t k = 0; k < a.keys.size(); ++k)
    if (a.values[level][k]) out.push_back(a.keys[k] + "=" + *a.values[level][k]);
}

void ValidateScenarios(const SweepSpec& s, const std::vector<std::string>& zip_names,
                       const std::vector<std::string>& extra) {
  for (const auto& path : s.scenarios) {
    std::vector<std::string> base = s.set;
    base.insert(base.end(), extra.begin(), extra.end());
    try {
      LoadScenario(path, ToOverrides(base));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(fmt::format("{}: set: {}", s.file, e.what()));
    }
    // Each value alone first, so the message names the swept key and value.
    for (size_t a = 0; a < s.axes.size(); ++a) {
      const SweepAxis& ax = s.axes[a];
      for (size_t l = 0; l < ax.values.size(); ++l) {
        std::vector<std::string> ov = s.set;
        AppendLevel(ax, l, ov);
        ov.insert(ov.end(), extra.begin(), extra.end());
        try {
          LoadScenario(path, ToOverrides(ov));
        } catch (const std::invalid_argument& e) {
          std::string what;
          for (size_t k = 0; k < ax.keys.size(); ++k)
            what += fmt::format("{}{}{}[{}] = {}", k ? ", " : "", zip_names[a], ax.keys[k], l,
                                ax.values[l][k] ? *ax.values[l][k] : "~");
          throw std::invalid_argument(fmt::format("{}: {}: {}", s.file, what, e.what()));
        }
      }
    }
  }
}

}  // namespace

std::string SanitizeId(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '+' || c == '-' || c == '=')
      out += c;
    else if (c == ' ' || c == '[' || c == ']' || c == '{' || c == '}' || c == '"' || c == '\'')
      continue;
    else
      out += '-';
  }
  return out.empty() ? "-" : out;
}

SweepSpec ParseSweep(const std::string& text, const std::string& file, const std::vector<std::string>& extra_set,
                     bool validate_scenarios) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(fmt::format("{}:{}:{}: malformed YAML: {}", file, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  if (!root.IsMap()) Fail(file, "<root>", yamlio::FlowText(root), "expected a mapping of keys (name, scenario, parameters, ...)");
  RejectUnknownTop(file, root);
  YAML::Node fixed = YAML::Clone(root);
  fixed.remove("parameters");
  fixed.remove("zip");
  SweepFields f;
  try {
    yamlio::Reader::ReadStruct(file, fixed, "", f);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(fmt::format("{}:{}:{}: {}", file, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  ValidateGate(f.gates, file, "gates");
  SweepSpec s;
  s.file = file;
  s.name = f.name;
  s.description = f.description;
  s.seeds = f.seeds;
  s.set = f.set;
  s.timeout = f.timeout;
  s.gates = f.gates;
  if (SanitizeId(s.name) != s.name) Fail(file, "name", s.name, "use letters, digits and . _ + - only (it names a folder)");
  if (!f.scenario.empty() && !f.scenarios.empty())
    Fail(file, "scenarios", yamlio::FlowText(root["scenarios"]), "give either `scenario` or `scenarios`, not both");
  std::vector<std::string> names = f.scenarios;
  if (!f.scenario.empty()) names.push_back(f.scenario);
  if (names.empty()) Fail(file, "scenario", "(missing)", "name the scenario to sweep (`scenario: T2.1`)");
  for (size_t i = 0; i < names.size(); ++i) {
    try {
      s.scenarios.push_back(ResolveScenarioFor(file, names[i]));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(fmt::format("{}: scenario{} = {}: {}", file,
                                              f.scenario.empty() ? fmt::format("s[{}]", i) : "", names[i], e.what()));
    }
  }
  std::set<std::string> stems;
  for (const auto& p : s.scenarios)
    if (!stems.insert(fs::path(p).stem().string()).second)
      Fail(file, "scenarios", fs::path(p).stem().string(), "listed twice");
  if (s.seeds.empty()) Fail(file, "seeds", "[]", "need at least one seed");
  for (size_t i = 0; i < s.set.size(); ++i) {
    try {
      ParseOverride(s.set[i]);
    } catch (const std::invalid_argument& e) {
      Fail(file, fmt::format("set[{}]", i), s.set[i], "expected key.path=value");
    }
  }

  std::set<std::string> seen;
  std::vector<std::string> axis_names;  // message prefix per axis ("parameters." / "zip[0].")
  const YAML::Node params = root["parameters"];
  if (params && !params.IsNull()) {
    if (!params.IsMap()) Fail(file, "parameters", yamlio::FlowText(params), "expected a map from scenario key path to a list of values");
    for (auto it = params.begin(); it != params.end(); ++it) {
      const std::string key = KeyOf(file, "parameters", it->first);
      CheckKey(file, "parameters", key, seen);
      SweepAxis a;
      a.keys = {key};
      for (auto& v : ReadList(file, "parameters." + key, it->second)) a.values.push_back({v});
      s.axes.push_back(std::move(a));
      axis_names.push_back("parameters.");
    }
  }
  const YAML::Node zip = root["zip"];
  if (zip && !zip.IsNull()) {
    if (!zip.IsSequence()) Fail(file, "zip", yamlio::FlowText(zip), "expected a list of groups {key: [values], key2: [values]}");
    for (size_t g = 0; g < zip.size(); ++g) {
      const std::string where = fmt::format("zip[{}]", g);
      if (!zip[g].IsMap() || zip[g].size() == 0) Fail(file, where, yamlio::FlowText(zip[g]), "expected a map {key: [values], ...}");
      SweepAxis a;
      std::vector<std::vector<std::optional<std::string>>> cols;
      for (auto it = zip[g].begin(); it != zip[g].end(); ++it) {
        const std::string key = KeyOf(file, where, it->first);
        CheckKey(file, where, key, seen);
        a.keys.push_back(key);
        cols.push_back(ReadList(file, where + "." + key, it->second));
        if (cols.back().size() != cols.front().size())
          Fail(file, where + "." + key, yamlio::FlowText(it->second),
               fmt::format("has {} values but {} has {}: zipped lists must have the same length", cols.back().size(),
                           a.keys.front(), cols.front().size()));
      }
      for (size_t l = 0; l < cols.front().size(); ++l) {
        std::vector<std::optional<std::string>> level;
        for (const auto& c : cols) level.push_back(c[l]);
        a.values.push_back(std::move(level));
      }
      s.axes.push_back(std::move(a));
      axis_names.push_back(where + ".");
    }
  }
  if (const size_t n = CountCells(s); n > kMaxSweepCells)
    Fail(file, "parameters", n == SIZE_MAX ? std::string("(overflow)") : std::to_string(n) + " cells",
         fmt::format("scenarios × values × seeds exceeds the limit of {} cells per sweep (split it)", kMaxSweepCells));
  if (validate_scenarios) {
    ValidateScenarios(s, axis_names, extra_set);
    // Then every cell's full combination (cross-field rules between swept keys).
    for (const auto& c : MakePlan(s, extra_set).cells) {
      if (c.seed != s.seeds.front()) continue;  // seeds are the innermost loop: same overrides
      try {
        LoadScenario(c.scenario_path, ToOverrides(c.overrides));
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(fmt::format("{}: cell {}: {}", file, c.id, e.what()));
      }
    }
  }
  return s;
}

SweepSpec LoadSweep(const std::string& file, const std::vector<std::string>& extra_set) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file + ": cannot open sweep file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseSweep(ss.str(), file, extra_set, true);
}

std::vector<std::string> ParameterKeys(const SweepSpec& spec) {
  std::vector<std::string> keys;
  for (const auto& a : spec.axes) keys.insert(keys.end(), a.keys.begin(), a.keys.end());
  return keys;
}

size_t CountCells(const SweepSpec& spec) {
  size_t n = spec.scenarios.size();
  auto mul = [&n](size_t k) { n = (k != 0 && n > SIZE_MAX / k) ? SIZE_MAX : n * k; };
  for (const auto& a : spec.axes) mul(a.values.size());
  mul(spec.seeds.size());
  return n;
}

SweepPlan MakePlan(const SweepSpec& spec, const std::vector<std::string>& extra_set) {
  if (const size_t n = CountCells(spec); n > kMaxSweepCells)
    throw std::invalid_argument(fmt::format("sweep {}: {} cells exceed the limit of {} per sweep", spec.name,
                                            n == SIZE_MAX ? std::string("(overflow)") : std::to_string(n),
                                            kMaxSweepCells));
  SweepPlan plan;
  plan.name = spec.name;
  plan.description = spec.description;
  plan.keys = ParameterKeys(spec);
  plan.gates = spec.gates;
  // Short column names for ids: the last path component, unless two keys share it.
  std::map<std::string, int> last_count;
  auto last = [](const std::string& k) { return k.substr(k.find_last_of('.') + 1); };
  for (const auto& k : plan.keys) ++last_count[last(k)];
  std::vector<std::string> short_names;
  for (const auto& k : plan.keys) short_names.push_back(last_count[last(k)] > 1 ? k : last(k));

  size_t levels = 1;
  for (const auto& a : spec.axes) levels *= a.values.size();
  std::set<std::string> ids;
  for (const auto& path : spec.scenarios) {
    for (size_t combo = 0; combo < levels; ++combo) {
      // Mixed radix, first axis slowest.
      std::vector<size_t> level(spec.axes.size());
      size_t rest = combo;
      for (size_t a = spec.axes.size(); a-- > 0;) {
        level[a] = rest % spec.axes[a].values.size();
        rest /= spec.axes[a].values.size();
      }
      for (unsigned seed : spec.seeds) {
        SweepCell c;
        c.index = plan.cells.size();
        c.scenario_path = path;
        c.scenario = fs::path(path).stem().string();
        c.seed = seed;
        c.overrides = spec.set;
        std::string id = c.scenario;
        size_t col = 0;
        for (size_t a = 0; a < spec.axes.size(); ++a) {
          const SweepAxis& ax = spec.axes[a];
          AppendLevel(ax, level[a], c.overrides);
          for (size_t k = 0; k < ax.keys.size(); ++k, ++col) {
            c.values.push_back(ax.values[level[a]][k]);
            if (c.values.back()) id += "_" + short_names[col] + "=" + *c.values.back();
          }
        }
        c.overrides.insert(c.overrides.end(), extra_set.begin(), extra_set.end());
        id = SanitizeId(id + fmt::format("_s{}", seed));
        // Two cells can sanitise alike ("a b" vs "a-b"): the index keeps ids unique and stable.
        if (!ids.insert(id).second) {
          id += fmt::format("_{}", c.index);
          ids.insert(id);
        }
        c.id = id;
        plan.cells.push_back(std::move(c));
      }
    }
  }
  return plan;
}

std::string ResolveSweepPath(const std::string& s) {
  if (fs::exists(s) && fs::is_regular_file(s)) return s;
  const fs::path dir = fs::path(AssetsDir()) / "sweeps";
  if (fs::exists(dir / (s + ".yaml"))) return (dir / (s + ".yaml")).string();
  std::string best;
  int best_d = 1 << 30;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".yaml") continue;
    const int d = EditDistance(s, e.path().stem().string());
    if (d < best_d) best_d = d, best = e.path().stem().string();
  }
  std::string msg = "sweep '" + s + "': no such file or shipped name in " + dir.string();
  if (!best.empty() && best_d <= 2) msg += " (did you mean '" + best + "'?)";
  throw std::invalid_argument(msg);
}

bool SamePlanCells(const SweepPlan& a, const SweepPlan& b);  // sweep_table.cpp

int RunSweep(const SweepSpec& spec, const SweepRunOptions& opt) {
  const SweepPlan plan = MakePlan(spec, opt.set);
  const std::string out = opt.out_dir.empty() ? "results/" + spec.name : opt.out_dir;
  std::vector<size_t> mine;
  std::string shard_text;
  if (opt.shard.empty()) {
    for (size_t k = 0; k < plan.cells.size(); ++k) mine.push_back(k);
  } else {
    const auto [i, n] = ParseShard(opt.shard);
    mine = ShardIndices(plan.cells.size(), i, n);
    shard_text = fmt::format("{}/{}", i, n);
  }
  std::vector<std::string> my_ids;
  for (size_t k : mine) my_ids.push_back(plan.cells[k].id);

  // The folder must hold this plan (or nothing); finished cells need --resume or --force.
  const std::string plan_file = out + "/sweep.plan.json";
  std::error_code ec;
  if (fs::exists(plan_file) && !opt.force) {
    const SweepPlan old = SweepPlan::FromJson(ReadJsonFile(plan_file), plan_file);
    if (!SamePlanCells(old, plan))
      throw std::invalid_argument(fmt::format("{}: holds a different sweep plan ({} cells of '{}'); use another --out "
                                              "or --force to start over", out, old.cells.size(), old.name));
  }
  size_t existing = 0;
  for (const auto& id : my_ids) existing += CellFinished(out, id) ? 1 : 0;
  if (existing > 0 && !opt.resume && !opt.force)
    throw std::invalid_argument(fmt::format("{}: already holds {} finished cells of this sweep; --resume continues it, "
                                            "--force starts over", out, existing));
  if (opt.force && !opt.resume)
    for (const auto& id : my_ids) fs::remove_all(fs::path(out) / id, ec);
  fs::create_directories(out, ec);
  WriteFileAtomic(plan_file, DumpJson(plan.ToJson()));

  std::vector<CellJob> jobs;
  for (size_t k : mine) {
    const SweepCell& c = plan.cells[k];
    jobs.push_back({c.id, c.id, c.scenario_path, c.seed, c.overrides});
  }
  CellPoolOptions po;
  po.out_dir = out;
  po.what = fmt::format("sweep {}{}", spec.name, shard_text.empty() ? "" : " shard " + shard_text);
  po.jobs = opt.jobs;
  po.timeout = spec.timeout;
  po.resume = opt.resume;
  po.plots = false;  // per-episode plots: the sweep plots are the point (and ~2 s per cell)
  po.figures = opt.figures;
  const auto t0 = std::chrono::steady_clock::now();
  const CellPoolResult res = RunCells(jobs, po);

  // Table: this run's cells plus any other finished cell of the plan in the folder (shards
  // sharing one folder then see the union).
  std::vector<std::optional<nlohmann::json>> sums(plan.cells.size());
  for (size_t j = 0; j < mine.size(); ++j) sums[mine[j]] = res.summaries[j];
  for (size_t k = 0; k < plan.cells.size(); ++k)
    if (!sums[k] && CellFinished(out, plan.cells[k].id)) {
      try {
        sums[k] = ReadJsonFile(out + "/" + plan.cells[k].id + "/summary.json");
      } catch (const std::exception&) {
      }
    }
  const size_t rows = WriteSweepTables(out, plan, sums, shard_text);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (res.signal) {
    std::cerr << fmt::format("sweep {}: interrupted after {}; {} of {} cells in {}/sweep.csv; rerun with --resume\n",
                             spec.name, FormatDuration(total), rows, plan.cells.size(), out);
    WriteReport(out);
    return 128 + res.signal;
  }
  if (opt.plots) RunPlotScript("sweep", out);
  WriteReport(out);
  std::cerr << fmt::format("sweep {}: {} cells in {} ({} resumed); see {}/sweep.md\n", spec.name, mine.size(),
                           FormatDuration(total), res.resumed, out);
  return 0;
}

}  // namespace sb::bench
