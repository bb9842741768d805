// `softbench perf` (speed and scaling): the per-frame cost of every shipped task
// (shortened episodes, in-process) and scaling curves of the controller stages on synthetic
// inputs, and the simulator per object kind (sim_cost.h). Writes perf.json, perf.md and plots
// (scripts/plot_perf.py). See perf.h.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "softbench/bench/catalogue.h"
#include "softbench/bench/episode.h"
#include "softbench/bench/perf.h"
#include "softbench/controller/jacobian_variants.h"
#include "softbench/bench/provenance.h"
#include "softbench/bench/results_io.h"
#include "softbench/bench/scenario.h"
#include "softbench/common/object_kinds.h"
#include "softbench/sim/sim_cost.h"

namespace sb::bench {
namespace {

using nlohmann::json;

// The per-stage columns of steps.csv, in perf.json's names.
const std::vector<std::pair<std::string, std::string>> kTaskColumns = {
    {"filter", "ms_filter"}, {"visibility", "ms_visibility"}, {"icp", "ms_icp"},
    {"correspondences", "ms_correspondences"}, {"arap", "ms_arap"}, {"tracking", "ms_tracking"},
    {"jacobian", "ms_jacobian"}, {"control", "ms_control"}, {"sim", "ms_sim"}, {"render", "ms_render"}};

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cells.back() += '"', ++i;
      else if (c == '"') quoted = false;
      else cells.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.emplace_back();
    } else if (c != '\r') {
      cells.back() += c;
    }
  }
  return cells;
}

// Servo-phase columns of steps.csv: name -> values (empty cells skipped).
std::map<std::string, std::vector<double>> ReadServoRows(const std::string& path, int* rows) {
  std::map<std::string, std::vector<double>> cols;
  *rows = 0;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return cols;
  const std::vector<std::string> header = SplitCsvLine(line);
  const auto phase = std::find(header.begin(), header.end(), "phase") - header.begin();
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = SplitCsvLine(line);
    if (cells.size() != header.size() || cells[phase] != "servo") continue;
    ++*rows;
    for (size_t k = 0; k < header.size(); ++k)
      if (header[k].rfind("ms_", 0) == 0 && !cells[k].empty()) cols[header[k]].push_back(std::stod(cells[k]));
  }
  return cols;
}

json RunTask(const CatalogueEntry& e, const PerfOptions& o, const std::string& dir) {
  // The ci suite's shortening (sim.dt, stop.duration) plus a fixed servo phase that does not
  // stop early (tiny threshold): every task contributes the same number of servo frames.
  const int frames = o.quick ? 5 : 30;
  const std::vector<std::string> set = {"stop.duration=12", "sim.dt=0.016666666666666666",
                                        fmt::format("stop.max_steps={}", frames), "stop.threshold=0.0001"};
  std::vector<Override> ov;
  for (const auto& s : set) ov.push_back(ParseOverride(s));
  if (o.quick) ov.push_back(ParseOverride("object.surface_samples=300"));
  json t = {{"scenario", e.name}, {"overrides", set}};
  std::cerr << fmt::format("perf: task {} ...\n", e.name);
  json summary;
  try {
    EpisodeOptions eo;
    eo.plots = false;
    summary = RunEpisode(LoadScenario(e.path, ov), dir, eo);
  } catch (const std::exception& ex) {
    summary = {{"status", "error"}, {"message", ex.what()}};
  }
  t["status"] = summary.value("status", "error");
  t["object_points"] = summary.value("object_points", 0);
  t["lattice_nodes"] = summary.value("lattice_nodes", 0);
  t["jacobian"] = summary.contains("jacobian") ? summary["jacobian"] : json(nullptr);
  int rows = 0;
  const auto cols = ReadServoRows(dir + "/steps.csv", &rows);
  t["servo_frames"] = rows;
  json ms = json::object();
  auto med = [&](const std::string& c) {
    const auto it = cols.find(c);
    return it == cols.end() ? NAN : Median(it->second);
  };
  for (const auto& [key, col] : kTaskColumns) ms[key] = Num(med(col));
  // Servo = Jacobian + control per frame, then the median (frames pair up row by row).
  std::vector<double> servo;
  if (cols.count("ms_jacobian") && cols.count("ms_control") && cols.at("ms_jacobian").size() == cols.at("ms_control").size())
    for (size_t k = 0; k < cols.at("ms_jacobian").size(); ++k) servo.push_back(cols.at("ms_jacobian")[k] + cols.at("ms_control")[k]);
  const double servo_ms = Median(servo), track_ms = med("ms_tracking");
  ms["servo"] = Num(servo_ms);
  t["ms"] = ms;
  t["fps_track_servo"] = Num(1000.0 / (track_ms + servo_ms));
  return t;
}

StageOptions ScalingOptions(int reps) {
  StageOptions so;
  so.reps = reps;
  // The numeric Jacobian costs seconds per call at 8×8×3: one run per point (no warm-up).
  so.reps_numeric = 1;
  return so;
}

std::map<std::string, Timing> ByStage(const std::vector<StageTiming>& rows) {
  std::map<std::string, Timing> m;
  for (const auto& r : rows) m[r.stage] = r.t;
  return m;
}

json StageJson(const std::vector<StageTiming>& rows) {
  json a = json::array();
  for (const auto& r : rows)
    a.push_back({{"stage", r.stage}, {"cpu_ms", Num(r.t.cpu_ms)}, {"wall_ms", Num(r.t.wall_ms)}, {"reps", r.t.reps}, {"note", r.note}});
  return a;
}

double Ms(const std::map<std::string, Timing>& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() ? NAN : it->second.cpu_ms;
}

std::string F(const json& v, const char* f = "{:.3f}") {
  return v.is_number() ? fmt::format(fmt::runtime(f), v.get<double>()) : std::string("–");
}

std::string Markdown(const json& r) {
  std::ostringstream md;
  md << "# softbench perf\n\n" << fmt::format("git {} ({}), {}, {} threads, {}\n\n", r["meta"]["git_sha"].get<std::string>(),
                                                r["meta"]["git_dirty"].get<bool>() ? "dirty" : "clean",
                                                r["meta"]["cpu_model"].get<std::string>(), r["meta"]["cpu_count"].get<int>(),
                                                r["meta"]["start_time_utc"].get<std::string>());
  md << "## Per-frame cost of the shipped tasks (servo-phase medians, wall ms, one core)\n\n"
        "| task | status | frames | pts | nodes | filter | icp | corr | arap | tracking | jacobian | control | sim | render | FPS track+servo |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& t : r["tasks"]) {
    const auto& m = t["ms"];
    md << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", t["scenario"].get<std::string>(),
                      t["status"].get<std::string>(), t["servo_frames"].get<int>(), t["object_points"].get<int>(),
                      t["lattice_nodes"].get<int>(), F(m["filter"]), F(m["icp"]), F(m["correspondences"]), F(m["arap"]),
                      F(m["tracking"]), F(m["jacobian"]), F(m["control"]), F(m["sim"], "{:.1f}"), F(m["render"], "{:.1f}"),
                      F(t["fps_track_servo"], "{:.0f}"));
  }
  md << "\n## Stages on the synthetic sheet (8×8×3, ~1000 points, 2 grippers, 424×240 depth; thread-CPU medians)\n\n"
        "| stage | cpu ms | wall ms | reps | note |\n|---|---|---|---|---|\n";
  for (const auto& s : r["stages"])
    md << fmt::format("| {} | {} | {} | {} | {} |\n", s["stage"].get<std::string>(), F(s["cpu_ms"], "{:.4f}"),
                      F(s["wall_ms"], "{:.4f}"), s["reps"].get<int>(), s["note"].get<std::string>());
  md << "\n## Jacobian cost (thread-CPU ms, medians)\n\n| variant | lattice | nodes | grippers | ms |\n|---|---|---|---|---|\n";
  for (const auto& j : r["jacobian_cost"])
    md << fmt::format("| {} | {}×{}×{} | {} | {} | {} |\n", j["variant"].get<std::string>(), j["lattice"][0].get<int>(),
                      j["lattice"][1].get<int>(), j["lattice"][2].get<int>(), j["lattice_nodes"].get<int>(),
                      j["grippers"].get<int>(), F(j["ms"], "{:.4f}"));
  const auto& sc = r["scaling"];
  md << "\n## Scaling: object points (8×8×3, 2 grippers; thread-CPU ms)\n\n| points | tracking | servo step | exact J_sp |\n|---|---|---|---|\n";
  for (const auto& p : sc["object_points"])
    md << fmt::format("| {} | {} | {} | {} |\n", p["object_points"].get<int>(), F(p["tracking_ms"], "{:.4f}"),
                      F(p["servo_step_ms"], "{:.4f}"), F(p["exact_sp_ms"], "{:.4f}"));
  md << "\n## Scaling: lattice nodes (~1000 points, 2 grippers; thread-CPU ms)\n\n| lattice | nodes | tracking | exact | exact J_sp |\n|---|---|---|---|---|\n";
  for (const auto& p : sc["lattice"])
    md << fmt::format("| {}×{}×{} | {} | {} | {} | {} |\n", p["lattice"][0].get<int>(), p["lattice"][1].get<int>(),
                      p["lattice"][2].get<int>(), p["lattice_nodes"].get<int>(), F(p["tracking_ms"], "{:.4f}"),
                      F(p["exact_ms"], "{:.4f}"), F(p["exact_sp_ms"], "{:.4f}"));
  md << "\n## Scaling: grippers (~1000 points; thread-CPU ms; numeric: one run)\n\n| lattice | grippers | exact | numeric | numeric/exact | exact J_sp | numeric J_sp | ratio |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& p : sc["grippers"])
    md << fmt::format("| {}×{}×{} | {} | {} | {} | {} | {} | {} | {} |\n", p["lattice"][0].get<int>(), p["lattice"][1].get<int>(),
                      p["lattice"][2].get<int>(), p["grippers"].get<int>(), F(p["exact_ms"], "{:.4f}"),
                      F(p["numeric_ms"], "{:.2f}"), F(p["numeric_over_exact"], "{:.0f}"), F(p["exact_sp_ms"], "{:.4f}"),
                      F(p["numeric_sp_ms"], "{:.2f}"), F(p["numeric_sp_over_exact_sp"], "{:.0f}"));
  md << "\n## Simulator per object (both ends held; dynamic phase; shipped vs reference = " << r["sim"]["reference"].get<std::string>()
     << ")\n\n| object | Hz | nodes | ms per sim s | reference | speed-up | CG it/step | reference | capped (ref) | "
        "factorisations/step | equilibrium diff [mm] | status |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : r["sim"]["rows"]) {
    const auto& a = row["shipped"];
    const auto& b = row["reference"];
    md << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} / {} |\n", row["object"].get<std::string>(),
                      F(row["rate_hz"], "{:.0f}"), row["nodes"].get<int>(), F(a["ms_per_sim_second"], "{:.0f}"),
                      F(b["ms_per_sim_second"], "{:.0f}"), F(row["speedup"], "{:.1f}"), F(a["cg_iterations_per_step"], "{:.2f}"),
                      F(b["cg_iterations_per_step"], "{:.1f}"), F(b["cg_capped_fraction"], "{:.2f}"),
                      F(a["factorizations_per_step"], "{:.2f}"), F(row["equilibrium_difference_mm"], "{:.4f}"),
                      a["status"].get<std::string>(), b["status"].get<std::string>());
  }
  md << "\n## Targets (reported, not asserted)\n\n| target | measured | goal | met |\n|---|---|---|---|\n";
  for (const auto& [k, v] : r["targets"].items())
    md << fmt::format("| {} | {} | {} | {} |\n", v["what"].get<std::string>(), F(v["value"], "{:.2f}"),
                      v["goal"].get<std::string>(), v["met"].is_boolean() ? (v["met"].get<bool>() ? "yes" : "no") : "–");
  md << "\n" << r["timing"].get<std::string>() << "\n";
  return md.str();
}

json Target(const std::string& what, double value, const std::string& goal, bool met) {
  return {{"what", what}, {"value", Num(value)}, {"goal", goal}, {"met", std::isfinite(value) ? json(met) : json(nullptr)}};
}

// The simulator per object kind: shipped solver settings against the unpreconditioned CG
// they replaced, in this process, at the engine's default dt and at the ci suite's.
json RunSimSection(const PerfOptions& o) {
  using sim::ObjectKind;
  std::vector<ObjectKind> kinds;  // every registered kind (softbench/common/object_kinds.h)
  if (o.quick) kinds = {ObjectKind::kRope, ObjectKind::kFoamBlock};
  else
    for (const auto& name : ObjectKindNames()) kinds.push_back(sim::ParseObjectKind(name));
  const std::vector<double> dts = o.quick ? std::vector<double>{1.0 / 60.0} : std::vector<double>{sim::WorldOptions{}.dt, 1.0 / 60.0};
  auto figures = [](const sim::SimCostFigures& f) {
    return json{{"ms_per_sim_second", Num(f.ms_per_sim_second)}, {"cg_iterations_per_step", Num(f.cg_iterations_per_step)},
                {"cg_capped_fraction", Num(f.cg_capped_fraction)}, {"factorizations_per_step", Num(f.factorizations_per_step)},
                {"settle_steps", f.settle_steps}, {"status", sim::ToString(f.status)}};
  };
  json rows = json::array();
  for (double dt : dts)
    for (ObjectKind k : kinds) {
      std::cerr << fmt::format("perf: sim, {} at {:.0f} Hz ...\n", sim::ToString(k), 1.0 / dt);
      sim::SimCostOptions so;
      so.dt = dt;
      if (o.quick) so.command_time = so.hold_time = 0.5, so.repeats = 1;
      const sim::SimCostRow row = sim::MeasureSimCost(k, so);
      rows.push_back({{"object", sim::ToString(k)}, {"rate_hz", Num(1.0 / dt)}, {"nodes", row.nodes}, {"tets", row.tets},
                      {"shipped", figures(row.shipped)}, {"reference", figures(row.reference)},
                      {"speedup", Num(row.speedup())}, {"equilibrium_difference_mm", Num(1e3 * row.equilibrium_difference)}});
    }
  return {{"reference", "cg_preconditioner = none (Bullet's identity-preconditioned CG)"},
          {"protocol", "default object, both ends held; tight settle from rest (equilibria compared); then the sag "
                       "study's command for 1 s and 1 s still, timed on clones of the settled worlds, the two settings "
                       "alternating, medians of 3 (quick: 0.5 s + 0.5 s, one run)"},
          {"rows", rows}};
}

}  // namespace

int RunPerf(const PerfOptions& o) {
  if (o.repeat < 0) throw std::invalid_argument(fmt::format("perf --repeat = {}: must be >= 0", o.repeat));
  if (o.out_dir.empty()) throw std::invalid_argument("perf --out = '': must name a folder");
  const int reps = o.repeat > 0 ? o.repeat : (o.quick ? 3 : 11);
  std::filesystem::create_directories(o.out_dir);
  json r;
  r["meta"] = ToJson(CollectProvenance());
  r["quick"] = o.quick;
  r["repeat"] = reps;
  r["timing"] =
      "tasks: wall-clock medians over the servo-phase frames of each shortened episode (the episode runner's steps.csv "
      "columns; sim and render included for reference, excluded from FPS). fps_track_servo = 1000 / (median tracking ms + "
      "median (jacobian + control) ms). stages, jacobian_cost, scaling: thread-CPU medians (CLOCK_THREAD_CPUTIME_ID) of the "
      "controller components on a synthetic bent A4 sheet (424x240 D435 depth, sigma 2.7 mm at 0.6 m), wall medians beside; "
      "single thread. sim: wall ms per simulated second of the engine alone (see sim.protocol).";

  // (i) the shipped tasks.
  std::vector<CatalogueEntry> tasks;
  const std::vector<std::string> names = !o.scenarios.empty() ? o.scenarios : std::vector<std::string>{};
  if (names.empty() && o.quick) tasks.push_back({"T2.1", ResolveScenarioPath("T2.1"), ""});
  else if (names.empty()) tasks = ListScenarios();
  for (const auto& n : names) {
    const std::string p = ResolveScenarioPath(n);
    tasks.push_back({std::filesystem::path(p).stem().string(), p, ""});
  }
  int failed = 0;
  r["tasks"] = json::array();
  if (!EpisodesAvailable()) std::cerr << "warning: episodes not built in; the task table is empty\n";
  for (const auto& e : EpisodesAvailable() ? tasks : std::vector<CatalogueEntry>{}) {
    r["tasks"].push_back(RunTask(e, o, o.out_dir + "/tasks/" + e.name));
    if (r["tasks"].back()["servo_frames"].get<int>() == 0) ++failed;
  }

  // (ii) stages on the reference sheet, then the scaling curves.
  const StageOptions all = ScalingOptions(reps);
  std::cerr << "perf: stages on the reference sheet ...\n";
  StageOptions ref_opt = all;
  if (o.quick)
    std::erase_if(ref_opt.jacobians,
                  [](const std::string& j) { return servo::JacobianHas(StageJacobianVariant(j), servo::kNumericSolve); });
  const auto ref_rows = RunStages(StageSceneSpec{}, ref_opt);
  r["stages"] = StageJson(ref_rows);
  const auto ref = ByStage(ref_rows);
  json jc = json::array();
  auto add_cost = [&](const StageSceneSpec& s, int nodes, const std::vector<StageTiming>& rows) {
    for (const auto& row : rows)
      if (row.stage.rfind("jacobian_", 0) == 0)
        jc.push_back({{"variant", row.stage.substr(9)}, {"lattice", s.lattice}, {"lattice_nodes", nodes}, {"grippers", s.grippers},
                      {"ms", Num(row.t.cpu_ms)}, {"wall_ms", Num(row.t.wall_ms)}, {"reps", row.t.reps}, {"status", row.note.empty() ? "ok" : row.note}});
  };
  auto nodes_of = [](const std::array<int, 3>& l) { return l[0] * l[1] * l[2]; };

  json pts = json::array();
  StageOptions po = all;
  po.jacobians = {"exact_sp"};
  for (int n : o.quick ? std::vector<int>{300, 1000} : std::vector<int>{1000, 2000, 5000, 10000, 20000}) {
    std::cerr << fmt::format("perf: scaling, {} object points ...\n", n);
    StageSceneSpec s;
    s.object_points = n;
    const auto m = ByStage(RunStages(s, po));
    pts.push_back({{"object_points", n}, {"tracking_ms", Num(Ms(m, "tracking"))}, {"servo_step_ms", Num(Ms(m, "servo_step"))},
                   {"exact_sp_ms", Num(Ms(m, "jacobian_exact_sp"))}, {"filter_ms", Num(Ms(m, "filter"))},
                   {"correspondences_ms", Num(Ms(m, "correspondences"))}, {"arap_ms", Num(Ms(m, "arap"))},
                   {"control_ms", Num(Ms(m, "control"))}});
  }
  json lat = json::array();
  const std::vector<std::array<int, 3>> lattices =
      o.quick ? std::vector<std::array<int, 3>>{{5, 4, 2}, {8, 8, 3}}
              : std::vector<std::array<int, 3>>{{8, 4, 4}, {15, 3, 3}, {8, 8, 3}, {12, 12, 4}, {16, 16, 6}};
  for (const auto& l : lattices) {
    std::cerr << fmt::format("perf: scaling, lattice {}x{}x{} ...\n", l[0], l[1], l[2]);
    StageSceneSpec s;
    s.lattice = l;
    StageOptions lo = all;
    lo.servo = false;
    // Every variant without a numeric solve; the dense-Schur ones (seconds at 16×16×6) only up to 600 nodes.
    lo.jacobians.clear();
    for (const auto& j : StageJacobianNames()) {
      const std::string v = StageJacobianVariant(j);
      if (!servo::JacobianHas(v, servo::kNumericSolve) && (nodes_of(l) <= 600 || !servo::JacobianHas(v, servo::kDenseCost)))
        lo.jacobians.push_back(j);
    }
    const auto rows = RunStages(s, lo);
    add_cost(s, nodes_of(l), rows);
    const auto m = ByStage(rows);
    lat.push_back({{"lattice", l}, {"lattice_nodes", nodes_of(l)}, {"tracking_ms", Num(Ms(m, "tracking"))},
                   {"arap_ms", Num(Ms(m, "arap"))}, {"exact_ms", Num(Ms(m, "jacobian_exact"))},
                   {"exact_sp_ms", Num(Ms(m, "jacobian_exact_sp"))}});
  }
  json grp = json::array();
  for (int g : o.quick ? std::vector<int>{1, 2} : std::vector<int>{1, 2, 3, 4}) {
    std::cerr << fmt::format("perf: scaling, {} grippers ...\n", g);
    StageSceneSpec s;
    s.grippers = g;
    if (o.quick) s.lattice = {5, 4, 2};  // numeric at 8×8×3 takes seconds
    StageOptions go = all;
    go.tracking = false;
    go.servo = false;
    const auto rows = RunStages(s, go);
    add_cost(s, nodes_of(s.lattice), rows);
    const auto m = ByStage(rows);
    grp.push_back({{"grippers", g}, {"lattice", s.lattice}, {"exact_ms", Num(Ms(m, "jacobian_exact"))}, {"numeric_ms", Num(Ms(m, "jacobian_numeric"))},
                   {"exact_sp_ms", Num(Ms(m, "jacobian_exact_sp"))}, {"numeric_sp_ms", Num(Ms(m, "jacobian_numeric_sp"))},
                   {"numeric_over_exact", Num(Ms(m, "jacobian_numeric") / Ms(m, "jacobian_exact"))},
                   {"numeric_sp_over_exact_sp", Num(Ms(m, "jacobian_numeric_sp") / Ms(m, "jacobian_exact_sp"))}});
  }
  r["jacobian_cost"] = jc;
  r["scaling"] = {{"object_points", pts}, {"lattice", lat}, {"grippers", grp}};

  // (iii) the simulator per object kind.
  r["sim"] = RunSimSection(o);

  // Targets, reported only.
  json targets;
  double t21 = NAN;
  for (const auto& t : r["tasks"])
    if (t["scenario"] == "T2.1" && t["fps_track_servo"].is_number()) t21 = t["fps_track_servo"].get<double>();
  targets["fps_sheet_task"] = Target("T2.1 episode: track + servo FPS (wall, in-episode)", t21, ">= 1000", t21 >= 1000);
  const double syn = 1000.0 / (Ms(ref, "tracking") + Ms(ref, "servo_step"));
  targets["fps_sheet_synthetic"] = Target("synthetic sheet 8x8x3, ~1000 pts, 424x240: track + servo FPS (CPU)", syn, ">= 1000", syn >= 1000);
  double ratio = NAN, ratio_sp = NAN;
  for (const auto& g : grp)
    if (g["grippers"] == 2) {
      ratio = g["numeric_over_exact"].is_number() ? g["numeric_over_exact"].get<double>() : NAN;
      ratio_sp = g["numeric_sp_over_exact_sp"].is_number() ? g["numeric_sp_over_exact_sp"].get<double>() : NAN;
    }
  targets["numeric_over_exact"] = Target("numeric / exact cost, 2 grippers (J_sg)", ratio, ">= 50", ratio >= 50);
  targets["numeric_sp_over_exact_sp"] = Target("numeric / exact cost, 2 grippers (J_sp only)", ratio_sp, ">= 50", ratio_sp >= 50);
  auto num = [](const json& v) { return v.is_number() ? v.get<double>() : NAN; };
  const double flat = pts.empty() ? NAN : num(pts.back()["servo_step_ms"]) / num(pts.front()["servo_step_ms"]);
  const double lin = pts.empty() ? NAN : num(pts.back()["tracking_ms"]) / num(pts.front()["tracking_ms"]);
  const std::string span = pts.empty() ? "" : fmt::format(" ({} -> {} pts)", pts.front()["object_points"].get<int>(), pts.back()["object_points"].get<int>());
  targets["servo_flat"] = Target("servo step cost ratio" + span, flat, "~1 (flat)", flat < 1.5);
  targets["tracking_growth"] = Target("tracking cost ratio" + span, lin, "grows (~linear)", lin > 1.0);
  r["targets"] = targets;

  WriteFileAtomic(o.out_dir + "/perf.json", DumpJson(r));
  WriteFileAtomic(o.out_dir + "/perf.md", Markdown(Sanitized(r)));
  if (o.plots) RunPlotScript("perf", o.out_dir);
  std::cout << Markdown(Sanitized(r));
  return failed ? 3 : 0;
}

}  // namespace sb::bench
