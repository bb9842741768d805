// Sweep results: the plan file, sweep.csv / sweep.md / sweep.json, and `softbench merge`.
// sweep.csv depends only on the plan and the cell summaries, so a merge of shard folders
// writes the same bytes as one unsharded run (timing columns aside, kept last).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "softbench/bench/episode.h"
#include "softbench/bench/process_pool.h"
#include "softbench/bench/provenance.h"
#include "softbench/bench/results_io.h"
#include "softbench/bench/sweep.h"

namespace sb::bench {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

double Get(const json& j, const char* a, const char* b = nullptr) {
  if (!j.contains(a)) return NAN;
  const json& x = j[a];
  if (!b) return x.is_number() ? x.get<double>() : NAN;
  if (!x.is_object() || !x.contains(b) || !x[b].is_number()) return NAN;
  return x[b].get<double>();
}
std::string Mm(double v) { return std::isfinite(v) ? fmt::format("{:.1f}", v * 1e3) : "–"; }
std::string Fixed(double v, int d) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, d) : "–"; }
std::string Str(const json& j, const char* k) {
  return j.contains(k) && j[k].is_string() ? j[k].get<std::string>() : std::string();
}
double Median(std::vector<double> v) { return FiniteMedian(std::move(v)); }
json OptJson(const std::optional<std::string>& v) { return v ? json(*v) : json(nullptr); }
std::string ShortKey(const std::string& k) { return k.substr(k.find_last_of('.') + 1); }

json GateJson(const GateSpec& g) {
  return {{"status", g.status}, {"max_final_shape_rmse", g.max_final_shape_rmse},
          {"min_reduction", g.min_reduction}, {"expect_failure", g.expect_failure}};
}

}  // namespace

json SweepPlan::ToJson() const {
  json cs = json::array();
  for (const auto& c : cells) {
    json vals = json::array();
    for (const auto& v : c.values) vals.push_back(OptJson(v));
    cs.push_back({{"index", c.index}, {"id", c.id}, {"scenario", c.scenario}, {"scenario_path", c.scenario_path},
                  {"seed", c.seed}, {"values", vals}, {"overrides", c.overrides}});
  }
  return {{"sweep", name}, {"description", description}, {"parameters", keys}, {"gates", GateJson(gates)},
          {"cells", cs}};
}

SweepPlan SweepPlan::FromJson(const json& j, const std::string& where) {
  try {
    SweepPlan p;
    p.name = j.at("sweep").get<std::string>();
    p.description = j.value("description", std::string());
    p.keys = j.at("parameters").get<std::vector<std::string>>();
    const json& g = j.at("gates");
    p.gates.status = g.at("status").get<std::vector<std::string>>();
    p.gates.max_final_shape_rmse = g.at("max_final_shape_rmse").get<double>();
    p.gates.min_reduction = g.at("min_reduction").get<double>();
    p.gates.expect_failure = g.at("expect_failure").get<bool>();
    for (const auto& c : j.at("cells")) {
      SweepCell cell;
      cell.index = c.at("index").get<size_t>();
      cell.id = c.at("id").get<std::string>();
      cell.scenario = c.at("scenario").get<std::string>();
      cell.scenario_path = c.at("scenario_path").get<std::string>();
      cell.seed = c.at("seed").get<unsigned>();
      for (const auto& v : c.at("values"))
        cell.values.push_back(v.is_null() ? std::nullopt : std::optional<std::string>(v.get<std::string>()));
      cell.overrides = c.at("overrides").get<std::vector<std::string>>();
      if (cell.index != p.cells.size() || cell.values.size() != p.keys.size())
        throw std::invalid_argument("cell " + cell.id + " out of order or with the wrong number of values");
      p.cells.push_back(std::move(cell));
    }
    return p;
  } catch (const json::exception& e) {
    throw std::invalid_argument(where + ": not a sweep plan: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": not a sweep plan: " + e.what());
  }
}

// Same cells (ids, scenario names, seeds, values, overrides); paths may differ between hosts.
bool SamePlanCells(const SweepPlan& a, const SweepPlan& b) {
  if (a.name != b.name || a.keys != b.keys || a.gates != b.gates || a.cells.size() != b.cells.size()) return false;
  for (size_t k = 0; k < a.cells.size(); ++k) {
    const SweepCell &x = a.cells[k], &y = b.cells[k];
    if (x.id != y.id || x.scenario != y.scenario || x.seed != y.seed || x.values != y.values || x.overrides != y.overrides)
      return false;
  }
  return true;
}

size_t WriteSweepTables(const std::string& out, const SweepPlan& plan,
                        const std::vector<std::optional<json>>& sums, const std::string& shard) {
  std::vector<std::string> header = {"cell", "scenario"};
  header.insert(header.end(), plan.keys.begin(), plan.keys.end());
  for (const char* h : {"seed", "status", "success", "estimate_rmse_initial_m", "estimate_rmse_final_m",
                        "shape_rmse_initial_m", "shape_rmse_final_m", "shape_rmse_reduction", "tracking_rmse_mean_m",
                        "tracking_rmse_max_m", "time_to_threshold_s", "steps", "jacobian", "gate_message", "message",
                        // timing columns last: the only ones that differ between identical runs
                        "fps_tracking", "fps_servoing", "fps_total", "wall_seconds"})
    header.push_back(h);
  CsvTable csv(header);
  std::ostringstream md;
  md << "# Sweep `" << plan.name << "`\n\n";
  if (!plan.description.empty()) md << plan.description << "\n\n";
  size_t done = 0;
  for (const auto& s : sums) done += s ? 1 : 0;
  md << fmt::format("{} of {} cells{}. Success = status in [", done, plan.cells.size(),
                    shard.empty() ? "" : " (shard " + shard + ")");
  for (size_t i = 0; i < plan.gates.status.size(); ++i) md << (i ? ", " : "") << plan.gates.status[i];
  md << fmt::format("] and final true RMSE ≤ {} mm or reduced by ≥ {:.0f} %.\n\n", Mm(plan.gates.max_final_shape_rmse),
                    plan.gates.min_reduction * 100);
  md << "| cell | scenario |";
  for (const auto& k : plan.keys) md << " " << ShortKey(k) << " |";
  md << " seed | status | success | true RMSE [mm] init → final | estimate [mm] init → final | time to threshold [s] "
        "| FPS track / servo / total |\n|---|---|";
  for (size_t i = 0; i < plan.keys.size(); ++i) md << "---|";
  md << "---|---|---|---|---|---|---|\n";

  json rows = json::array();
  for (size_t k = 0; k < plan.cells.size(); ++k) {
    if (!sums[k]) continue;
    const SweepCell& c = plan.cells[k];
    const json& s = *sums[k];
    const std::string why = CheckGate(plan.gates, s);
    const bool ok = why.empty();
    const std::string status = s.value("status", std::string("error"));
    const double ini = Get(s, "shape_rmse_m", "initial"), fin = Get(s, "shape_rmse_m", "final");
    const double red = (std::isfinite(ini) && std::isfinite(fin) && ini > 0) ? 1.0 - fin / ini : NAN;
    csv.NewRow();
    csv.Add(c.id);
    csv.Add(c.scenario);
    for (const auto& v : c.values) csv.Add(v ? *v : std::string());
    csv.Add(static_cast<long long>(c.seed));
    csv.Add(status);
    csv.Add(ok ? 1 : 0);
    csv.Add(Get(s, "estimate_rmse_m", "initial"));
    csv.Add(Get(s, "estimate_rmse_m", "final"));
    csv.Add(ini);
    csv.Add(fin);
    csv.Add(red);
    csv.Add(Get(s, "tracking_rmse_m", "mean"));
    csv.Add(Get(s, "tracking_rmse_m", "max"));
    csv.Add(Get(s, "time_to_threshold_s"));
    csv.Add(static_cast<long long>(s.value("steps", 0)));
    csv.Add(Str(s, "jacobian"));
    csv.Add(why);
    csv.Add(Str(s, "message"));
    csv.Add(Get(s, "fps", "tracking"));
    csv.Add(Get(s, "fps", "servoing"));
    csv.Add(Get(s, "fps", "total"));
    csv.Add(Get(s, "wall_seconds"));

    md << "| " << c.id << " | " << c.scenario << " |";
    for (const auto& v : c.values) md << " " << (v ? *v : "–") << " |";
    md << fmt::format(" {} | {} | {} | {} → {} | {} → {} | {} | {} / {} / {} |\n", c.seed, status, ok ? "yes" : "no",
                      Mm(ini), Mm(fin), Mm(Get(s, "estimate_rmse_m", "initial")), Mm(Get(s, "estimate_rmse_m", "final")),
                      Fixed(Get(s, "time_to_threshold_s"), 2), Fixed(Get(s, "fps", "tracking"), 0),
                      Fixed(Get(s, "fps", "servoing"), 0), Fixed(Get(s, "fps", "total"), 0));
    json params = json::object();
    for (size_t i = 0; i < plan.keys.size(); ++i) params[plan.keys[i]] = OptJson(c.values[i]);
    rows.push_back({{"cell", c.id}, {"index", c.index}, {"scenario", c.scenario}, {"seed", c.seed},
                    {"parameters", params}, {"status", status}, {"success", ok}, {"gate_message", why},
                    {"shape_rmse_reduction", Num(red)}, {"summary", s}});
  }

  // Success by each swept value (per scenario): the headline of a sensitivity study.
  json by_param = json::object();
  md << "\n## Success by parameter value\n";
  for (size_t p = 0; p < plan.keys.size(); ++p) {
    md << fmt::format("\n### `{}`\n\n| scenario | value | success | median final true RMSE [mm] | median time to "
                      "threshold [s] |\n|---|---|---|---|---|\n", plan.keys[p]);
    // Groups in first-appearance (plan) order, so the table reads in sweep order.
    std::vector<std::pair<std::string, std::string>> order;
    std::map<std::pair<std::string, std::string>, std::vector<size_t>> groups;
    for (size_t k = 0; k < plan.cells.size(); ++k) {
      if (!sums[k]) continue;
      const auto key = std::make_pair(plan.cells[k].scenario, plan.cells[k].values[p].value_or("~"));
      if (!groups.count(key)) order.push_back(key);
      groups[key].push_back(k);
    }
    json list = json::array();
    for (const auto& key : order) {
      int n_ok = 0;
      std::vector<double> fin, ttt;
      for (size_t k : groups[key]) {
        n_ok += CheckGate(plan.gates, *sums[k]).empty() ? 1 : 0;
        fin.push_back(Get(*sums[k], "shape_rmse_m", "final"));
        ttt.push_back(Get(*sums[k], "time_to_threshold_s"));
      }
      const int n = static_cast<int>(groups[key].size());
      md << fmt::format("| {} | {} | {}/{} | {} | {} |\n", key.first, key.second, n_ok, n, Mm(Median(fin)),
                        Fixed(Median(ttt), 2));
      list.push_back({{"scenario", key.first}, {"value", key.second == "~" ? json(nullptr) : json(key.second)},
                      {"cells", n}, {"success", n_ok}, {"median_final_shape_rmse_m", Num(Median(fin))},
                      {"median_time_to_threshold_s", Num(Median(ttt))}});
    }
    by_param[plan.keys[p]] = list;
  }

  std::error_code ec;
  fs::create_directories(out, ec);
  csv.Write(out + "/sweep.csv");
  WriteFileAtomic(out + "/sweep.md", md.str());
  const json j = {{"sweep", plan.name},
                  {"description", plan.description},
                  {"parameters", plan.keys},
                  {"shard", shard.empty() ? json(nullptr) : json(shard)},
                  {"cells_total", plan.cells.size()},
                  {"cells_done", done},
                  {"gates", GateJson(plan.gates)},
                  {"meta", ToJson(CollectProvenance())},
                  {"rows", rows},
                  {"success_by_parameter", by_param}};
  WriteFileAtomic(out + "/sweep.json", DumpJson(j));
  return done;
}

namespace {
// Copies src into dst atomically (dst.tmp-<pid>, then rename).
void CopyCell(const fs::path& src, const fs::path& dst) {
  const fs::path tmp = dst.string() + fmt::format(".tmp-{}", ::getpid());
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::copy(src, tmp, fs::copy_options::recursive, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot copy to {}: {}", src.string(), tmp.string(), ec.message()));
  fs::remove_all(dst, ec);
  fs::rename(tmp, dst, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot rename into place: {}", dst.string(), ec.message()));
}
}  // namespace

int MergeSweeps(const std::string& out, const std::vector<std::string>& dirs, bool plots) {
  if (dirs.empty()) throw std::invalid_argument("merge: give at least one sweep folder to merge");
  std::optional<SweepPlan> plan;
  for (const auto& d : dirs) {
    const std::string f = d + "/sweep.plan.json";
    if (!fs::exists(f)) throw std::invalid_argument(f + ": missing: not a sweep folder");
    SweepPlan p = SweepPlan::FromJson(ReadJsonFile(f), f);
    if (!plan) plan = std::move(p);
    else if (!SamePlanCells(*plan, p))
      throw std::invalid_argument(fmt::format("{}: a different sweep plan than {} (name, parameters, cells or "
                                              "overrides differ)", f, dirs.front()));
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (fs::exists(out + "/sweep.plan.json")) {
    const SweepPlan o = SweepPlan::FromJson(ReadJsonFile(out + "/sweep.plan.json"), out + "/sweep.plan.json");
    if (!SamePlanCells(o, *plan)) throw std::invalid_argument(out + ": holds a different sweep plan");
  }
  WriteFileAtomic(out + "/sweep.plan.json", DumpJson(plan->ToJson()));
  std::vector<std::optional<json>> sums(plan->cells.size());
  size_t copied = 0;
  for (size_t k = 0; k < plan->cells.size(); ++k) {
    const std::string& id = plan->cells[k].id;
    if (!CellFinished(out, id)) {
      for (const auto& d : dirs) {
        if (!CellFinished(d, id)) continue;
        if (!fs::equivalent(d, out, ec)) {
          CopyCell(fs::path(d) / id, fs::path(out) / id);
          ++copied;
        }
        break;
      }
    }
    if (CellFinished(out, id)) sums[k] = ReadJsonFile(out + "/" + id + "/summary.json");
  }
  const size_t rows = WriteSweepTables(out, *plan, sums);
  if (plots) RunPlotScript("sweep", out);
  WriteReport(out);
  const size_t missing = plan->cells.size() - rows;
  std::cerr << fmt::format("merge {}: {} of {} cells ({} copied) -> {}/sweep.csv{}\n", plan->name, rows,
                           plan->cells.size(), copied, out,
                           missing ? fmt::format("; {} cells missing (run their shards, or --resume)", missing) : "");
  return missing ? 1 : 0;
}

}  // namespace sb::bench
